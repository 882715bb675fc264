"""Snakemake script: Figs. 4.10 and 4.11, first-mode travelling wave and the slope around the annulus (analysis.model.steps.model_travelling_wave)."""

from analysis.model.steps import model_travelling_wave
from analysis.stepscript import run

run(snakemake, model_travelling_wave)  # noqa: F821
