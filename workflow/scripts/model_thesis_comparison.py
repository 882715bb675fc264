"""Snakemake script: thesis versus stallscope (Table 4.1 XHG, lambda_0..3 of §4.2.1, and other model numbers) (analysis.model.steps.model_thesis_comparison)."""

from analysis.model.steps import model_thesis_comparison
from analysis.stepscript import run

run(snakemake, model_thesis_comparison)  # noqa: F821
