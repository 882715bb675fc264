"""Snakemake script: Fig. 4.22 from the campaign - identified pole-zero maps of the measured g_jj beside the model's (analysis.sysid.steps.sysid_pole_zero_campaign)."""

from analysis.sysid.steps import sysid_pole_zero_campaign
from analysis.stepscript import run

run(snakemake, sysid_pole_zero_campaign)  # noqa: F821
