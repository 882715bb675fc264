"""Snakemake script: order-selected fits of the diagonal transfer functions g_jj of one FRD file (analysis.sysid.steps.sysid_fit)."""

from analysis.sysid.steps import sysid_fit
from analysis.stepscript import run

run(snakemake, sysid_fit)  # noqa: F821
