"""Snakemake script: Table 4.1, open-loop stalling flow coefficients (model; experiment = thesis values)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import yaml  # noqa: E402

from analysis.model.figures import read_stall_points, table_4_1  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

points = read_stall_points(snakemake.input.stall_points)  # noqa: F821
reference = yaml.safe_load(open(snakemake.input.thesis_reference))  # noqa: F821
df = table_4_1({k: p["mean_flow"] for k, p in points.items()}, {k: p["label"] for k, p in points.items()},
               reference["table_4_1_experiment_stall"], reference=snakemake.params.reference)  # noqa: F821
write_table(df, snakemake.output.csv)  # noqa: F821
