"""Snakemake script: parameter identification (App. E) from the campaign's uniform-flow FRD - table E.1, Fig. E.1 (analysis.sysid.steps.sysid_paramid)."""

from analysis.sysid.steps import sysid_paramid
from analysis.stepscript import run

run(snakemake, sysid_paramid)  # noqa: F821
