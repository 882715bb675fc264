"""Snakemake script: fit every measured FRD of the campaign (processing outputs); g_11 poles vs the model (analysis.sysid.steps.sysid_fit_campaign)."""

from analysis.sysid.steps import sysid_fit_campaign
from analysis.stepscript import run

run(snakemake, sysid_fit_campaign)  # noqa: F821
