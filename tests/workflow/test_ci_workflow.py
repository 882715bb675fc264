"""The whole workflow on the `ci` campaign, end to end, in a scratch copy of the repository.

`snakemake -j2 --config 'campaign={kind: simulated, name: ci}'` generates the synthetic campaign, processes it, fits it
and writes the report. The test then checks the report against the simulator's ground truth (the bars of the
issues) and that the index lists no missing product.
"""

import json
from pathlib import Path

import pytest
from scratch import dry_run_jobs

ROOT = Path(__file__).resolve().parents[2]


def test_workflow_completes(ci_run):
    work, proc = ci_run
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert (work / "reports" / "index.html").is_file()


def test_report_index_lists_every_product(ci_run):
    work, proc = ci_run
    page = (work / "reports" / "index.html").read_text()
    assert "(missing)" not in page
    # a simulated campaign with every run kind makes every catalogued product
    assert "not made for this campaign" not in page and "not applicable" not in page
    for ident in (
        "fig_3_3",
        "fig_3_7",
        "fig_4_15",
        "fig_4_18",
        "fig_5_1",
        "table_4_1",
        "thesis_comparison",
        "table_E_1",
        "fig_E_1",
        "table_sysid_campaign_g11",
    ):
        assert f">{ident}<" in page


def test_report_recovers_ground_truth(ci_run):
    work, proc = ci_run
    rec = json.loads((work / "reports" / "processing" / "recovery.json").read_text())
    # King's law within 1 % RMS of truth over the calibrated range (issue 4)
    assert rec["kings_law"]["rms_pct_max"] < 1.0
    # first-mode frequency from the PSD within 0.02 omega_r of the model
    assert rec["first_mode"], "no first-mode estimate in the report"
    for row in rec["first_mode"]:
        assert abs(row["error"]) < 0.02, row
    # phase speed of harmonic 1 before stall within 0.03 omega_r of the open-loop model's first mode (Fig. 4.14):
    # open-loop stall runs only — a closed-loop stall run's wave is the closed loop's mode
    from analysis.rigdata.formats import read_run_sheet

    sheet = read_run_sheet(work / "config" / "campaigns" / "ci.tsv")
    open_loop = set(sheet[(sheet["kind"] == "stall") & (sheet["controller"] == "none")]["run_id"].astype(str))
    rows = [row for row in rec["stall"] if row.get("run_id") in open_loop]
    assert rows, rec["stall"]
    for row in rows:
        assert abs(row["phase_speed_error"]) < 0.03, row
    # transfer-function points above -40 dB: at least 95 % within 2.5 reported STDs of truth
    tf = rec["transfer_functions"]
    if tf["n_strong"]:
        assert tf["fraction_within"] >= 0.95, tf


def test_stall_points_of_the_report_match_the_thesis_within_tolerance(ci_run):
    work, proc = ci_run
    import yaml

    ref = yaml.safe_load((ROOT / "config" / "thesis_reference.yaml").read_text())["table_4_1_xhg_stall"]
    sp = json.loads((work / "reports" / "data" / "model" / "stall_points.json").read_text())
    flows = {k: v["mean_flow"] for k, v in sp["stall_points"].items() if k in ref}
    assert set(flows) == set(ref)
    for k, v in flows.items():
        assert abs(v - ref[k]) < 0.0025, (k, v)


def test_parameter_identification_recovers_the_simulated_compressor(ci_run):
    """App. E on the campaign: the uniform-flow set at phi = 0.470 was simulated on the rig variant appE (a
    compressor other than the design one the fit starts from); processed from the raw logs and identified,
    every parameter lies within 3 reported standard errors of the simulator's truth and the residual is
    consistent with the measured STDs."""
    work, proc = ci_run
    res = json.loads((work / "reports" / "data" / "sysid" / "paramid.json").read_text())
    assert res["success"]
    assert set(res["z"]) == {"mu_r", "mu_s", "mu_a", "x_m", "r", "tau_f", "dpsi_dphi", "dpsi_dgamma", "k_t"}
    for k, z in res["z"].items():
        assert abs(z) < 3.0, (k, z, res["xi"][k], res["truth"][k])
    # the start was far: the design values are many standard errors from the truth
    far = [abs(res["xi0"][k] - res["truth"][k]) / res["std"][k] for k in res["z"]]
    assert max(far) > 20
    assert res["chi2_per_dof"] < 1 + 5 * (2 / res["dof"]) ** 0.5


def test_first_mode_identified_from_the_campaign(ci_run):
    """Issue 5 bar on the simulated campaign: the pole identified from the measured transfer functions of
    the open-loop set (d19, 7 % above stall; harmonic 1 excited both ways) lies within 0.02 omega_r of the
    XHG model's first mode (its largest g_11 resonance)."""
    work, proc = ci_run
    import pandas as pd

    df = pd.read_csv(work / "reports" / "tables" / "table_sysid_campaign_g11.csv")
    row = df[df["opset"] == "d19_stall+7.0pct_none"].iloc[0]
    assert row["cd_status"] == "ok" and row["plant_frequencies"] == 10
    assert row["cd_distance"] <= 0.02, row.to_dict()
    assert bool(row["within_tolerance"])


def test_touching_one_forced_run_reruns_only_its_batch_and_what_depends_on_it(ci_run):
    """Issue 11: changing one forced run's raw file re-runs <= 10 jobs — its batch, not the campaign.

    Also: a second run of an unchanged, finished workflow has nothing to do (the input sets are stable).

    The dry run after the touch must list exactly one per-run batch job (the touched run's, from
    analysis.processing.campaign.plan_batches), no simulation, and nothing of the model stage.
    """
    from analysis.jobs import rule_name
    from analysis.processing.campaign import plan_batches
    from analysis.rigdata.formats import read_run_sheet

    work, proc = ci_run
    assert proc.returncode == 0
    redo = dry_run_jobs(work, "--config", "campaign={kind: simulated, name: ci}")
    # no simulation, per-run batch or model job is redone by a second invocation of a finished workflow
    assert not [r for r in redo if r.startswith(("simulate_", "processing_batch_", "processing_ingest_", "model_"))], (
        redo
    )
    sheet = read_run_sheet(work / "config" / "campaigns" / "ci.tsv")
    run = str(sheet[sheet["kind"] == "forced"].iloc[0]["run_id"])
    (batch,) = [b for b, runs in plan_batches(sheet).items() if run in runs]
    # a simulated run's batch depends on its manifest (written last by the simulator; processing_common.smk)
    raw = work / "data" / "simulated" / "ci" / "raw" / run / "manifest.yaml"
    # a change of content: Snakemake 9 keeps inputs' checksums (files up to 1 MB) and does not re-run a job whose
    # input was only touched (newer, same bytes)
    original = raw.read_bytes()
    raw.write_bytes(original + b"# changed by the touch test\n")
    try:
        jobs = dry_run_jobs(work, "--config", "campaign={kind: simulated, name: ci}")
    finally:
        raw.write_bytes(original)
    assert sum(jobs.values()) <= 10, jobs
    batch_rule = rule_name("processing_batch", batch)
    assert [r for r in jobs if r.startswith(("processing_batch_", "processing_ingest_"))] == [batch_rule], jobs
    # no simulation and no model job
    assert not [r for r in jobs if r.startswith(("simulate_batch_", "model_"))], jobs
