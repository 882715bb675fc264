"""Snakemake script: Figs. 4.7 and 4.8 (model speed lines) and the loss of peak pressure rise (§4.1.2)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.figures import speed_line_plot  # noqa: E402
from analysis.model.sweeps import ModelSettings, peak_pressure_loss, speed_line  # noqa: E402
from analysis.report.io import save_figure, write_table  # noqa: E402

cfg, fc = snakemake.params.model, snakemake.params.figure  # noqa: F821
settings = ModelSettings.from_config(cfg)
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
flows = np.linspace(*fc["mean_flow_range"], fc["n_points"])
reference = fc["reference"]
names = [reference] + [n for n in fc["figures"].values() if n != reference]
lines = {n: speed_line(compressor, Distortion.from_config(cfg["distortions"][n]), flows, settings=settings) for n in names}
loss = peak_pressure_loss(lines, reference)
print(loss.to_string(), file=sys.stderr)
for fig_id, name in fc["figures"].items():
    row = loss[loss["distortion"] == name].iloc[0]
    number = fig_id.removeprefix("fig_").replace("_", ".")
    title = (f"Fig. {number} — Compressor performance line, {lines[name].label} (XHG model)\n"
             f"peak pressure rise loss {row['loss_area_pct']:.1f} % (area-avg.) / {row['loss_mass_pct']:.1f} % "
             f"(mass-avg.), stalling flow +{row['stall_increase_pct']:.1f} %")
    save_figure(speed_line_plot({reference: lines[reference], name: lines[name]}, title=title),
                getattr(snakemake.output, fig_id))  # noqa: F821
write_table(loss, snakemake.output.loss)  # noqa: F821
frame = pd.concat([ln.to_frame().assign(distortion=n) for n, ln in lines.items()], ignore_index=True)
write_table(frame, snakemake.output.data, markdown=False)  # noqa: F821
