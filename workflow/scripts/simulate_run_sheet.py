"""Snakemake script: validate the committed run sheet and place it in the campaign folder (runs.tsv)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.rigdata.formats import read_run_sheet, write_run_sheet  # noqa: E402

write_run_sheet(read_run_sheet(snakemake.input.sheet), snakemake.output[0])  # noqa: F821
