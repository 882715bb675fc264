"""The committed run sheets follow the thesis programme (App. C.2, §2.4.1, §2.4.2, §5.2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.rig.campaign import excitation_amplitude, forced_frequencies
from analysis.rig.formats import read_run_sheet

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def thesis():
    return read_run_sheet(REPO / "config" / "campaigns" / "thesis.tsv")


def test_forced_frequencies_whole_periods_and_avoided():
    f = forced_frequencies([0.1, 0.5, 1.0, 1.01, 2.0, 3.0], rotor_hz=40.0, duration_s=10.0)
    for w in f:
        periods = w * 40.0 * 10.0
        assert abs(periods - round(periods)) < 1e-6
        assert all(abs(w - a) > 0.02 for a in (0.5, 1.0, 2.0))
    assert excitation_amplitude(0.4, [0.39, 0.8]) == 2.0 and excitation_amplitude(1.5, [0.39, 0.8]) == 5.0


def test_thesis_programme(thesis):
    kinds = thesis["kind"].value_counts()
    assert kinds["calibration"] == 9                      # 3 distortions x 3 flows (24 points per wire each)
    forced = thesis[thesis["kind"] == "forced"]
    refset = forced["run_id"].str.startswith("refset_")
    assert set(forced.loc[~refset, "excitation_direction"]) == {"counter"}   # the thesis's open-loop practice
    # closed-loop reference sets (Eqs. C.14-C.27): per frequency h0 and h1..h3 in both directions, 7 runs
    rs = forced[refset]
    assert 0 < len(rs) <= 30 and (rs["controller"] != "none").all() and (rs["flow_label"] == "stall-0.4%").all()
    for _, grp in rs.groupby("excitation_frequency"):
        assert sorted(zip(grp["excitation_harmonic"], grp["excitation_direction"])) == \
            [(0, "counter"), (1, "co"), (1, "counter"), (2, "co"), (2, "counter"), (3, "co"), (3, "counter")]
    assert set(forced["excitation_harmonic"]) == {0, 1, 2, 3}
    assert forced["excitation_frequency"].between(0.1, 3.0).all()
    assert set(forced["excitation_amplitude_deg"]) == {2.0, 5.0}
    assert (forced["duration_s"] == 10.0).all() and (forced["settle_s"] == 5.0).all()
    assert set(forced["flow_label"]) >= {"stall+17.0%", "stall+7.0%", "stall-0.4%"}
    assert (forced.loc[forced["flow_label"] == "stall-0.4%", "controller"] != "none").all()
    noise = thesis[(thesis["kind"] == "noise") & (thesis["controller"] == "none")]
    assert (noise["duration_s"] * 40.0 >= 2400).all()      # ~2400 rotor revolutions (§4.2.2)
    assert set(thesis["controller"]) == {"none", "HF", "HFC", "DF"}
    stall = thesis[thesis["kind"] == "stall"]
    assert (stall["end_flow"] < stall["mean_flow"]).all()
    assert thesis["run_id"].is_unique


def test_committed_ci_sheet_is_current(ci_campaign):
    """`stallscope simulate plan --campaign ci` reproduces the committed sheet (stall points from the model)."""
    from analysis.model import Compressor
    from analysis.rig.campaign import plan_campaign
    from analysis.rig.instruments import RigConfig

    cfg = ci_campaign.config
    df = plan_campaign("ci", cfg["simulation"], cfg["model"], Compressor.from_yaml(REPO / cfg["model"]["compressor"]),
                       RigConfig.from_yaml(REPO / cfg["simulation"]["rig"]), log=lambda *a: None)
    committed = read_run_sheet(REPO / "config" / "campaigns" / "ci.tsv")
    assert list(df["run_id"]) == list(committed["run_id"])
    assert np.allclose(df["mean_flow"], committed["mean_flow"], rtol=1e-5)


def test_cli_plan_and_validate(tmp_path, ci_campaign):
    from analysis.cli import main

    out = tmp_path / "ci.tsv"
    assert main(["simulate", "plan", "--config", str(REPO / "config" / "config.yaml"), "--campaign", "ci", "--out", str(out)]) == 0
    assert read_run_sheet(out)["run_id"].tolist() == ci_campaign.sheet["run_id"].tolist()
    assert main(["simulate", "validate", "--config", str(REPO / "config" / "config.yaml"), "--campaign", "ci",
                 "--raw-dir", str(ci_campaign.raw)]) == 0


def test_campaign_truth_has_model_stall_points(ci_campaign):
    import json

    truth = json.loads((ci_campaign.truth / "campaign.json").read_text())["stall_points"]
    assert set(truth) == set(ci_campaign.sheet["distortion"])
    phi = ci_campaign.sheet.set_index("run_id").loc["noise_d19_p1.0", "mean_flow"]
    assert phi == pytest.approx(truth["d19"]["mean_flow"] * 1.01, rel=1e-5)
