"""Snakemake script: Fig. 3.7, most unstable pole and dominant zero of g11 versus distortion extent."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.model import Compressor  # noqa: E402
from analysis.model.figures import extent_sweep_plot  # noqa: E402
from analysis.model.sweeps import ModelSettings, extent_sweep  # noqa: E402
from analysis.report.io import save_figure, write_json, write_table  # noqa: E402

cfg, fc = snakemake.params.model, snakemake.params.figure  # noqa: F821
dist = cfg["distortions"][fc["distortion"]]
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
sweep = extent_sweep(compressor, dist["magnitude"], fc["mean_flow"], np.linspace(*fc["extents_deg"], fc["n_points"]),
                     center_deg=dist["center_deg"], settings=ModelSettings.from_config(cfg))
x_max, re_max = sweep.maximum("pole")
print(f"pole crosses at {sweep.crossings('pole')} deg, max Re = {re_max:.4f} at {x_max:.1f} deg; "
      f"zero crosses at {sweep.crossings('zero')} deg", file=sys.stderr)
title = (f"Fig. 3.7 — Effect of distortion extent on the most unstable pole and dominant zero\n"
         f"$\\tilde\\phi_{{s0}}$ = {fc['mean_flow']:g}, {dist['magnitude']:g} dynamic head distortion")
save_figure(extent_sweep_plot(sweep, title=title), snakemake.output.png)  # noqa: F821
write_table(sweep.to_frame(), snakemake.output.data, markdown=False)  # noqa: F821
write_json({"mean_flow": fc["mean_flow"], "magnitude_dynamic_heads": dist["magnitude"],
            "pole_crossings_deg": sweep.crossings("pole"), "zero_crossings_deg": sweep.crossings("zero"),
            "pole_max_deg": x_max, "pole_max_real": re_max}, snakemake.output.summary)  # noqa: F821
