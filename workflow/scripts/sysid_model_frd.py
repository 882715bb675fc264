"""Snakemake script: model-generated FRD with synthetic noise at one operating point (stand-in for measurements) (analysis.sysid.steps.sysid_model_frd)."""

from analysis.sysid.steps import sysid_model_frd
from analysis.stepscript import run

run(snakemake, sysid_model_frd)  # noqa: F821
