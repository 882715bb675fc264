"""Snakemake script: Figs. 3.4-3.6, mode shapes and harmonic contributions at neutral stability (analysis.model.steps.model_mode_shapes)."""

from analysis.model.steps import model_mode_shapes
from analysis.stepscript import run

run(snakemake, model_mode_shapes)  # noqa: F821
