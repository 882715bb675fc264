"""Snakemake script: Table 5.1, gains and spatial phases of the constant-gain controllers (+ errata variants)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.control.products import ControlSetup, table_5_1  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
table = table_5_1(setup.controllers)
print(table.to_string(), file=sys.stderr)
write_table(table, snakemake.output.csv)  # noqa: F821
