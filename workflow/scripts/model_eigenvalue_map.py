"""Snakemake script: Figs. 3.3 and 4.9, eigenvalues of the marginally stable system with mode numbers (analysis.model.steps.model_eigenvalue_map)."""

from analysis.model.steps import model_eigenvalue_map
from analysis.stepscript import run

run(snakemake, model_eigenvalue_map)  # noqa: F821
