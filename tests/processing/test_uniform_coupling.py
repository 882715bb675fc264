"""Fig. 5.6's question at small size: does the second-order term of psi (Eq. 5.10) couple the harmonics in
uniform flow? Simulator + the whole processing chain (ingest, calibration, harmonics, correlator, FRD).

The linear XHG model predicts no coupling in uniform flow (off-diagonal g_pq = 0). With the term on, near the
uniform stall point (+1 %) and at phi = 0.470, at two excitation amplitudes (x1, x2) and, near stall, with the
term off: every measured off-diagonal |g_pq| must be consistent with zero within its STD (a rotationally
symmetric nonlinearity keeps the response at the excitation frequency in the excited harmonic) — it does not
grow with the amplitude — while the diagonal agrees with the model.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from analysis.model import Compressor, Distortion, linearize, solve_steady_state
from analysis.processing import stages
from analysis.processing.campaign import opsets
from analysis.processing.transfer import coupling_summary
from analysis.config import validate_config
from analysis.rig.campaign import load_config, plan_campaign, simulate_campaign
from analysis.rigdata.description import RigConfig

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[2]
PROC = {"compressor": "config/compressors/mit_three_stage.yaml", "rig": "config/rigs/mit_three_stage.yaml"}
AA = {"order": 4, "cutoff_hz": 200.0}
FLOWS = (0.4658, 0.470)  # the model's uniform stall point (0.4612) + 1 %, and the thesis's 0.470


def _programme(flows, scales):
    return {
        "calibration": {"distortions": ["uniform"]},
        "forced": {
            "settle_s": 2.0,
            "duration_s": 6.0,
            "frequencies": [0.2],
            "sets": [
                {
                    "distortions": ["uniform"],
                    "mean_flows": list(flows),
                    "harmonics": [0, 1],
                    "directions": ["co"],
                    "max_response": 0.0025,
                    "amplitude_scales": list(scales),
                }
            ],
        },
    }


@pytest.fixture(scope="module")
def coupling(tmp_path_factory):
    """FRDs {(campaign, opset): FRD} of the term-on campaign (both flows, x1 and x2) and the term-off one
    (near stall, x2), processed with one calibration."""
    cfg = copy.deepcopy(load_config(REPO / "config" / "config.yaml"))
    sim = cfg["simulation"]
    sim["preroll_s"] = 1.0
    sim["forced_second_order"] = ["on"]
    sim["programmes"] = {"on": _programme(FLOWS, [1.0, 2.0]), "off": _programme(FLOWS[:1], [2.0])}
    validate_config(cfg)  # the schemas' defaults for the hand-written programmes (controller, rig variant, ...)
    comp = Compressor.from_yaml(REPO / cfg["model"]["compressor"])
    rig = RigConfig.from_yaml(REPO / sim["rig"])
    root = tmp_path_factory.mktemp("coupling")
    rs = stages.rig_settings({k: str(REPO / v) for k, v in PROC.items()})
    frds = {}
    cal_json = root / "calibration.json"
    for name in ("on", "off"):
        sheet = plan_campaign(name, sim, cfg["model"], comp, rig, log=lambda *a: None)
        if name == "off":
            sheet = sheet[sheet["kind"] == "forced"]
        raw, truth, out = root / name / "raw", root / name / "truth", root / name / "out"
        simulate_campaign(cfg, name, sheet, raw, truth, jobs=2, root=REPO, write_sheet=False)
        for rid in sheet["run_id"]:
            stages.run_ingest(raw / rid, out / "interim" / f"{rid}.h5")
        if name == "on":
            cal = [out / "interim" / f"{r}.h5" for r in sheet[sheet["kind"] == "calibration"]["run_id"]]
            stages.run_calibration(cal, cal_json, pitot_angles_deg=rs["pitot_angles_deg"], hw_cfg=rs["hotwire"])
        for rid in sheet[sheet["kind"] == "forced"]["run_id"]:
            stages.run_process(
                out / "interim" / f"{rid}.h5",
                cal_json,
                out / "runs" / f"{rid}.h5",
                mean_radius_m=rs["mean_radius_m"],
                hw_cfg=rs["hotwire"],
                vane_sector_deg=rs["vane_sector_deg"],
            )
        for opset, runs in opsets(sheet).items():
            frds[(name, opset)] = stages.run_transfer_stage(
                [out / "runs" / f"{r}.h5" for r in runs], sheet, opset, out / "frd" / f"{opset}.npz", anti_alias=AA
            )
    return frds, comp


def test_five_sets(coupling):
    frds, _ = coupling
    assert sorted(frds) == [
        ("off", "uniform_phi0.466x2_none"),
        ("on", "uniform_phi0.466_none"),
        ("on", "uniform_phi0.466x2_none"),
        ("on", "uniform_phi0.470_none"),
        ("on", "uniform_phi0.470x2_none"),
    ]


def test_off_diagonal_consistent_with_zero_at_every_amplitude(coupling):
    frds, _ = coupling
    ratios = []
    for key, frd in frds.items():
        g, s = np.asarray(frd.response), np.asarray(frd.std)
        for p in range(4):
            for q in (0, 1):
                if p == q:
                    continue
                ok = np.isfinite(g[p, q])
                assert ok.any(), (key, p, q)
                r = np.abs(g[p, q][ok]) / s[p, q][ok]
                assert np.all(r < 4.0), f"{key}: |g{p}{q}| / STD = {r} — coupling the linear model does not predict"
                ratios.extend(r)
        c = coupling_summary(frd)
        print(key, {k: v for k, v in c.items() if k != "per_entry_max_db"})
    # the STDs are the scatter of a zero response: median |z| / sigma = sqrt(ln 2) = 0.83 for complex Gaussian z
    assert 0.4 < np.median(ratios) < 1.6, np.median(ratios)


def test_diagonal_matches_the_linear_model(coupling):
    frds, comp = coupling
    for key, frd in frds.items():
        lin = linearize(
            solve_steady_state(comp, Distortion.uniform(), mean_flow=float(frd.metadata["mean_flow"]), n_steady=32), 16
        )
        G = lin.transfer_function(frd.frequency)
        for q in (0, 1):
            ok = np.isfinite(frd.response[q, q])
            err = np.abs(frd.response[q, q][ok] - G[q, q][ok])
            tol = 3 * frd.std[q, q][ok] + 0.05 * np.abs(G[q, q][ok])
            assert np.all(err <= tol), f"{key}: g{q}{q} {frd.response[q, q][ok]} vs model {G[q, q][ok]} (tol {tol})"
