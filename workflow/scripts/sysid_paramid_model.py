"""Snakemake script: parameter identification (App. E) on model-generated uniform-flow data (table/Fig. E.1 _model)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.report.io import save_figure, write_json, write_table  # noqa: E402
from analysis.rig.variants import variant_compressor  # noqa: E402
from analysis.sysid.campaign import paramid_report  # noqa: E402
from analysis.sysid.figures import fig_E_1  # noqa: E402
from analysis.sysid.paramid import identify_parameters, nominal_parameters, uniform_flow_transfer_function  # noqa: E402

cfg, pc = snakemake.params.model, snakemake.params.paramid  # noqa: F821
comp0 = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
phi = pc["mean_flow"]
comp_true = variant_compressor(comp0, snakemake.params.variant, pc["rig_variant"])  # noqa: F821
# the synthetic rig: the full XHG model (analysis.model) of the "true" compressor, uniform flow
lin = ModelSettings.from_config(cfg).linear(comp_true, Distortion.uniform(), phi)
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
df, summary = paramid_report(est, truth, {"source": f"analysis.model XHG, uniform flow, rig variant {pc['rig_variant']}",
                                          "noise_rel": pc["noise_rel"], "seed": pc["seed"], "mean_flow": phi})
print(df.to_string(), file=sys.stderr)
write_table(df, snakemake.output.csv)  # noqa: F821
write_json(summary, snakemake.output.data)  # noqa: F821
fig = fig_E_1(omega, H, g, sd,
              lambda ww: uniform_flow_transfer_function(ww, H, xi0, fixed),
              lambda ww: uniform_flow_transfer_function(ww, H, est.as_dict(), fixed),
              title=f"Fig. E.1 (model-generated data) — uniform flow, φ = {phi:.3f}: full XHG model of the 'true' compressor "
                    f"{pc['rig_variant']} with {100 * pc['noise_rel']:g} % noise, nominal ξ0 (dashed), identified ξ (solid)")
save_figure(fig, snakemake.output.png)  # noqa: F821
