"""Snakemake script: Figs. D.1 and D.2 (monomial vs Chebyshev bases) and measured SK conditioning (analysis.sysid.steps.sysid_bases)."""

from analysis.sysid.steps import sysid_bases
from analysis.stepscript import run

run(snakemake, sysid_bases)  # noqa: F821
