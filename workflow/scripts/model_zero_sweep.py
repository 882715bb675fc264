"""Snakemake script: Fig. 3.8, real part of the dominant zero of g11 versus mean flow for several distortions (analysis.model.steps.model_zero_sweep)."""

from analysis.model.steps import model_zero_sweep
from analysis.stepscript import run

run(snakemake, model_zero_sweep)  # noqa: F821
