"""Snakemake script: Fig. 3.2, the compressor characteristics psi, psi_i and d psi / d gamma (analysis.model.steps.model_characteristics)."""

from analysis.model.steps import model_characteristics
from analysis.stepscript import run

run(snakemake, model_characteristics)  # noqa: F821
