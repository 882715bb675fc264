"""Snakemake script: Table 5.2, closed-loop stall points of the model beside the thesis's measured ones."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import time  # noqa: E402

from analysis.control.products import ControlSetup, lqg_controllers, read_rig_runs, table_5_2  # noqa: E402
from analysis.model.figures import read_stall_points  # noqa: E402
from analysis.report.io import write_json, write_table  # noqa: E402
from analysis.config import load_yaml  # noqa: E402

t0 = time.perf_counter()
setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
open_loop = {k: v["mean_flow"] for k, v in read_stall_points(snakemake.input.stall_points).items()}  # noqa: F821
reference = load_yaml(snakemake.input.thesis_reference)  # noqa: F821
extra, designs = lqg_controllers(setup, open_loop, log=sys.stderr)
rig_runs = read_rig_runs(snakemake.input.rig_stall)  # noqa: F821  (per stall run, the processing stage)
table = table_5_2(setup, open_loop, reference, extra_controllers=extra, log=sys.stderr, rig_runs=rig_runs)
write_table(table, snakemake.output.csv)  # noqa: F821
write_json(
    {
        "open_loop": open_loop,
        "rows": table.to_dict(orient="records"),
        "lqg": designs,
        "seconds": time.perf_counter() - t0,
    },
    snakemake.output.data,
)  # noqa: F821
