"""Snakemake script: thesis versus stallscope (Table 4.1 XHG, lambda_0..3 of §4.2.1, and other model numbers).

Thesis numbers come from config/thesis_reference.yaml (reference data, never used in a computation).
"""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import json  # noqa: E402

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from analysis.model.figures import read_stall_points, thesis_comparison  # noqa: E402
from analysis.model.sweeps import sign_changes  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

ref = yaml.safe_load(open(snakemake.input.thesis_reference))  # noqa: F821
points = read_stall_points(snakemake.input.stall_points)  # noqa: F821
neutral = snakemake.params.neutral  # noqa: F821
rows = []
xhg = ref["table_4_1_xhg_stall"]
for name, value in xhg.items():
    rows.append((f"Table 4.1 XHG phi_stall, {points[name]['label']}", value, points[name]["mean_flow"]))
for name, value in ref.get("stall_increase_pct_4_1_2", {}).items():
    rows.append((f"Table 4.1 XHG stall increase vs uniform [%], {points[name]['label']}", value,
                 100 * (points[name]["mean_flow"] / points["uniform"]["mean_flow"] - 1)))
modes = {m["number"]: m["eigenvalue"] for m in points[neutral]["modes"] if m["number"] >= 0}
for key, (re, im) in ref["eigenvalues_4_2_1"].items():
    n = int(key.removeprefix("lambda"))
    rows.append((f"§4.2.1 lambda_{n} real part [omega_r]", re, modes[n].real))
    rows.append((f"§4.2.1 lambda_{n} imaginary part [omega_r]", im, modes[n].imag))
zeros = pd.read_csv(snakemake.input.zero_sweep)  # noqa: F821
crossings = [(n, v, "§3.7") for n, v in ref.get("nonminimum_phase_crossing", {}).items()]
crossings += [(n, v, "Table 6.1") for n, v in ref.get("nonminimum_phase_crossing_table_6_1", {}).items()]
for name, value, source in crossings:
    z = zeros[zeros["distortion"] == name].sort_values("mean_flow")
    cross = sign_changes(z["mean_flow"], z["zero_real"])
    rows.append((f"{source} dominant zero non-minimum phase below phi, {points[name]['label']}", value,
                 cross[-1] if cross.size else float("nan")))
ext = json.loads(open(snakemake.input.extent_sweep).read())  # noqa: F821
cross = ext["pole_crossings_deg"]
fig37 = ref.get("fig_3_7_extent_deg", {})
if len(cross) >= 2 and fig37:
    rows += [("§3.7 Fig 3.7 pole unstable from extent [deg]", fig37["unstable_from"], cross[0]),
             ("§3.7 Fig 3.7 pole unstable up to extent [deg]", fig37["unstable_to"], cross[-1]),
             ("§3.7 Fig 3.7 most unstable extent [deg]", fig37["most_unstable"], ext["pole_max_deg"])]
loss = pd.read_csv(snakemake.input.peak_loss).set_index("distortion")  # noqa: F821
for name, value in ref.get("peak_pressure_loss_xhg_pct", {}).items():
    for avg in ("area", "mass"):
        rows.append((f"§4.1.2 XHG peak pressure rise loss [%], {avg}-averaged p_t1, {points[name]['label']}",
                     value, loss.loc[name, f"loss_{avg}_pct"]))
if "modes_within_2_omega_r_5_1" in ref:
    pz = pd.read_csv(snakemake.input.pole_zero)  # noqa: F821
    poles = pz[(pz["kind"] == "pole") & (pz["imag"] >= 0)]
    rows.append(("§5.2.1 Fig 5.1 modes inside the 2 omega_r circle", ref["modes_within_2_omega_r_5_1"],
                 int(((poles["real"] ** 2 + poles["imag"] ** 2) < 4.0).sum())))
df = thesis_comparison(rows)
print(df.to_string(), file=sys.stderr)
write_table(df, snakemake.output.csv)  # noqa: F821
