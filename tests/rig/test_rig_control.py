"""The simulator's controllers (issue 10, item 5) against independent references.

* The constant-gain path is the physical DF law of Eq. 5.1 on a travelling wave (16 and 8 hot-wires).
* The simulator's sampled closed loop (its own augmented system: 12 servos, 16 filtered wires, exact ZOH at
  1 kHz, held over a 500 Hz control period, one sample of delay) has the same dominant eigenvalues as the
  control package's independently built loop (harmonic channels, :func:`analysis.control.loop.discrete_loop`)
  for DF and for the dynamic LQG controller — the LQG is stepped exactly like the rest of the loop.
* A closed-loop stall run (the ci campaign's, DF at 1.9 dynamic heads) stalls within 0.5 % of the model's
  closed-loop stall point.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis import fourier
from analysis.config import load_config
from analysis.rig.campaign import make_simulator
from analysis.rig.instruments import Servo
from analysis.rig.runs.loop import loop_system, sampled_loop_eigenvalues
from analysis.rigdata.description import vane_coefficient_matrix
from analysis.rigdata.formats import read_run_sheet

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cfg():
    return load_config(REPO / "config/config.yaml")


@pytest.fixture(scope="module")
def sim(cfg):
    return make_simulator(cfg, "test", REPO)


@pytest.fixture(scope="module")
def setup(cfg):
    from analysis.control.products import ControlSetup

    return ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)


def _row(sim, controller, distortion="d19", mean_flow=0.468):
    return {
        "run_id": f"test_{controller}",
        "distortion": distortion,
        "distortion_magnitude": {"d19": 1.9, "d08": 0.8}[distortion],
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": mean_flow,
        "controller": controller,
    }


@pytest.mark.parametrize("name, wires", [("DF", 16), ("DF-8", 8)])
def test_constant_gain_is_the_df_law_on_a_travelling_wave(sim, name, wires):
    """dgamma(theta) = k dphi(theta - beta_n) harmonic by harmonic (Eq. 5.1 with Table 5.1's phases): a wave
    cos(n theta - a) at the wires commands the vanes k_nn cos(n (theta - beta_n/n) - a)."""
    ctrl, truth = sim.controller(name)
    spec = sim.rig["control"]["controllers"]["DF"]
    th_s, th_a = sim.theta_s, sim.theta_a
    assert ctrl.n_states == 0 and ctrl.Dk.shape == (12, 16)
    if wires == 8:
        assert np.all(ctrl.Dk[:, 1::2] == 0)  # every other wire unused
    for n in (1, 2, 3):
        a = 0.7
        reading = np.cos(n * th_s - a)
        k, beta = spec[f"k{n}{n}"], np.deg2rad(spec[f"b{n}{n}"])
        expect = k * np.cos(n * th_a - beta - a)
        assert np.allclose(ctrl.Dk @ reading, expect, atol=1e-12)


def _sim_loop_eigs(sim, lin, ctrl):
    """Dominant eigenvalues of the simulator's own sampled loop, nominal servos (no bandwidth mismatch)."""
    a = sim.rig["agvs"]
    bw = 2 * np.pi * sim.rig.rotor_frequency_hz * a["servo_bandwidth_rotor_freq"]
    z = a["servo_damping"]
    wn = bw / np.sqrt(1 - 2 * z**2 + np.sqrt((1 - 2 * z**2) ** 2 + 1))  # -3 dB bandwidth -> omega_n
    servo = Servo(omega_n=np.full(12, wn), damping=z, limit_deg=float(a["deflection_limit_deg"]), fs_hz=sim.fs)
    from analysis.rig.dynamics import lifted

    Mv = vane_coefficient_matrix(sim.rig.vane_angles_deg, sim.N, sim.rig["agvs"]["spacing_deg"])
    S = fourier.synthesis_matrix(sim.N, sim.theta_s)
    L = loop_system(sim, lin, servo, Mv, S)
    Phi, Gam = lifted(L["A"], L["B"], sim.h)
    return sampled_loop_eigenvalues(sim, Phi, Gam[:, :12], ctrl, L["Cy"])[1]


def _match(lam_a, lam_b, k=6):
    """The k least-stable of lam_a each have a partner in lam_b."""
    for z in lam_a[:k]:
        assert np.min(np.abs(lam_b - z)) < 1e-6 * max(1.0, abs(z)), (z, lam_b[:10])


@pytest.mark.parametrize("name", ["DF", "LQG"])
def test_simulated_loop_equals_the_control_packages_loop(sim, setup, name):
    from analysis.control.loop import discrete_loop

    row = _row(sim, name)
    ctrl, _ = sim.controller(name, row)
    lin = sim.operating_point(row)[1]
    if name == "LQG":
        harm = sim.lqg_designs[("d19", 1.9, 120.0)].controller  # the design on harmonics
    else:
        harm = setup.controller("DF")
    ref = discrete_loop(lin, setup.structure("upstream_16"), harm).eigenvalues
    lam = _sim_loop_eigs(sim, lin, ctrl)
    _match(ref, lam)
    _match(lam, ref)
    assert ref.real.max() < 0  # 0.468 is below the open-loop stall point
    assert lin.least_stable().growth_rate > 0


def test_unknown_controller_and_lqg_without_target_are_named(sim):
    with pytest.raises(ValueError, match="no controller 'XX'"):
        sim.controller("XX")
    with pytest.raises(ValueError, match="control.lqg.targets has no distortion 'd05'"):
        sim.controller("LQG", {**_row(sim, "LQG"), "distortion": "d05"})


def test_ci_closed_loop_stall_run_stalls_at_the_model_closed_loop_point(sim, setup, tmp_path):
    """The ci campaign's one closed-loop stall run (DF, 1.9 dynamic heads): the simulator's own stall (the flow
    set point where the face mean flow collapsed) within 0.5 % of the model's closed-loop stall point, and the
    simulated linear loop's neutral flow (its servos' bandwidth mismatch) within 0.2 %."""
    import h5py

    sheet = read_run_sheet(REPO / "config/campaigns/ci.tsv")
    rows = sheet[(sheet["kind"] == "stall") & (sheet["controller"] != "none")]
    assert len(rows) == 1  # the ci campaign keeps exactly one
    row = rows.iloc[0].to_dict()
    sim.run(row, tmp_path / "raw", tmp_path / "truth")
    model = setup.stall("d19", "DF").mean_flow
    with h5py.File(tmp_path / "truth" / row["run_id"] / "truth.h5") as f:
        stalled = f["stall/stalled"][()]
        at = float(f["stall/mean_flow_setpoint_at_stall"][()])
        linear = float(f["controller/linear_loop_stall_point"][()])
    assert stalled == 1
    assert abs(linear / model - 1) < 2e-3, (linear, model)
    assert abs(at / model - 1) < 5e-3, (at, model)
    assert at < float(row["mean_flow"]) / 1.01  # below the open-loop stall point
