"""LQG design of §5.2.1: stable on its design model, Kalman bandwidth in 1-2 omega_r (thesis), the reduced
plant's g_pq match the full model's up to 2 omega_r, 8-10 controller states, the design model's stall point
at its target; and it stabilizes the XHG loop below the open-loop stall point (thesis: 0.455 at 0.8 heads)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.config import load_config
from analysis.control.lqg import ReducedSlopeCompressor, design_lqg, modal_reduce, rig_lqg_settings
from analysis.control.products import ControlSetup

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def design():
    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    setup = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    lq = rig_lqg_settings(setup.rig)
    des = design_lqg(
        setup.settings, setup.compressor, setup.distortion("d08"), setup.structure("upstream_16"), lq, lq.targets["d08"]
    )
    return setup, lq, des


def test_lqg_design_model_properties(design):
    setup, lq, des = design
    ref = yaml.safe_load((REPO / "config/thesis_reference_ch5.yaml").read_text())
    lo, hi = ref["kalman_bandwidth_omega_r"]
    assert lo <= des.bandwidth <= hi
    assert des.design_closed_loop.real.max() < 0  # full LQG on the (unreduced) design model
    assert des.reduced_controller_closed_loop.real.max() < 0
    n_lo, n_hi = ref["lqg_controller_states"]
    assert n_lo <= des.controller.n_states <= n_hi
    assert des.gpq_error < 1e-2  # reduced vs full g_pq, |omega| <= 2 omega_r
    assert des.design_stall == pytest.approx(lq.targets["d08"], abs=5e-4)
    assert 0 < des.slope_factor < 1  # the slope left of the peak was reduced


def test_lqg_extends_the_xhg_range(design):
    setup, _, des = design
    ol = setup.stall("d08", None).mean_flow
    cl = setup.stall("d08", des.controller).mean_flow
    assert cl < ol - 0.003


def test_reduced_slope_is_continuous_at_the_peak(design):
    setup, _, _ = design
    c = ReducedSlopeCompressor.of(setup.compressor, 0.4)
    p = c.phi_peak
    assert float(c.psi(p - 1e-9)) == pytest.approx(float(c.psi(p + 1e-9)), abs=1e-8)
    assert abs(float(c.dpsi_dphi(p - 1e-9))) < 1e-6 and abs(float(c.dpsi_dphi(p + 1e-9))) < 1e-6
    assert float(c.dpsi_dphi(p - 0.05)) == pytest.approx(0.4 * float(setup.compressor.dpsi_dphi(p - 0.05)))


def test_modal_reduce_keeps_the_selected_modes_exactly():
    rng = np.random.default_rng(3)
    lam = np.array([-0.1, -0.2, -5.0, -8.0])
    V = rng.standard_normal((4, 4))
    A = V @ np.diag(lam) @ np.linalg.inv(V)
    B, C, D = rng.standard_normal((4, 2)), rng.standard_normal((2, 4)), np.zeros((2, 2))
    (Ar, Br, Cr, Dr), k = modal_reduce(A, B, C, D, lambda z: abs(z) < 1)
    assert k == 2
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(Ar).real), [-0.2, -0.1], atol=1e-10)
    # residualization matches the DC gain exactly
    np.testing.assert_allclose(-Cr @ np.linalg.solve(Ar, Br) + Dr, -C @ np.linalg.solve(A, B), atol=1e-10)
