"""Snakemake script: Fig. 3.7, most unstable pole and dominant zero of g11 versus distortion extent (analysis.model.steps.model_extent_sweep)."""

from analysis.model.steps import model_extent_sweep
from analysis.stepscript import run

run(snakemake, model_extent_sweep)  # noqa: F821
