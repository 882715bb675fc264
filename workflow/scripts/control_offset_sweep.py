"""Snakemake script: Fig. 5.2, closed-loop stall point against the sensor/actuator offset (Eqs. 5.7-5.8)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.control.products import ControlSetup, fig_5_2, lqg_controllers, offset_sweep  # noqa: E402
from analysis.model.figures import read_stall_points  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
fc = setup.cfg["offset_sweep"]
points = read_stall_points(snakemake.input.stall_points)  # noqa: F821
open_loop = {k: v["mean_flow"] for k, v in points.items()}
name = fc["distortion"]
extra, _ = lqg_controllers(setup, open_loop, distortions=[name], log=sys.stderr)
ctrls = {}
for c in fc["controllers"]:
    if c in extra:
        ctrls[c] = extra[c][name]
    elif c in setup.controllers:
        ctrls[c] = setup.controllers[c]
    else:
        print(f"controller {c}: not available, left out", file=sys.stderr)
offsets = np.linspace(fc["offsets_deg"][0], fc["offsets_deg"][1], fc["n_points"])
data = offset_sweep(setup, name, ctrls, offsets, fc["layout"], log=sys.stderr)
title = (
    f"Fig. 5.2 — Closed-loop stall point vs sensor/actuator offset, {points[name]['label']} "
    f"(model, rotated plant Eq. 5.7)\ncontrollers designed/tuned at $\\theta_o$ = 0; dashed: open-loop stall point"
)
save_figure(fig_5_2(data, open_loop[name], title), snakemake.output.png)  # noqa: F821
write_table(data, snakemake.output.data, markdown=False)  # noqa: F821
