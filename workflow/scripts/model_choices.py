"""Snakemake script: how the thesis's open interpretation choices move Table 4.1 and the §4.2.1 eigenvalues (analysis.model.steps.model_choices)."""

from analysis.model.steps import model_choices
from analysis.stepscript import run

run(snakemake, model_choices)  # noqa: F821
