"""The committed run sheets follow the thesis programme (App. C.2, §2.4.1, §2.4.2, §5.2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.rig.campaign import excitation_amplitude, forced_frequencies
from analysis.rigdata.formats import read_run_sheet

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
    assert kinds["calibration"] == 9  # 3 distortions x 3 flows (24 points per wire each)
    forced = thesis[thesis["kind"] == "forced"]
    refset = forced["run_id"].str.startswith("refset_")
    # direct closed-loop forced runs keep the thesis's counter-rotating practice (App. C.2); open-loop sets
    # add the co-rotating runs (positive frequencies, where the first mode is): one per counter run of h >= 1
    direct_cl = forced[~refset & (forced["controller"] != "none")]
    assert set(direct_cl["excitation_direction"]) == {"counter"}
    ol = forced[forced["controller"] == "none"]
    assert (ol["excitation_direction"][ol["excitation_harmonic"] == 0] == "counter").all()
    h = ol[ol["excitation_harmonic"] > 0]
    co = h[h["excitation_direction"] == "co"]
    assert len(co) == (h["excitation_direction"] == "counter").sum()
    assert (co["run_id"].str.replace("_co", "", regex=False).isin(h["run_id"])).all()
    # closed-loop reference sets (Eqs. C.14-C.27): per frequency h0 and h1..h3 in both directions, 7 runs
    rs = forced[refset]
    assert 0 < len(rs) <= 30 and (rs["controller"] != "none").all() and (rs["flow_label"] == "stall-0.4%").all()
    for _, grp in rs.groupby("excitation_frequency"):
        assert sorted(zip(grp["excitation_harmonic"], grp["excitation_direction"])) == [
            (0, "counter"),
            (1, "co"),
            (1, "counter"),
            (2, "co"),
            (2, "counter"),
            (3, "co"),
            (3, "counter"),
        ]
    assert set(forced["excitation_harmonic"]) == {0, 1, 2, 3}
    assert forced["excitation_frequency"].between(0.1, 3.0).all()
    # 2 deg near the first two modes, 5 deg elsewhere (App. C.2); the Fig. 5.6 / App. E sets cap the predicted
    # response (max_response: the second-order term of psi stalls larger ones) and have x0.5 / x2 variants
    capped = forced["flow_label"].isin(["stall+1.0%", "phi0.470"]) | forced["flow_label"].str.contains(" x")
    assert set(forced.loc[~capped, "excitation_amplitude_deg"]) == {2.0, 5.0}
    assert forced.loc[capped, "excitation_amplitude_deg"].between(0.0, 10.0, inclusive="right").all()
    assert (forced["duration_s"] == 10.0).all() and (forced["settle_s"] == 5.0).all()
    assert set(forced["flow_label"]) >= {"stall+17.0%", "stall+7.0%", "stall-0.4%"}
    # App. E: uniform flow at phi = 0.470, harmonics 0..3 both ways, on the "true" compressor appE
    appe = thesis[thesis["rig_variant"] == "appE"]
    assert len(appe) == 7 * 12 and (appe["kind"] == "forced").all() and (appe["mean_flow"] == 0.47).all()
    assert (appe["distortion_magnitude"] == 0).all() and appe["run_id"].str.endswith("_appE").all()
    assert set(thesis.loc[thesis["rig_variant"] != "appE", "rig_variant"]) == {"nominal"}
    assert (forced.loc[forced["flow_label"] == "stall-0.4%", "controller"] != "none").all()
    noise = thesis[(thesis["kind"] == "noise") & (thesis["controller"] == "none")]
    assert (noise["duration_s"] * 40.0 >= 2400).all()  # ~2400 rotor revolutions (§4.2.2)
    assert set(thesis["controller"]) == {"none", "HF", "HFC", "DF", "LQG", "HF-8", "DF-8"}
    stall = thesis[thesis["kind"] == "stall"]
    assert (stall["end_flow"] < stall["mean_flow"]).all()
    # closed-loop stall inception, the Table 5.2 rows the simulator runs (no sensors behind rotor 1)
    cl = stall[stall["controller"] != "none"]
    assert sorted(zip(cl["distortion"], cl["controller"])) == sorted(
        [(d, c) for d in ("d19", "d08") for c in ("LQG", "HF", "DF")] + [("d08", c) for c in ("HFC", "HF-8", "DF-8")]
    )
    assert thesis["run_id"].is_unique


def test_committed_ci_sheet_is_current(ci_campaign):
    """`stallscope simulate plan --campaign ci` reproduces the committed sheet (stall points from the model)."""
    from analysis.model import Compressor
    from analysis.rig.campaign import plan_campaign
    from analysis.rigdata.description import RigConfig

    cfg = ci_campaign.config
    df = plan_campaign(
        "ci",
        cfg["simulation"],
        cfg["model"],
        Compressor.from_yaml(REPO / cfg["model"]["compressor"]),
        RigConfig.from_yaml(REPO / cfg["simulation"]["rig"]),
        log=lambda *a: None,
    )
    committed = read_run_sheet(REPO / "config" / "campaigns" / "ci.tsv")
    assert list(df["run_id"]) == list(committed["run_id"])
    assert np.allclose(df["mean_flow"], committed["mean_flow"], rtol=1e-5)


def test_cli_plan_and_validate(tmp_path, ci_campaign):
    from analysis.cli import main

    out = tmp_path / "ci.tsv"
    assert (
        main(
            [
                "simulate",
                "plan",
                "--config",
                str(REPO / "config" / "config.yaml"),
                "--campaign",
                "ci",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert read_run_sheet(out)["run_id"].tolist() == ci_campaign.sheet["run_id"].tolist()
    assert (
        main(
            [
                "simulate",
                "validate",
                "--config",
                str(REPO / "config" / "config.yaml"),
                "--campaign",
                "ci",
                "--raw-dir",
                str(ci_campaign.raw),
            ]
        )
        == 0
    )


def test_campaign_truth_has_model_stall_points(ci_campaign):
    import json

    truth = json.loads((ci_campaign.truth / "campaign.json").read_text())["stall_points"]
    assert set(truth) == set(ci_campaign.sheet["distortion"])
    phi = ci_campaign.sheet.set_index("run_id").loc["noise_d19_p1.0", "mean_flow"]
    assert phi == pytest.approx(truth["d19"]["mean_flow"] * 1.01, rel=1e-5)


def test_rig_variant_compressor_changes_what_it_says():
    """variant_compressor: geometry replaced, characteristic turned about the pivot, AGV effectiveness scaled."""
    from analysis.model import Compressor
    from analysis.rig.variants import variant_compressor

    c0 = Compressor.mit_three_stage()
    spec = {
        "mu_r": 0.58,
        "x_m": -0.47,
        "psi_slope_change": -0.08,
        "pivot_flow": 0.47,
        "psi_offset": -0.3,
        "dpsi_dgamma_scale": 0.63,
    }
    c = variant_compressor(c0, spec, "t")
    assert c.mu_r == 0.58 and c.x_m == -0.47 and c.mu_s == c0.mu_s
    phi = np.array([0.40, 0.47, 0.55])
    # psi + offset + slope (phi - pivot): exact for a polynomial, independent of its degree
    assert np.allclose(c.psi(phi), c0.psi(phi) - 0.3 - 0.08 * (phi - 0.47), atol=1e-14)
    assert np.allclose(c.dpsi_dphi(phi), c0.dpsi_dphi(phi) - 0.08, atol=1e-13)
    assert np.allclose(c.dpsi_dgamma(phi), 0.63 * c0.dpsi_dgamma(phi), atol=1e-14)
    assert np.allclose(c.psi_i(phi), c0.psi_i(phi))
    assert variant_compressor(c0, {}, "none") is c0
    with pytest.raises(ValueError, match="unknown key"):
        variant_compressor(c0, {"mu_rotor": 0.5}, "bad")
    with pytest.raises(ValueError, match="pivot_flow"):
        variant_compressor(c0, {"psi_slope_change": -0.1}, "bad")


def test_run_sheet_rejects_bad_rig_variant(tmp_path):
    from analysis.rigdata.formats import RawFormatError

    sheet = (REPO / "config" / "campaigns" / "ci.tsv").read_text().splitlines()
    header = sheet[0].split("\t")
    k = header.index("rig_variant")
    row = sheet[1].split("\t")
    row[k] = "no such/variant"
    (tmp_path / "s.tsv").write_text("\n".join([sheet[0], "\t".join(row)]) + "\n")
    with pytest.raises(RawFormatError, match="rig_variant"):
        read_run_sheet(tmp_path / "s.tsv")
    header.pop(k)
    (tmp_path / "t.tsv").write_text(
        "\n".join(["\t".join(header)] + ["\t".join(r.split("\t")[:k] + r.split("\t")[k + 1 :]) for r in sheet[1:3]])
        + "\n"
    )
    # a recorded campaign's sheet may leave the simulator-only column out: its runs are on the design rig
    df = read_run_sheet(tmp_path / "t.tsv")
    assert list(df["rig_variant"]) == ["nominal", "nominal"]
    # a misspelt column is an error naming it (not silently ignored)
    header.insert(k, "rig_varient")
    (tmp_path / "u.tsv").write_text("\n".join(["\t".join(header)] + sheet[1:3]) + "\n")
    with pytest.raises(RawFormatError, match="'rig_varient' \\(did you mean 'rig_variant'\\?\\)"):
        read_run_sheet(tmp_path / "u.tsv")


def test_simulator_rejects_unknown_variant(ci_campaign):
    from analysis.rig.campaign import make_simulator

    sim = make_simulator(ci_campaign.config, "ci", REPO)
    row = dict(ci_campaign.sheet[ci_campaign.sheet["kind"] == "forced"].iloc[0])
    row["rig_variant"] = "nosuch"
    with pytest.raises(ValueError, match="nosuch"):
        sim.compressor_for(row)
