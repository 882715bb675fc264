"""Snakemake script: stall points (neutral stability) of every configured distortion -> JSON (Table 4.1) (analysis.model.steps.model_stall_points)."""

from analysis.model.steps import model_stall_points
from analysis.stepscript import run

run(snakemake, model_stall_points)  # noqa: F821
