"""Snakemake script: parameter identification (App. E) - table E.1 and Fig. E.1 on synthetic uniform-flow data."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure, write_json, write_table  # noqa: E402
from analysis.sysid.figures import fig_E_1  # noqa: E402
from analysis.sysid.paramid import identify_parameters, nominal_parameters, uniform_flow_transfer_function  # noqa: E402

cfg, pc = snakemake.params.model, snakemake.params.paramid  # noqa: F821
comp0 = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
phi = pc["mean_flow"]
truth_geo = dict(pc["truth"])
# characteristic of the synthetic rig: psi + offset + slope_change (phi - phi_0); d psi/d gamma scaled
offset = truth_geo.pop("psi_offset", 0.0)
slope = truth_geo.pop("psi_slope_change", 0.0)
gscale = truth_geo.pop("dpsi_dgamma_scale", 1.0)
psi = list(comp0.psi_coeffs)
psi[-2] += slope
psi[-1] += offset - slope * phi
truth_geo.update(psi_coeffs=tuple(psi), dpsi_dgamma_coeffs=tuple(gscale * c for c in comp0.dpsi_dgamma_coeffs))
comp_true = comp0.replace(**truth_geo)
# the synthetic rig: the full XHG model (analysis.model) with the "true" geometry, uniform flow
settings = ModelSettings.from_config(cfg)
lin = settings.linear(comp_true, Distortion.uniform(), phi)
H = list(pc["harmonics"])
lo, hi = pc["frequency_range"]
w = np.geomspace(lo, hi, pc["n_frequencies"])
omega = np.concatenate([-w[::-1], w])
G = lin.transfer_function(omega, outputs=tuple(H), inputs=tuple(H))
g0 = np.array([G[k, k] for k in range(len(H))])
rng = np.random.default_rng(pc["seed"])
sd = pc["noise_rel"] * np.abs(g0)
g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)

xi0, fixed = nominal_parameters(comp0, phi)
truth, _ = nominal_parameters(comp_true, phi)
est = identify_parameters(omega, H, g, xi0, fixed, std=sd, confidence=pc.get("confidence", 0.95))
df = est.table(truth).astype(object)
inside = [bool((truth[k] >= lo_) and (truth[k] <= hi_)) for k, (lo_, hi_) in zip(est.names, est.ci)]
df.loc[len(df)] = ["truth inside CI"] + [str(b) for b in inside]
print(df.to_string(), file=sys.stderr)
print(f"chi2/dof = {est.chi2 / est.dof:.3f}, {sum(inside)}/{len(inside)} truths inside the "
      f"{100 * est.confidence:g} % intervals", file=sys.stderr)
write_table(df, snakemake.output.csv)  # noqa: F821
write_json({"truth": truth, "xi0": xi0, "xi": est.as_dict(), "std": est.as_dict("std"),
            "ci": dict(zip(est.names, est.ci.tolist())), "confidence": est.confidence,
            "chi2": est.chi2, "dof": est.dof, "success": est.success, "message": est.message,
            "truth_inside_ci": dict(zip(est.names, inside)),
            "data": {"source": "analysis.model XHG, uniform flow, true geometry", "noise_rel": pc["noise_rel"],
                     "seed": pc["seed"], "mean_flow": phi}}, snakemake.output.data)  # noqa: F821
fig = fig_E_1(omega, H, g, sd,
              lambda ww: uniform_flow_transfer_function(ww, H, xi0, fixed),
              lambda ww: uniform_flow_transfer_function(ww, H, est.as_dict(), fixed),
              title=f"Fig. E.1 — uniform flow, φ = {phi:.3f}: synthetic measurements (full XHG model of the "
                    f"'true' compressor, {100 * pc['noise_rel']:g} % noise), nominal ξ0 (dashed), identified ξ (solid)")
save_figure(fig, snakemake.output.png)  # noqa: F821
