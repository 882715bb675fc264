"""The refinement's residual/Jacobian split, the pole-only unpacking and the unchecked QR solve of the damping trials.

Independent expectations: central finite differences of the residual (the analytic Jacobian of
:func:`analysis.sysid.refine.jacobian`, complex and real conjugate-pair models, one and several channels),
:meth:`PoleResidueParameters.unpack` (the poles :meth:`PoleResidueParameters.bounded` checks), ``scipy.linalg.lstsq`` on the
damped system ``[Rj; sqrt(lam) I] x = [-qtr; 0]`` and LAPACK's own condition estimate (``dtrcon``) of its factor,
which the damping trials skip because the bound of :func:`analysis.sysid.refine._damped_step` guarantees it.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.linalg.lapack

from analysis.sysid import refine
from analysis.sysid.kernels import _RCOND_QR, lstsq, qr_blocks, qr_solve
from analysis.sysid.refine import PoleResidueParameters, jacobian, residual_and_jacobian, residual_terms


def _model(rng, n, m, real):
    """Poles (conjugate pairs if ``real``), residues, feedthrough and data of a random ``m``-channel model."""
    if real:
        q = -0.2 - rng.random(n // 2) + 1j * (0.3 + rng.random(n // 2))
        p = np.concatenate([q, np.conj(q)])
        R0 = rng.standard_normal((n // 2, m)) + 1j * rng.standard_normal((n // 2, m))
        R = np.vstack([R0, np.conj(R0)])
        D = rng.standard_normal(m) + 0j
    else:
        p = -0.2 - rng.random(n) + 1j * rng.standard_normal(n)
        R = rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))
        D = rng.standard_normal(m) + 1j * rng.standard_normal(m)
    N = 40
    z = 1j * np.linspace(-1.0 if not real else 0.0, 1.0, N)
    G = rng.standard_normal((N, m)) + 1j * rng.standard_normal((N, m))
    W = 0.5 + rng.random((N, m))
    return p, R, D, z, G, W


@pytest.mark.parametrize("real", [False, True])
@pytest.mark.parametrize("m", [1, 3])
@pytest.mark.parametrize("criterion", ["linear", "log"])
def test_jacobian_matches_finite_differences(real, m, criterion):
    rng = np.random.default_rng(7 + m + 10 * real)
    p, R, D, z, G, W = _model(rng, 4, m, real)
    par = PoleResidueParameters(p, m, True, real)
    theta = par.theta_from(p, R, D)
    r, terms = residual_terms(z, G, W, par, theta, criterion)
    J = jacobian(par, terms, criterion)
    h = 1e-6
    fd = np.empty_like(J)
    for k in range(theta.size):
        e = np.zeros(theta.size)
        e[k] = h
        fd[:, k] = (
            residual_terms(z, G, W, par, theta + e, criterion)[0]
            - residual_terms(z, G, W, par, theta - e, criterion)[0]
        ) / (2 * h)
    assert np.max(np.abs(J - fd)) <= 1e-6 * np.max(np.abs(fd))
    r2, J2 = residual_and_jacobian(z, G, W, par, theta, criterion)
    assert np.array_equal(r, r2) and np.array_equal(J, J2)


@pytest.mark.parametrize("real", [False, True])
def test_bounded_reads_the_poles_of_unpack(real):
    rng = np.random.default_rng(3)
    p, R, D, *_ = _model(rng, 6, 2, real)
    par = PoleResidueParameters(p, 2, True, real)
    theta = par.theta_from(p, R, D) + 1e-3 * rng.standard_normal(par.nt)
    assert par.bounded(theta)
    pole_params = np.arange(2 * par.n) if par.M is None else np.flatnonzero(np.abs(par.M[: 2 * par.n]).sum(axis=0))
    for k in pole_params[[0, -1]]:  # the parameters of the first and the last pole part beyond the bound
        far = theta.copy()
        far[k] = 2 * refine.POLE_BOUND
        assert np.abs(par.unpack(far)[0]).max() > refine.POLE_BOUND
        assert not par.bounded(far)


def _scaled_factor(rng, rows, nt, spread):
    """Triangular factor and Q^T r of a Jacobian with unit column norms (Marquardt's scaling)."""
    J = rng.standard_normal((rows, nt)) * np.geomspace(1.0, spread, nt)
    r = rng.standard_normal(rows)
    Dn = np.sqrt(np.einsum("ij,ij->j", J, J))
    Rj, qtr, _ = qr_blocks(J, r, None, scale=Dn)
    return Rj, qtr


@pytest.mark.parametrize("nt", [6, 38, 90])
@pytest.mark.parametrize("lam", [1e-12, 1e-6, 1.0, 1e6])
def test_damped_step_without_the_estimate_is_the_checked_solve(nt, lam):
    rng = np.random.default_rng(nt)
    for spread in (1.0, 1e-9):  # nearly dependent columns: Rj itself is ill-conditioned, the damped system is not
        Rj, qtr = _scaled_factor(rng, 2 * nt + 10, nt, spread)
        diag = np.arange(nt)
        x = refine._damped_step(Rj, qtr, lam, None, diag, finite=True)
        checked = refine._damped_step(Rj, qtr, lam, None, diag, finite=False)
        assert np.array_equal(x, checked)  # the same LAPACK calls in the same order
        A = np.vstack([Rj, np.sqrt(lam) * np.eye(nt)])
        ref = scipy.linalg.lstsq(A, np.concatenate([-qtr, np.zeros(nt)]))[0]
        assert np.max(np.abs(x - ref)) <= 1e-12 * np.linalg.cond(A) * np.max(np.abs(ref))
        # the guarantee: LAPACK's estimate of the damped factor's reciprocal condition is above the bound
        qr = scipy.linalg.lapack.dgeqrf(np.asfortranarray(A))[0]
        rcond = scipy.linalg.lapack.dtrcon(qr[:nt, :nt], norm="1")[0]
        assert rcond >= np.sqrt(lam) / (nt * np.sqrt(nt + lam)) > 1e3 * _RCOND_QR


def test_qr_solve_is_the_qr_path_of_lstsq():
    rng = np.random.default_rng(11)
    A = rng.standard_normal((30, 12))
    b = rng.standard_normal(30)
    x = qr_solve(np.asfortranarray(A), b.copy())
    assert np.array_equal(x, lstsq(A.copy(), b.copy()))
    np.testing.assert_allclose(x, scipy.linalg.lstsq(A, b)[0], rtol=1e-12, atol=0)
