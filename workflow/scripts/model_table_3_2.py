"""Snakemake script: Table 3.2, the compressor model parameters (from the Compressor object)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor  # noqa: E402
from analysis.model.figures import table_3_2  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
write_table(table_3_2(compressor), snakemake.output.csv, floatfmt=".6g")  # noqa: F821
