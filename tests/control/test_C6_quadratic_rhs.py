"""The quadratic model's right-hand side with its quadratic term as one formed map (``QuadraticModel.quadratic``)
is the plain formula ``A x + Ainv (P (psi''/2 dphi^2))`` of Eq. 5.10 to round-off; its analytic Jacobian is the
central difference of the right-hand side, and LSODA's steps with it end where its finite-difference steps end
(helper C6, issue 11)."""

from __future__ import annotations

import numpy as np


def _plain_rhs(qm, x):
    """The term by term formula: synthesis, half curvature times dphi^2 on the grid, analysis, A_phidot^-1."""
    dphi = qm.S @ x[: qm.m]
    q = qm.P @ (qm.half_curv * dphi * dphi)
    out = qm.lin.A @ x
    out[: qm.m] += qm.Ainv @ q
    return out


def test_rhs_is_the_plain_formula_to_round_off(qm):
    rng = np.random.default_rng(6)
    for amplitude in (1e-4, 0.03, 0.3):
        x = qm.initial_state(amplitude) + amplitude * 0.1 * rng.standard_normal(qm.lin.n_states)
        ref = _plain_rhs(qm, x)
        np.testing.assert_allclose(qm.rhs(0.0, x), ref, rtol=1e-12, atol=1e-15 * np.abs(ref).max())


def test_quadratic_map_is_ainv_analysis_curvature(qm):
    w = np.random.default_rng(7).standard_normal(qm.S.shape[0])
    ref = qm.Ainv @ (qm.P @ (qm.half_curv * w))
    np.testing.assert_allclose(qm.quadratic @ w, ref, rtol=1e-12, atol=1e-14 * np.abs(ref).max())


def test_jacobian_is_the_central_difference_of_rhs(qm):
    x = qm.initial_state(0.05)
    h = 1e-6
    n = qm.lin.n_states
    fd = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        fd[:, j] = (qm.rhs(0.0, x + e) - qm.rhs(0.0, x - e)) / (2 * h)
    J = qm.jacobian(0.0, x)
    # rhs is quadratic: the central difference is exact up to round-off
    np.testing.assert_allclose(J, fd, rtol=0, atol=1e-7 * np.abs(J).max())


def test_steps_with_the_jacobian_follow_the_finite_difference_steps(qm):
    """LSODA with the analytic Jacobian (used: its stiff steps call it) ends where it ends with its own finite
    differences, to the tolerances."""
    from analysis.control.nonlinear import lsoda_steps

    x0 = qm.initial_state(0.001)
    calls = []

    def counted(t, x):
        calls.append(t)
        return qm.jacobian(t, x)

    ends = []
    for jac in (None, counted):
        y = None
        for y in lsoda_steps(qm.rhs, x0, 300.0, rtol=1e-6, atol=1e-9, jac=jac):
            assert y is not None
        ends.append(y.copy())
    assert calls
    np.testing.assert_allclose(ends[1], ends[0], rtol=0, atol=1e-6 * np.abs(ends[0]).max())
    assert qm.returns(0.001) and not qm.returns(0.3)
