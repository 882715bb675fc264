"""The simulator's closed loop without its per-step temporaries (slice S3 of issue 11) against the loop written out
with whole products and sums, as the simulator stepped it before: the servos, plant and filters advanced by one
exact ZOH step at a time (``x <- Phi x + Gc c + Gw w``), the command computed from each control sample, limited to
±15° and held from the next.

* DF (a constant gain) and LQG (a dynamic controller with its own states), at 0.468 (below the open-loop stall
  point: the open-loop plant is unstable), with a small reference, and with a large one that saturates the vanes
  (the ±15° limit is the loop's one nonlinearity): commands, flows at x_m, vane deflections and the truth group
  bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis import fourier
from analysis.config import load_config
from analysis.rig.campaign import make_simulator
from analysis.rig.dynamics import lifted
from analysis.rig.instruments import Servo
from analysis.rig.runs.loop import (
    closed_loop,
    controller,
    controller_view,
    loop_system,
    sampled_loop_eigenvalues,
)
from analysis.rigdata.description import vane_coefficient_matrix

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def sim():
    return make_simulator(load_config(REPO / "config/config.yaml"), "test", REPO)


def _row(name):
    return {
        "run_id": f"test_{name}",
        "distortion": "d19",
        "distortion_magnitude": 1.9,
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": 0.468,
        "controller": name,
    }


def _per_step_loop(sim, lin, servo, Mv, S, W, reference, dist_1rev, rng, row):
    """The closed loop stepped with whole products (the simulator's loop before slice S3, line for line)."""
    ctrl, truth = controller(sim, str(row["controller"]), row)
    n_ctrl, n_sim = reference.shape[0], W.shape[0]
    L = loop_system(sim, lin, servo, Mv, S)
    nv, Cy = L["nv"], L["Cy"]
    Phi, Gam = lifted(L["A"], L["B"], sim.h)
    Gc, Gw = Gam[:, :nv], Gam[:, nv:]
    extra = controller_view(sim, dist_1rev, rng, n_ctrl)
    Kp_deg = np.rad2deg(ctrl.Dk)
    KpCy = Kp_deg @ Cy
    xk = np.zeros(ctrl.n_states)
    GW = W @ Gw.T
    X = np.empty((n_sim, Phi.shape[0]))
    commands = np.zeros((n_ctrl, nv))
    lim = servo.limit_deg
    x = np.zeros(Phi.shape[0])
    nxt = np.clip(reference[0], -lim, lim)
    for j in range(n_sim):
        X[j] = x
        if j % sim.decim == 0:
            k = j // sim.decim
            c = nxt
            commands[k] = c
            gc = Gc @ c
            u = KpCy @ x + Kp_deg @ extra[k]
            if ctrl.n_states > 0:
                y = Cy @ x + extra[k]
                u = u + np.rad2deg(ctrl.Ck) @ xk
                xk = ctrl.Ak @ xk + ctrl.Bk @ y
            nxt = np.clip(u + reference[min(k + 1, n_ctrl - 1)], -lim, lim)
        x = Phi @ x + gc + GW[j]
    zcl, lam = sampled_loop_eigenvalues(sim, Phi, Gc, ctrl, Cy)
    truth["computational_delay_samples"] = (1, "1")
    truth["control_rate"] = (sim.daq_rate, "Hz")
    truth["closed_loop_max_abs_z"] = (float(np.abs(zcl).max()), "1")
    truth["closed_loop_eigenvalues"] = (lam[:20], "omega_r")
    truth["saturated_fraction"] = (float(np.mean(np.abs(commands) >= lim - 1e-9)), "1")
    return commands, X @ L["Cout"].T, X @ L["Cvane"].T, truth


def _inputs(sim, amplitude_deg, n_ctrl=1500, seed=3):
    """Servos, vane and sensor matrices, process noise, a counter-rotating harmonic-1 reference, once-per-rev."""
    rng = np.random.default_rng(seed)
    N, m = sim.N, fourier.n_coefficients(sim.N)
    servo = Servo.from_rig(sim.rig, rng, sim.fs)
    Mv = vane_coefficient_matrix(sim.rig.vane_angles_deg, N, sim.rig["agvs"]["spacing_deg"])
    S = fourier.synthesis_matrix(N, sim.theta_s)
    n_sim = n_ctrl * sim.decim
    W = 2e-3 * rng.standard_normal((n_sim, m + 1))
    t = np.arange(n_ctrl) / sim.daq_rate
    reference = amplitude_deg * np.cos(2 * np.pi * 9.0 * t[:, None] + sim.theta_a[None, :])
    dist_1rev = 1e-3 * np.sin(2 * np.pi * 40.0 * np.arange(n_sim)[:, None] / sim.fs + sim.theta_s[None, :])
    return servo, Mv, S, W, reference, dist_1rev


@pytest.mark.parametrize("name, amplitude", [("DF", 2.0), ("DF", 40.0), ("LQG", 2.0), ("LQG", 40.0)])
def test_closed_loop_is_the_loop_with_whole_products_bit_for_bit(sim, name, amplitude):
    row = _row(name)
    lin = sim.operating_point(row)[1]
    args = _inputs(sim, amplitude)
    ref = _per_step_loop(sim, lin, *args, np.random.default_rng(7), row)
    got = closed_loop(sim, lin, *args, np.random.default_rng(7), row)
    for a, b in zip(got[:3], ref[:3]):
        assert a.shape == b.shape and np.array_equal(a, b)
    saturated = ref[3]["saturated_fraction"][0]
    assert (saturated > 0.05) if amplitude > 15 else (saturated == 0)  # the limit is exercised, or not at all
    assert got[3].keys() == ref[3].keys()
    for key, value in ref[3].items():  # (value, unit) pairs, and the controller's name
        pairs = zip(value, got[3][key]) if isinstance(value, tuple) else [(value, got[3][key])]
        assert all(np.array_equal(np.asarray(a), np.asarray(b)) for a, b in pairs), key
    assert ref[3]["closed_loop_max_abs_z"][0] < 1 and lin.least_stable().growth_rate > 0
