"""Snakemake script: Fig. 5.1, poles and transmission zeros at phi_stall - 1 %."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import pole_zero_data, pole_zero_plot, read_stall_points  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

cfg, fc, offset = snakemake.params.model, snakemake.params.figure, snakemake.params.offset  # noqa: F821
name = fc["distortion"]
point = read_stall_points(snakemake.input.stall_points)[name]  # noqa: F821
mean_flow = point["mean_flow"] * (1.0 + offset)
settings = ModelSettings.from_config(cfg)
lin = settings.linear(Compressor.from_yaml(snakemake.input.compressor),  # noqa: F821
                      Distortion.from_config(cfg["distortions"][name]), mean_flow)
data = pole_zero_data(lin, fc["harmonics"], fc["plot_radius"])
poles = data[data["kind"] == "pole"]
inside = int(np.sum((np.hypot(poles["real"], poles["imag"]) < min(fc["radii"])) & (poles["imag"] >= 0)))
print(f"phi = {mean_flow:.5f}: {inside} modes (Im >= 0) inside {min(fc['radii']):g} omega_r", file=sys.stderr)
harm = ", ".join(str(h) for h in fc["harmonics"])
title = (f"Fig. 5.1 — Poles and transmission zeros at $\\phi_{{stall}}$ {100 * offset:+g} % "
         f"($\\tilde\\phi_{{s0}}$ = {mean_flow:.4f}), {point['label']}\n"
         f"AGV harmonics {harm} → measured harmonics {harm}; {settings.n_steady}/{settings.n_perturbation} harmonics; "
         f"{inside} modes inside {min(fc['radii']):g} $\\omega_r$")
save_figure(pole_zero_plot(data, fc["radii"], title=title), snakemake.output.png)  # noqa: F821
write_table(data.assign(mean_flow=mean_flow), snakemake.output.data, markdown=False)  # noqa: F821
