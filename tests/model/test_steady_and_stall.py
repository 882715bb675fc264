"""Steady state residuals, convergence with harmonics, throttle operation and the stall point."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis import fourier
from analysis.model import Compressor, Distortion, SteadyStateError, dc60, linearize, solve_steady_state, stall_point

COMP = Compressor.mit_three_stage()
D19 = Distortion.square(1.9, 120, 180)
REF = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "thesis_reference.yaml").read_text())


@pytest.mark.parametrize("model", ["basic", "xhg"])
def test_steady_state_satisfies_equations_on_independent_grid(model):
    op = solve_steady_state(COMP, D19, 0.50, model=model, n_steady=24)
    th = fourier.grid(3000)  # not the solver's grid
    phi = op.flow_at(th)
    dphi = fourier.synthesize(fourier.d_theta(24) @ op.phi, th)
    pt1 = fourier.synthesize(op.inlet_total_pressure, th)
    if model == "basic":
        res = -COMP.psi(phi) + COMP.mu_r * dphi + op.plenum_pressure - pt1
    else:
        lr = fourier.synthesize(op.loss_rotor, th)
        res = -COMP.psi_i(phi) + lr + (1 - COMP.reaction) * COMP.loss(phi) + COMP.mu_r * dphi + op.plenum_pressure - pt1
        # Eq. 3.66: tau_r dl_r/dtheta = -l_r + l_rs, tau_r = tau_f b_r / phi
        dlr = fourier.synthesize(fourier.d_theta(24) @ op.loss_rotor, th)
        res2 = COMP.tau_f * COMP.b_r * dlr - phi * (COMP.reaction * COMP.loss(phi) - lr)
        np.testing.assert_allclose(fourier.analyze(res2, 24), 0, atol=1e-10)
    # the Galerkin solution annihilates harmonics 0..n of the residual
    np.testing.assert_allclose(fourier.analyze(res, 24), 0, atol=1e-10)
    # and the mean flow is the requested one
    assert abs(phi.mean() - 0.50) < 1e-12


def test_throttle_operation_recovers_mean_flow():
    op = solve_steady_state(COMP, D19, 0.49, n_steady=16)
    op2 = solve_steady_state(COMP, D19, throttle=op.throttle_constant, n_steady=16)
    assert abs(op2.mean_flow - 0.49) < 1e-8


def test_stall_point_converges_with_harmonics():
    values = {}
    for ns, npert in [(12, 6), (24, 12), (32, 16), (48, 24)]:
        values[(ns, npert)] = stall_point(COMP, D19, n_steady=ns, n_perturbation=npert).mean_flow
    v = list(values.values())
    # diagnostics: the 12/6 value is within 1e-3 of the 48/24 reference, 32/16 within 2e-4
    assert abs(v[0] - v[-1]) < 1e-3
    assert abs(v[2] - v[-1]) < 2e-4
    assert abs(v[1] - v[-1]) <= abs(v[0] - v[-1]) + 1e-5


def test_eigenvalues_converge_with_harmonics():
    op32 = solve_steady_state(COMP, D19, 0.47, n_steady=32)
    op48 = solve_steady_state(COMP, D19, 0.47, n_steady=48)
    m16 = {m.number: m.eigenvalue for m in linearize(op32, 16).modes(radius=1.6) if m.number >= 0}
    m24 = {m.number: m.eigenvalue for m in linearize(op48, 24).modes(radius=1.6) if m.number >= 0}
    for k in range(4):
        assert abs(m16[k] - m24[k]) < 2e-3


def test_neutral_mode_is_neutral_and_stable_above():
    sp = stall_point(COMP, D19)
    assert abs(sp.eigenvalue.real) < 1e-5
    lin_above = linearize(solve_steady_state(COMP, D19, sp.mean_flow + 0.005), 16)
    assert lin_above.least_stable().growth_rate < 0
    lin_below = linearize(solve_steady_state(COMP, D19, sp.mean_flow - 0.005), 16)
    assert lin_below.least_stable().growth_rate > 0


def test_dc60_square_distortion_analytic():
    # square 120 deg of depth d: mean -d/3, worst 60 deg -d  ->  DC(60) = (2/3) d / q
    th = fourier.grid(3600)
    p = D19.total_pressure(th, reference_flow=0.47)
    q = 0.5 * 0.47**2
    assert abs(dc60(p, th, q) - 2.0 / 3.0 * 1.9) < 1e-9


def test_square_distortion_coefficients_match_profile():
    coeffs = D19.coefficients(200, reference_flow=0.5)
    th = np.array([0.3, 1.0, 3.1, 4.0, 5.9])  # away from the edges at 120 and 240 deg
    np.testing.assert_allclose(fourier.synthesize(coeffs, th), D19.total_pressure(th, 0.5), atol=4e-3)
    assert abs(coeffs[0] - (-1.9 * 0.125 / 3.0)) < 1e-14


# ------------------------------------------------------------------------- errors
def test_bad_mean_flow():
    with pytest.raises(ValueError, match="mean_flow must be a positive"):
        solve_steady_state(COMP, D19, -0.1)
    with pytest.raises(ValueError, match="mean_flow must be a positive"):
        solve_steady_state(COMP, D19, 0.0)


@pytest.mark.parametrize("extent", [0.0, -10.0, 360.5])
def test_bad_extent(extent):
    with pytest.raises(ValueError, match=r"extent_deg must lie in \(0, 360\]"):
        Distortion.square(1.9, extent)


def test_too_few_harmonics():
    op = solve_steady_state(COMP, D19, 0.5, n_steady=8)
    with pytest.raises(ValueError, match="n_perturbation = 16 exceeds the steady-flow harmonics n_steady = 8"):
        linearize(op, 16)
    with pytest.raises(ValueError, match="too few harmonics"):
        stall_point(COMP, D19, n_steady=4, n_perturbation=2)
    lin = linearize(op, 2)
    with pytest.raises(ValueError, match="harmonic 3 requested"):
        lin.transfer_function([0.5])


def test_non_converging_solve_raises_instead_of_returning():
    with pytest.raises(SteadyStateError, match="did not converge"):
        solve_steady_state(COMP, D19, 0.5, max_iter=1, tol=1e-15)


def test_reversed_flow_is_rejected():
    with pytest.raises(SteadyStateError):
        solve_steady_state(COMP, Distortion.square(40.0, 120, 180), 0.40)


def test_unknown_model():
    with pytest.raises(ValueError, match="model must be one of"):
        solve_steady_state(COMP, D19, 0.5, model="moore")


def test_basic_model_stall_point_uniform_is_peak_and_distorted_converges():
    # uniform basic model: neutral where d psi/d phi = 0, i.e. at the peak of the parabola
    peak = -COMP.psi_coeffs[1] / (2 * COMP.psi_coeffs[0])
    sp_u = stall_point(COMP, Distortion.uniform(), model="basic", n_steady=8, n_perturbation=4)
    assert abs(sp_u.mean_flow - peak) < 1e-5
    # distorted: with modes restricted to dominant harmonic <= 3 the stall point converges with harmonics,
    # and lies above the extended model's (thesis §4.1.2: the basic model predicts a higher stalling flow)
    v = [
        stall_point(COMP, D19, model="basic", n_steady=ns, n_perturbation=npt, flow_range=(0.36, 0.62)).mean_flow
        for ns, npt in [(16, 8), (32, 16), (48, 24)]
    ]
    assert abs(v[1] - v[2]) < 5e-4 and abs(v[0] - v[2]) < 2e-3
    assert v[2] > stall_point(COMP, D19).mean_flow + 0.02
