"""Snakemake script: Figs. 3.3 and 4.9, eigenvalues of the marginally stable system with mode numbers."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import eigenvalue_map_data, eigenvalue_map_plot, read_stall_points  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure  # noqa: E402

cfg, fc = snakemake.params.model, snakemake.params.figure  # noqa: F821
name = fc["distortion"]
point = read_stall_points(snakemake.input.stall_points)[name]  # noqa: F821
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
lin = ModelSettings.from_config(cfg).linear(compressor, Distortion.from_config(cfg["distortions"][name]), point["mean_flow"])
data = eigenvalue_map_data(lin, fc["radius"])
for fig_id, number in (("fig_3_3", "3.3"), ("fig_4_9", "4.9")):
    title = (f"Fig. {number} — Eigenvalues of the marginally stable system, {point['label']}\n"
             f"($\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}; only $|\\lambda|$ < {fc['radius']:g} $\\omega_r$ shown)")
    save_figure(eigenvalue_map_plot(data, fc["radius"], title=title, max_number=fc.get("max_mode_number", 3)),
                getattr(snakemake.output, fig_id))  # noqa: F821
