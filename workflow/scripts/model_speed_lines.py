"""Snakemake script: Figs. 4.7 and 4.8 (model speed lines) and the loss of peak pressure rise (§4.1.2) (analysis.model.steps.model_speed_lines)."""

from analysis.model.steps import model_speed_lines
from analysis.stepscript import run

run(snakemake, model_speed_lines)  # noqa: F821
