"""The channel-block Levenberg-Marquardt step (kernels.damped_blocks / damped_solve) and the fits that use it.

Independent expectations: the damped least-squares step computed by scipy.linalg.lstsq on the dense stacked system
``[R; sqrt(lam) I] x = [-Q^T r; 0]`` and by the normal equations of the damped problem on the original Jacobian;
for the fits, the true poles of noiseless synthetic common-denominator systems (random_system) large enough for the
refinement to take the block path.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg

from analysis.sysid import refine
from analysis.sysid.fit import fit_frd
from analysis.sysid.kernels import damped_blocks, damped_solve, qr_blocks, unpermute
from analysis.sysid.synthetic import log_frequencies, random_system


def _block_jacobian(rng, m, n, N, spread=1.0):
    """A Jacobian with the per-channel structure of a common-denominator fit: rows of channel ``c`` depend on
    its ``k = 2 (n + 1)`` residue/feedthrough columns and on the ``2 n`` shared pole columns only."""
    k, ns = 2 * (n + 1), 2 * n
    nt = m * k + ns
    J = np.zeros((2 * N * m, nt))
    parts = []
    shared = np.arange(m * k, nt)
    for c in range(m):
        rows = np.arange(2 * N * c, 2 * N * (c + 1))
        cols = np.arange(c * k, (c + 1) * k)
        J[np.ix_(rows, cols)] = rng.standard_normal((2 * N, k)) * np.geomspace(1.0, spread, k)
        parts.append((rows, cols))
    J[:, shared] = rng.standard_normal((J.shape[0], ns))
    return J, rng.standard_normal(J.shape[0]), (shared, parts)


@pytest.mark.parametrize("m, n", [(16, 12), (4, 3), (8, 1), (2, 6)])
@pytest.mark.parametrize("lam", [1e-12, 1e-6, 1e-2, 1.0, 1e4])
def test_step_equals_dense_damped_least_squares(m, n, lam):
    rng = np.random.default_rng(100 * m + n)
    for spread in (1.0, 1e-4):  # column norms over 4 decades: condition ~1e4 (the scaled Jacobians are milder)
        J, r, blocks = _block_jacobian(rng, m, n, 16, spread=spread)
        R, qtr, perm = qr_blocks(J.copy(), r, blocks)
        nt = R.shape[1]
        x = damped_solve(damped_blocks(R, qtr, [c.size for _, c in blocks[1]]), lam)
        A = np.vstack([R, np.sqrt(lam) * np.eye(nt)])
        ref = scipy.linalg.lstsq(A, np.concatenate([-qtr, np.zeros(nt)]))[0]
        tol = 1e-13 * np.linalg.cond(A)  # both solutions are backward stable
        assert np.max(np.abs(x - ref)) <= tol * np.max(np.abs(ref))
        if spread == 1.0:  # the same step from the unpermuted Jacobian: normal equations of the damped problem
            ne = np.linalg.solve(J.T @ J + lam * np.eye(nt), -J.T @ r)
            assert np.max(np.abs(unpermute(x, perm) - ne)) <= 1e-11 * np.max(np.abs(ne))


def test_unequal_blocks_are_left_to_the_dense_solve():
    rng = np.random.default_rng(3)
    J, r, (shared, parts) = _block_jacobian(rng, 3, 2, 8)
    R, qtr, _ = qr_blocks(J.copy(), r, (shared, parts))
    assert damped_blocks(R, qtr, [6, 6, 5]) is None


@pytest.mark.parametrize("real", [False, True])
def test_common_denominator_fit_recovers_the_poles_on_the_block_path(real, monkeypatch):
    rng = np.random.default_rng(41 if real else 40)
    sysm = random_system(rng, 6, 4, 4, decades=2, f_min=0.1, real=real, n_real_poles=2 if real else 0)
    w = log_frequencies(0.05, 20.0, 60)
    if not real:
        w = np.concatenate([-w[::-1], w])
    g = sysm.frequency_response(w) * (1 + 1e-3 * rng.standard_normal((4, 4, w.size)))  # not at round-off: refined
    calls = []
    orig = refine.damped_solve
    monkeypatch.setattr(refine, "damped_solve", lambda p, lam: calls.append(lam) or orig(p, lam))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fit_frd(w, g, 6, real=real)
    assert f.refined and calls  # the refinement took the block path (nt >= BLOCK_SOLVE_MIN)
    monkeypatch.setattr(refine, "BLOCK_SOLVE_MIN", 10**9)  # the dense damped solve of every trial
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = fit_frd(w, g, 6, real=real)
    p, q = np.sort_complex(f.model.poles), np.sort_complex(d.model.poles)
    assert np.max(np.abs(p - q)) <= 1e-10 * np.max(np.abs(q))
    assert abs(f.cost - d.cost) <= 1e-12 * d.cost
    truth = np.sort_complex(sysm.poles)
    assert np.max(np.abs(p - truth) / np.abs(truth)) < 3e-2  # 0.1 % noise on a 6-pole, 16-channel system


def test_noiseless_common_denominator_recovers_poles_to_roundoff():
    rng = np.random.default_rng(7)
    sysm = random_system(rng, 8, 4, 4, decades=3, f_min=0.05)
    w = log_frequencies(0.02, 100.0, 80)
    w = np.concatenate([-w[::-1], w])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fit_frd(w, sysm.frequency_response(w), 8)
    p, truth = np.sort_complex(f.model.poles), np.sort_complex(sysm.poles)
    assert np.max(np.abs(p - truth) / np.abs(truth)) < 1e-10
