"""Snakemake script: Fig. 5.1, poles and transmission zeros at phi_stall - 1 % (analysis.model.steps.model_pole_zero)."""

from analysis.model.steps import model_pole_zero
from analysis.stepscript import run

run(snakemake, model_pole_zero)  # noqa: F821
