"""Snakemake script: eigenvalues and stall point versus harmonic counts (thesis §3.3.3) (analysis.model.steps.model_convergence)."""

from analysis.model.steps import model_convergence
from analysis.stepscript import run

run(snakemake, model_convergence)  # noqa: F821
