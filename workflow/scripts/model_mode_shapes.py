"""Snakemake script: Figs. 3.4-3.6, mode shapes and harmonic contributions at neutral stability."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import mode_shapes_data, mode_shapes_plot, read_stall_points  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

cfg = snakemake.params.model  # noqa: F821
name = snakemake.params.distortions[snakemake.wildcards.fig]  # noqa: F821
number = snakemake.wildcards.fig.removeprefix("fig_").replace("_", ".")  # noqa: F821
point = read_stall_points(snakemake.input.stall_points)[name]  # noqa: F821
distortion = Distortion.from_config(cfg["distortions"][name])
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
lin = ModelSettings.from_config(cfg).linear(compressor, distortion, point["mean_flow"])
shapes, content = mode_shapes_data(lin, snakemake.params.modes, n_harmonics_shown=snakemake.params.harmonics)  # noqa: F821
title = (f"Fig. {number} — Mode shapes at the compressor face (left; solid real, dashed imaginary part) and "
         f"harmonic contribution (right)\n{point['label']}, neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}")
save_figure(mode_shapes_plot(shapes, content, distortion, title=title), snakemake.output.png)  # noqa: F821
write_table(content, snakemake.output.content, markdown=False)  # noqa: F821
