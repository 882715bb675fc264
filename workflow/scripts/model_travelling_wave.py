"""Snakemake script: Figs. 4.10 and 4.11, first-mode travelling wave and the slope around the annulus."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import (read_stall_points, slope_data, slope_plot, travelling_wave_data,  # noqa: E402
                                    travelling_wave_plot)
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure  # noqa: E402

cfg, fc = snakemake.params.model, snakemake.params.figure  # noqa: F821
name = fc["distortion"]
point = read_stall_points(snakemake.input.stall_points)[name]  # noqa: F821
distortion = Distortion.from_config(cfg["distortions"][name])
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
lin = ModelSettings.from_config(cfg).linear(compressor, distortion, point["mean_flow"])
wave = travelling_wave_data(lin, fc["mode"], fc["n_snapshots"], station=fc["station"])
where = "hot-wire station $x_m$" if fc["station"] == "measurement" else "compressor face"
title = (f"Fig. 4.10 — Velocity perturbations and envelope around the annulus, mode {fc['mode']}, {point['label']}\n"
         f"(neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}, flow at the {where}, Eq. 4.7)")
save_figure(travelling_wave_plot(wave, distortion, title=title), snakemake.output.fig_4_10)  # noqa: F821
title = (f"Fig. 4.11 — Slope $\\partial\\psi/\\partial\\phi$ around the annulus at $\\phi_s(\\theta)$ "
         f"(compressor face), {point['label']}\n(neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f})")
save_figure(slope_plot(slope_data(lin.steady), distortion, envelope=wave, title=title), snakemake.output.fig_4_11)  # noqa: F821
