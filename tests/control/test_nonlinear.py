"""Eq. 5.10 quadratic model: the added term is exactly quadratic and is 1/2 psi''(phi_s) dphi^2 projected on the
harmonics (checked on a fine independent grid); small perturbations return at the linear rate."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.config import load_config
from analysis import fourier
from analysis.control.products import ControlSetup

REPO = Path(__file__).resolve().parents[2]


def test_quadratic_term_is_half_psi_second_derivative_times_dphi_squared(qm):
    x = qm.initial_state(0.02)
    lin = qm.lin
    nl = qm.rhs(0.0, x) - lin.A @ x
    nl2 = qm.rhs(0.0, 2 * x) - lin.A @ (2 * x)
    np.testing.assert_allclose(nl2, 4 * nl, atol=1e-14)  # exactly quadratic
    # independent: 1/2 psi'' dphi^2 on a fine grid, projected by FFT, through A_phidot^-1
    th = fourier.grid(512)
    dphi = fourier.synthesize(x[: qm.m], th)
    curv = np.polyval(np.polyder(lin.steady.compressor.psi_coeffs, 2), lin.steady.flow_at(th))
    q = fourier.analyze(0.5 * curv * dphi**2, lin.n_harmonics)
    np.testing.assert_allclose(nl[: qm.m], qm.Ainv @ q, atol=1e-12)
    assert np.all(nl[qm.m :] == 0)


def test_initial_state_has_the_requested_peak(qm):
    x = qm.initial_state(0.03)
    th = fourier.grid(720)
    assert np.abs(fourier.synthesize(x[: qm.m], th)).max() == pytest.approx(0.03, rel=2e-3)


def test_small_perturbation_follows_the_linear_model(qm):
    """From 1e-4 the quadratic model is the linear one to O(amplitude): exp(A t) x0 at t = 20."""
    import scipy.linalg
    from scipy.integrate import solve_ivp

    x0 = qm.initial_state(1e-4)
    sol = solve_ivp(qm.rhs, (0.0, 20.0), x0, method="LSODA", rtol=1e-9, atol=1e-14)
    lin = scipy.linalg.expm(qm.lin.A * 20.0) @ x0
    assert np.abs(sol.y[:, -1] - lin).max() < 2e-3 * np.abs(lin).max()


def test_saturated_loop_with_a_wide_limit_is_the_linear_loop():
    """With a limit never reached, the clipped simulation returns exactly where the linear loop is stable."""
    from analysis.control.loop import discrete_loop
    from analysis.control.saturation import saturated_returns

    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    setup = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    setup.settings = setup.settings.with_harmonics(16, 8)
    st = setup.structure("upstream_16")
    c = setup.controllers["DF"]
    solver = setup.settings.solver(setup.compressor, setup.distortion("d08"))
    for phi in (0.430, 0.455):
        lin = solver.linear(phi)
        stable = discrete_loop(lin, st, c).growth_rate < -0.01
        assert saturated_returns(lin, st, c, 10.0, 1e-3, 600) == stable
    # a tight limit with a large start does not return where the linear loop does
    lin = solver.linear(0.445)
    assert discrete_loop(lin, st, c).growth_rate < 0
    assert not saturated_returns(lin, st, c, np.deg2rad(1.0), 0.1, 600)
