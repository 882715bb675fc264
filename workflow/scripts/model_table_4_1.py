"""Snakemake script: Table 4.1, open-loop stalling flow coefficients (model; experiment = thesis values) (analysis.model.steps.model_table_4_1)."""

from analysis.model.steps import model_table_4_1
from analysis.stepscript import run

run(snakemake, model_table_4_1)  # noqa: F821
