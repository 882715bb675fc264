"""Snakemake script: Fig. 3.8, real part of the dominant zero of g11 versus mean flow for several distortions."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import read_stall_points, zero_sweep_plot  # noqa: E402
from analysis.model.sweeps import ModelSettings, flow_sweep  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

cfg, fc = snakemake.params.model, snakemake.params.figure  # noqa: F821
settings = ModelSettings.from_config(cfg)
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
points = read_stall_points(snakemake.input.stall_points)  # noqa: F821
flows = np.linspace(*fc["mean_flow_range"], fc["n_points"])
sweeps = {name: flow_sweep(compressor, Distortion.from_config(cfg["distortions"][name]), flows, settings=settings)
          for name in snakemake.params.distortions}  # noqa: F821
for name, sw in sweeps.items():
    print(f"{name}: dominant zero crosses the imaginary axis at phi = {sw.crossings('zero')}", file=sys.stderr)
title = ("Fig. 3.8 — Real part of the dominant zero of $g_{11}$ versus $\\tilde\\phi_{s0}$\n"
         "(120° distortions; zero seeded in the band "
         f"{settings.zero_band[0]:g}–{settings.zero_band[1]:g} $\\omega_r$ and tracked)")
save_figure(zero_sweep_plot(sweeps, {k: points[k]["mean_flow"] for k in sweeps if k in points}, title=title),
            snakemake.output.png)  # noqa: F821
frame = pd.concat([sw.to_frame().assign(distortion=name) for name, sw in sweeps.items()], ignore_index=True)
write_table(frame, snakemake.output.data, markdown=False)  # noqa: F821
