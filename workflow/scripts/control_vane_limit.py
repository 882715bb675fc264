"""Snakemake script: section 5.4.1 (b), closed-loop stall point with the vane deflections limited."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.control.products import ControlSetup  # noqa: E402
from analysis.control.saturation import saturated_stall_point  # noqa: E402
from analysis.model.figures import read_stall_points  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
fc = setup.cfg["vane_limit"]
points = read_stall_points(snakemake.input.stall_points)  # noqa: F821
rows = []
for dname in fc["distortions"]:
    open_loop = points[dname]["mean_flow"]
    for cname in fc["controllers"]:
        ctrl = setup.controller(cname)
        st = setup.structure(fc["layout"])
        linear = setup.stall(dname, ctrl).mean_flow
        solver = setup.settings.solver(setup.compressor, setup.distortion(dname))
        for lim in fc["limits_deg"]:
            for amp in fc["initial_amplitudes"]:
                phi = saturated_stall_point(
                    solver, st, ctrl, np.deg2rad(lim), amp, linear, open_loop, n_samples=int(fc["n_samples"])
                )
                rows.append(
                    {
                        "distortion": dname,
                        "controller": cname,
                        "limit_deg": lim,
                        "initial_peak_dphi": amp,
                        "saturated_stall": phi,
                        "linear_closed_loop_stall": linear,
                        "open_loop_stall": open_loop,
                        "shift_from_linear": phi - linear,
                    }
                )
                print(rows[-1], file=sys.stderr)
write_table(pd.DataFrame(rows), snakemake.output.csv)  # noqa: F821
