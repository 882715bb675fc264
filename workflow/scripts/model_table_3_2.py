"""Snakemake script: Table 3.2, the compressor model parameters (from the Compressor object) (analysis.model.steps.model_table_3_2)."""

from analysis.model.steps import model_table_3_2
from analysis.stepscript import run

run(snakemake, model_table_3_2)  # noqa: F821
