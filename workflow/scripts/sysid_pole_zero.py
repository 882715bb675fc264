"""Snakemake script: Fig. 4.22 (identified vs model pole-zero maps of g_jj) and the g_11 pole table."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import json  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.report.io import save_figure, write_table  # noqa: E402
from analysis.sysid.figures import fig_pole_zero  # noqa: E402
from analysis.rigdata.frd import read_frd  # noqa: E402

P = snakemake.params  # noqa: F821
tol = P.fit["pole_tolerance"]
c = lambda a: np.array([x[0] + 1j * x[1] for x in a], dtype=complex)  # noqa: E731
rows = []
for point, frd_path, fit_path in zip(P.points, snakemake.input.frds, snakemake.input.fits):  # noqa: F821
    meta = read_frd(frd_path).metadata
    fits = json.loads(open(fit_path).read())["fits"]
    g11 = fits.get("g_11", {})
    if g11.get("status") != "ok" or meta.get("model_dominant_g11_pole") is None:
        rows.append({"point": point, "mean_flow": meta.get("mean_flow"), "status": g11.get("status", "missing")})
        continue
    m1 = complex(*meta["model_dominant_g11_pole"])
    p = c(g11["poles"])
    j = int(np.argmin(np.abs(p - m1)))
    sd = g11["pole_std"][j] if g11.get("pole_std") else [np.nan, np.nan]
    rows.append({"point": point, "mean_flow": meta.get("mean_flow"), "status": "ok", "order": g11["order"],
                 "chi2_per_dof": g11["chi2_per_dof"], "model_re": m1.real, "model_im": m1.imag,
                 "identified_re": p[j].real, "identified_im": p[j].imag, "std_re": sd[0], "std_im": sd[1],
                 "distance": abs(p[j] - m1), "within_tolerance": bool(abs(p[j] - m1) <= tol)})
df = pd.DataFrame(rows)
print(df.to_string(), file=sys.stderr)
write_table(df, snakemake.output.csv)  # noqa: F821

fp = P.figure["point"]
k = list(P.points).index(fp)
frd = read_frd(snakemake.input.frds[k])  # noqa: F821
fits = json.loads(open(snakemake.input.fits[k]).read())["fits"]  # noqa: F821
panels = []
for j in frd.metadata["harmonics"]:
    truth = frd.metadata["model_truth"][str(j)]
    f = fits.get(f"g_{j}{j}", {})
    ok = f.get("status") == "ok"
    panels.append({"title": f"g_{j}{j}: identified order {f.get('order', '-')}, χ²/dof "
                            f"{f.get('chi2_per_dof', float('nan')):.2f}",
                   "model_poles": c(truth["poles"]), "model_zeros": c(truth["zeros"]),
                   "fit_poles": c(f["poles"]) if ok else [], "fit_zeros": c(f["zeros"]) if ok else []})
noise = frd.metadata["noise"]
title = (f"Fig. 4.22 (model-generated data) — pole-zero maps of g_jj, φ = {frd.metadata['mean_flow']:.3f}, {frd.metadata['distortion']}; "
         f"grey: XHG model, red: identified from model-generated data with {100 * noise['rel']:g} % noise")
save_figure(fig_pole_zero(panels, radius=P.figure.get("radius", 3.0), title=title), snakemake.output.png)  # noqa: F821
