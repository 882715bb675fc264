"""Snakemake script: Fig. 4.22 from the campaign - identified pole-zero maps of the measured g_jj beside the model's.

The operating-point set is the processing stage's main open-loop set nearest phi = 0.5 (the thesis's
Fig. 4.18-4.22 point); its diagonal fits come from sysid_fit_campaign (data/sysid/campaign_fits.json).
"""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import json  # noqa: E402

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure  # noqa: E402
from analysis.sysid.figures import fig_pole_zero  # noqa: E402

P = snakemake.params  # noqa: F821
radius = P.figure.get("radius", 3.0)
c = lambda a: np.array([x[0] + 1j * x[1] for x in a], dtype=complex)  # noqa: E731
results = json.loads(open(snakemake.input.fits).read())  # noqa: F821
match = [r for r in results.values() if r["metadata"].get("opset") == P.opset]
if not match:
    raise ValueError(f"{snakemake.input.fits}: no fit of the operating-point set {P.opset!r}; "  # noqa: F821
                     f"fitted sets: {sorted(r['metadata'].get('opset') for r in results.values())}")
res = match[0]
meta = res["metadata"]
lin = ModelSettings.from_config(P.model).linear(Compressor.from_yaml(snakemake.input.compressor),  # noqa: F821
                                                Distortion.from_config(P.model["distortions"][meta["distortion"]]),
                                                float(meta["mean_flow"]))
poles = lin.eigenvalues()
panels = []
for j in meta.get("harmonics", [0, 1, 2, 3]):
    f = res["fits"].get(f"g_{j}{j}", {})
    ok = f.get("status") == "ok"
    label = (f"identified order {f['order']}, χ²/dof {f['chi2_per_dof']:.2f}, {f['n_points']} points" if ok
             else f"not identified: {f.get('status', 'no data')} ({f.get('n_points', 0)} points)")
    zeros = lin.zeros(j, j)
    panels.append({"title": f"g_{j}{j}: {label}", "model_poles": poles[np.abs(poles) <= radius],
                   "model_zeros": zeros[np.abs(zeros) <= radius],
                   "fit_poles": c(f["poles"]) if ok else [], "fit_zeros": c(f["zeros"]) if ok else []})
    print(panels[-1]["title"], file=sys.stderr)
title = (f"Fig. 4.22 — pole-zero maps of g_jj, φ = {float(meta['mean_flow']):.3f}, {meta['distortion']} "
         f"({meta.get('flow_label', '')}); grey: XHG model, red: identified from the campaign's measured g_jj")
save_figure(fig_pole_zero(panels, radius=radius, title=title), snakemake.output.png)  # noqa: F821
