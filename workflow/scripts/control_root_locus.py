"""Snakemake script: Fig. 5.5, root loci of HF and DF for gains 0 -> 100 % (model closed loop)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.control.products import ControlSetup, fig_5_5, root_locus_data  # noqa: E402
from analysis.model.figures import read_stall_points  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
fc = setup.cfg["root_locus"]
point = read_stall_points(snakemake.input.stall_points)[fc["distortion"]]  # noqa: F821
phi = point["mean_flow"] * (1.0 + fc["offset_pct"] / 100.0)
data = root_locus_data(setup, phi, fc["distortion"], fc["controllers"], fc["layout"], fc["n_gains"], fc["window"])
title = (
    f"Fig. 5.5 — Root loci, gains 0 → 100 % ({fc['n_gains']} steps), {point['label']}, "
    f"$\\phi$ = {phi:.4f} ($\\phi_{{stall}}$ {fc['offset_pct']:+g} %)\n"
    f"XHG closed loop: servos, anti-alias filters, {setup.loop.delay_samples} sample delay at "
    f"T = {setup.loop.sample_period:.3f} r/u_w; x = HF, * = DF at 100 %, o = open loop (mode numbers)"
)
save_figure(fig_5_5(data, title), snakemake.output.png)  # noqa: F821
write_table(data, snakemake.output.data, markdown=False)  # noqa: F821
end = data[data["gain"] == 1.0].sort_values("real", ascending=False)
print(end.groupby("controller").head(6).to_string(), file=sys.stderr)
