"""Snakemake script: Fig. 4.22 (identified vs model pole-zero maps of g_jj) and the g_11 pole table (analysis.sysid.steps.sysid_pole_zero)."""

from analysis.sysid.steps import sysid_pole_zero
from analysis.stepscript import run

run(snakemake, sysid_pole_zero)  # noqa: F821
