"""Forced runs with the second-order term of psi (thesis Eq. 5.10, §5.4) against independent predictions.

* In uniform flow the term ``1/2 psi'' dphi^2`` turns a harmonic-q wave at omega into a harmonic-2q wave at
  2 omega whose amplitude follows from the LINEAR model alone (second-order perturbation theory): face-flow
  phasor D(theta) of the forced wave, forcing ``psi''/4 D^2`` on the inlet total pressure, response
  ``C (2 i omega - A)^-1 G`` — computed here from :mod:`analysis.model`, not from the simulator.
* By rotational symmetry the term cannot put any harmonic p != q at the excitation frequency.
* A run whose perturbation leaves the basin of the operating point (stalls) is an error naming the run.
* The planner's ``max_response`` cap and ``amplitude_scales`` against the model's gains.

Noise-free runs (process, measurement and once-per-revolution terms off) read through the public readers
with the true King's law (``truthtools``), as in ``test_rig_physics``.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from analysis import fourier
from analysis.config import validate_config
from analysis.model import Compressor, Distortion, linearize, solve_steady_state
from analysis.rig.campaign import load_config, make_simulator, plan_campaign
from analysis.rigdata.description import RigConfig, bessel_response

from truthtools import flow_from_hotwire, load_run

REPO = Path(__file__).resolve().parents[2]
F_ROTOR = 40.0  # Hz, 2400 rpm


def _row(phi, q, w, amp, direction, run_id, duration=4.0, settle=1.0):
    return {
        "run_id": run_id,
        "kind": "forced",
        "distortion": "uniform",
        "distortion_magnitude": 0.0,
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": phi,
        "end_flow": np.nan,
        "flow_label": f"phi{phi:.3f}",
        "controller": "none",
        "excitation_harmonic": q,
        "excitation_frequency": w,
        "excitation_amplitude_deg": amp,
        "excitation_direction": direction,
        "rotor_speed_rpm": 2400.0,
        "screen_step_deg": np.nan,
        "duration_s": duration,
        "settle_s": settle,
        "seed": 7,
        "rig_variant": "nominal",
    }


def _simulator(second_order: bool, quiet: bool = True):
    cfg = copy.deepcopy(load_config(REPO / "config" / "config.yaml"))
    sim = cfg["simulation"]
    sim["forced_second_order"] = ["t"] if second_order else []
    sim["preroll_s"] = 1.0
    if quiet:
        sim["process_noise"].update(p_t1_rms=0.0, p_s6_rms=0.0)
        sim["measurement_noise"].update(white_rms=0.0, one_over_f_rms=0.0, electronic_V=0.0)
        sim["once_per_rev"] = {"uniform": [0.0] * 4, "per_dynamic_head": [0.0] * 4}
        sim["modulation"] = {"epsilon": 0.0}
    return make_simulator(cfg, "t", REPO)


def _correlate(x, t, f_hz):
    """Phasor X of x(t) = Re(X e^{i 2 pi f t}) over whole periods: 2 mean(x e^{-i 2 pi f t}), per column."""
    return 2 * (x * np.exp(-2j * np.pi * f_hz * t)[:, None]).mean(axis=0)


def _measured(tmp, run_id, f_hz, n=3):
    """Real-coefficient phasors [c0, c1, s1, ..] (2n+1,) of the flow at the sensors, and the vane phasors (12,)."""
    man, tr, hw, agv = load_run(tmp / "raw", tmp / "truth", run_id)
    t = hw.time - hw.time[0]
    flow = flow_from_hotwire(hw, tr)
    S = fourier.synthesis_matrix(n, np.deg2rad(hw.sensor_angles_deg))
    coeffs = (flow - flow.mean(axis=0)) @ np.linalg.pinv(S).T
    off, drift = float(tr["instruments"]["agv_clock_offset"]), float(tr["instruments"]["agv_clock_drift"])
    t_daq = (agv.time - off) / (1 + drift) - hw.time[0]
    T = t[-1] + t[1]
    sel = (t_daq >= 0) & (t_daq < T)
    return _correlate(coeffs, t, f_hz), _correlate(np.deg2rad(agv.deflection_deg[sel]), t_daq[sel], f_hz), tr


@pytest.fixture(scope="module")
def uniform_runs(tmp_path_factory):
    """One co-rotating harmonic-1 run at phi = 0.50, omega = 0.2, 1.5 deg (third-order effects ~0.5 %): with and
    without the term (noise off)."""
    tmp = tmp_path_factory.mktemp("second_order")
    row_on = _row(0.50, 1, 0.2, 1.5, "co", "on")
    row_off = _row(0.50, 1, 0.2, 1.5, "co", "off")
    _simulator(True).run(row_on, tmp / "raw", tmp / "truth")
    _simulator(False).run(row_off, tmp / "raw", tmp / "truth")
    return tmp


def _second_order_prediction(U_vanes, phi, w):
    """Sensor-plane real-coefficient phasors (7,) at 2 w from the linear model and Eq. 5.10 (see module doc)."""
    comp = Compressor.from_yaml(REPO / "config" / "compressors" / "mit_three_stage.yaml")
    rig = RigConfig.from_yaml(REPO / "config" / "rigs" / "mit_three_stage.yaml")
    lin = linearize(solve_steady_state(comp, Distortion.uniform(), mean_flow=phi, model="xhg", n_steady=32), 16)
    from analysis.rigdata.description import vane_coefficient_matrix

    m, n = lin.C.shape[0], lin.A.shape[0]
    Mv = vane_coefficient_matrix(rig.vane_angles_deg, 16, rig["agvs"]["spacing_deg"])
    U = Mv @ U_vanes  # AGV coefficient phasor (rad)
    face = np.linalg.solve(1j * w * np.eye(n) - lin.A, lin.Bz @ U)[:m] + lin.E[:m] @ U
    th = fourier.grid(128)
    D = fourier.synthesis_matrix(16, th) @ face  # complex face-flow phasor on the annulus
    curv = np.polyval(np.polyder(comp.psi_coeffs, 2), phi)
    Q2 = fourier.analysis_matrix(16, 128) @ (0.25 * curv * D * D)  # dp_t1 phasor at 2 w
    Y2 = lin.C @ np.linalg.solve(2j * w * np.eye(n) - lin.A, lin.G[:, :m] @ Q2)
    return Y2[:7], lin


def test_second_harmonic_at_twice_the_frequency_is_the_second_order_prediction(uniform_runs):
    w = 0.2
    f2 = 2 * w * F_ROTOR
    Y_on, _, _ = _measured(uniform_runs, "on", f2)
    Y_off, _, _ = _measured(uniform_runs, "off", f2)
    _, U, _ = _measured(uniform_runs, "on", w * F_ROTOR)
    pred, _ = _second_order_prediction(U, 0.50, w)
    pred = pred * bessel_response(f2)  # anti-alias filter at 2 w
    c2 = slice(3, 5)  # c2, s2
    assert np.abs(pred[c2]).max() > 1e-4, "the prediction must be measurable"
    err = np.abs(Y_on[c2] - pred[c2]).max() / np.abs(pred[c2]).max()
    assert err < 0.05, f"harmonic 2 at 2 omega: simulated {Y_on[c2]}, second-order theory {pred[c2]} ({err:.1%})"
    # without the term the linear simulator has nothing at 2 omega
    assert np.abs(Y_off[c2]).max() < 0.01 * np.abs(pred[c2]).max()


def test_no_other_harmonic_at_the_excitation_frequency(uniform_runs):
    """Uniform flow is rotationally symmetric: the term keeps the response at omega in harmonic q (here 1)."""
    Y, _, _ = _measured(uniform_runs, "on", 0.2 * F_ROTOR)
    first = np.abs(Y[1:3]).max()
    others = np.abs(np.concatenate([Y[:1], Y[3:]])).max()
    assert others < 1e-3 * first, f"|other harmonics at omega| / |harmonic 1| = {others / first:.2e}"


def test_stalling_forced_run_is_an_error(tmp_path):
    """2 deg co-rotating at the first mode, 1 % above the uniform stall point: the term stalls the run."""
    row = _row(0.4658, 1, 0.325, 2.0, "co", "stalls", duration=2.0, settle=1.0)
    with pytest.raises(FloatingPointError, match=r"run stalls: .*stalled"):
        _simulator(True, quiet=False).run(row, tmp_path / "raw", tmp_path / "truth")


def test_planner_caps_the_predicted_response_and_scales_variants():
    cfg = load_config(REPO / "config" / "config.yaml")
    comp = Compressor.from_yaml(REPO / cfg["model"]["compressor"])
    rig = RigConfig.from_yaml(REPO / cfg["simulation"]["rig"])
    sim = copy.deepcopy(cfg["simulation"])
    cap = 0.002
    sim["programmes"] = {
        "t": {
            "forced": {
                "duration_s": 10.0,
                "frequencies": [0.2, 0.35, 1.5],
                "sets": [
                    {
                        "distortions": ["uniform"],
                        "mean_flows": [0.47],
                        "harmonics": [0, 1],
                        "directions": ["counter", "co"],
                        "max_response": cap,
                        "amplitude_scales": [1.0, 2.0],
                    }
                ],
            }
        }
    }
    validate_config({**cfg, "simulation": sim})  # the programme's optional keys, as the CLI and workflow fill them
    sheet = plan_campaign("t", sim, cfg["model"], comp, rig, log=lambda *a: None)
    lin = linearize(solve_steady_state(comp, Distortion.uniform(), mean_flow=0.47, n_steady=32), 16)
    base = sheet[~sheet["flow_label"].str.endswith("x2")]
    assert len(base) == 9 and len(sheet) == 18
    capped = 0
    for _, r in base.iterrows():
        q, w = int(r["excitation_harmonic"]), float(r["excitation_frequency"])
        signed = [-w, w] if q == 0 else [w if r["excitation_direction"] == "co" else -w]
        face = np.exp(-np.arange(4) * comp.x_m)[:, None]  # sensors (x_m) -> compressor face, e^{-p x_m}
        gain = (np.abs(lin.transfer_function(signed, outputs=(0, 1, 2, 3), inputs=(q,)))[:, 0] * face).max()
        response = gain * np.deg2rad(r["excitation_amplitude_deg"])
        assert response <= cap * 1.001, (r["run_id"], response)
        assert r["excitation_amplitude_deg"] <= (2.0 if abs(w - 0.35) < 0.05 else 5.0)
        capped += response > 0.99 * cap
        twin = sheet[sheet["run_id"] == r["run_id"].replace("phi0.470_", "phi0.470_x2_")].iloc[0]
        assert twin["excitation_amplitude_deg"] == pytest.approx(2 * r["excitation_amplitude_deg"], abs=1e-3)
        assert twin["flow_label"] == "phi0.470 x2"
    assert capped >= 1, "the co-rotating run at the first mode must be capped"
