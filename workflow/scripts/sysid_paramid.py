"""Snakemake script: parameter identification (App. E) from the campaign's uniform-flow FRD - table E.1, Fig. E.1.

The truth column is the simulator's ground truth (data/truth/<campaign>/<run>/truth.h5, group
uniform_flow_parameters: the parameters of the compressor actually simulated); it is only compared with, never used by the fit.
"""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import h5py  # noqa: E402

from analysis.model import Compressor  # noqa: E402
from analysis.report.io import save_figure, write_json, write_table  # noqa: E402
from analysis.sysid.campaign import paramid_from_frd, paramid_report  # noqa: E402
from analysis.sysid.figures import fig_E_1  # noqa: E402
from analysis.rigdata.frd import read_frd  # noqa: E402
from analysis.sysid.paramid import uniform_flow_transfer_function  # noqa: E402

pc = snakemake.params.paramid  # noqa: F821
frd = read_frd(snakemake.input.frd)  # noqa: F821
comp = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
H = list(pc["harmonics"])
est, xi0, omega, g, sd = paramid_from_frd(frd, comp, H, confidence=pc.get("confidence", 0.95))
def read_truth(path):
    with h5py.File(path, "r") as f:
        if "uniform_flow_parameters" not in f:
            return None
        return {k: float(v[()]) for k, v in f["uniform_flow_parameters"].items()}


truths = [read_truth(p) for p in snakemake.input.truth]  # noqa: F821
truth = truths[0] if truths and all(t == truths[0] for t in truths) else None
if truth is None:
    print("truth: runs disagree or carry no uniform_flow_parameters; no truth column", file=sys.stderr)
meta = frd.metadata
df, summary = paramid_report(est, truth, {"source": f"campaign FRD {snakemake.input.frd}", "opset": meta.get("opset"),  # noqa: F821
                                          "rig_variant": meta.get("rig_variant"), "mean_flow": meta.get("mean_flow"),
                                          "n_points": {f"g_{n}{n}": int((g[k] == g[k]).sum()) for k, n in enumerate(H)}})
print(df.to_string(), file=sys.stderr)
print(f"chi2/dof = {summary['chi2_per_dof']:.3f}", file=sys.stderr)
write_table(df, snakemake.output.csv)  # noqa: F821
write_json(summary, snakemake.output.data)  # noqa: F821
phi = float(meta["mean_flow"])
fig = fig_E_1(omega, H, g, sd,
              lambda ww: uniform_flow_transfer_function(ww, H, xi0, est.fixed),
              lambda ww: uniform_flow_transfer_function(ww, H, est.as_dict(), est.fixed),
              title=f"Fig. E.1 — uniform flow, φ = {phi:.3f}: measured (campaign {meta.get('opset')}), "
                    "nominal ξ0 (dashed), identified ξ (solid)")
save_figure(fig, snakemake.output.png)  # noqa: F821
