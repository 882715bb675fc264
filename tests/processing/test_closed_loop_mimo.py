"""The closed-loop MIMO estimator G = G2 G1^-1 (thesis Eqs. C.14-C.27) on synthetic loops with a known plant."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.processing import transfer as tf
from analysis.processing.transfer import CorrelationWindow, RunCorrelation


def _loop(rng, n_out=4, n_in=7, noise=0.0, n_rep=1):
    """Plant G (n_out x n_in), controller K (n_in x n_out) with z = r + K y, y = G z + v; one reference per channel."""
    G = rng.normal(size=(n_out, n_in)) + 1j * rng.normal(size=(n_out, n_in))
    K = 0.3 * (rng.normal(size=(n_in, n_out)) + 1j * rng.normal(size=(n_in, n_out)))
    R = np.kron(np.ones((1, n_rep)), np.diag(rng.uniform(0.5, 2.0, n_in) * np.exp(1j * rng.uniform(0, 6, n_in))))
    V = noise * (rng.normal(size=(n_out, R.shape[1])) + 1j * rng.normal(size=(n_out, R.shape[1])))
    Z = np.linalg.solve(np.eye(n_in) - K @ G, R + K @ V)
    Y = G @ Z + V
    return G, K, R, Z, Y


def test_mimo_indirect_recovers_plant_exactly():
    rng = np.random.default_rng(1)
    G, K, R, Z, Y = _loop(rng)
    G1, G2 = Z @ np.linalg.inv(R), Y @ np.linalg.inv(R)
    assert np.allclose(tf.mimo_indirect(G1, G2), G, atol=1e-10)
    # the closed-loop ratio of one channel alone (SISO indirect) is not the plant entry
    assert abs(G2[1, 1] / G1[1, 1] - G[1, 1]) > 0.05 * abs(G[1, 1])


def test_mimo_indirect_least_squares_with_noise_unbiased():
    """Output noise fed back by the loop: G2 G1^-1 stays unbiased (the direct Y Z^+ fit of noise alone would not)."""
    rng = np.random.default_rng(2)
    G, K, R, _, _ = _loop(rng, n_rep=3)  # 21 experiments for 7 channels: over-determined
    Rp = np.linalg.pinv(R)
    errs = []
    for _ in range(300):
        V = 0.05 * (rng.normal(size=(4, R.shape[1])) + 1j * rng.normal(size=(4, R.shape[1])))
        Z = np.linalg.solve(np.eye(7) - K @ G, R + K @ V)
        errs.append(tf.mimo_indirect(Z @ Rp, (G @ Z + V) @ Rp) - G)
    errs = np.array(errs)
    sd = np.sqrt(np.mean(np.abs(errs) ** 2, axis=0))
    assert np.all(np.abs(errs.mean(axis=0)) < 4 * sd / np.sqrt(len(errs)))  # unbiased
    assert sd.max() < 0.3  # noise 0.07 rms per output, |G1^-1| ~ 1-3


def test_mimo_indirect_rank_deficient_raises():
    rng = np.random.default_rng(3)
    G, K, R, Z, Y = _loop(rng)
    with pytest.raises(ValueError, match="rank-deficient reference set: 6 independent"):
        tf.mimo_indirect(Z[:, :6], Y[:, :6])
    Zd = Z.copy()
    Zd[:, 6] = Zd[:, 5] * 2.0  # two experiments excite the same input direction
    with pytest.raises(ValueError, match="rank-deficient reference set: G1"):
        tf.mimo_indirect(Zd, Y)


def _runs(G, K, R, sign_freq=0.4):
    """RunCorrelations of a synthetic reference set (inputs z, outputs y, references at +f; -f a copy)."""
    win = CorrelationWindow(0, 1000, 4, 4.0, 0.0)
    n_out, n_in = G.shape
    Z = np.linalg.solve(np.eye(n_in) - K @ G, R)
    Y = G @ Z
    runs = []
    for j in range(R.shape[1]):
        z = Z[:, j]
        u = z[:4]  # [u0, u1..u3] at +f; conj(u1..u3)(+f) = conj(u(-f))
        u_m = np.concatenate([[np.conj(z[0])], np.conj(z[4:])])
        r_p = R[:, j]
        rc = RunCorrelation(
            f"r{j}", 40 * sign_freq, 40.0, u, u_m, Y[:, j], Y[:, j], np.zeros(n_out), np.zeros(n_out), win, 100.0
        )
        rc.r_aug_plus, rc.r_aug_minus = r_p, r_p
        rc.csd_plus = rc.csd_minus = 1e-6 * np.eye(n_out + n_in)
        rc.csd_n_segments = 10
        runs.append(rc)
    return runs


def test_closed_loop_mimo_from_run_correlations_and_incomplete_set():
    rng = np.random.default_rng(4)
    G, K, R, Z, Y = _loop(rng)
    runs = _runs(G, K, R)
    est = tf.closed_loop_mimo(runs, +1)
    assert np.allclose(est.G, G, atol=1e-9)
    assert np.all(est.G_std > 0) and np.all(np.isfinite(est.G_direct))
    with pytest.raises(ValueError, match="rank-deficient reference set"):
        tf.closed_loop_mimo(runs[:6], +1)
    # an FRD from an incomplete set falls back to the single-reference solve, flagged not separable
    frd = tf.assemble_closed_loop(runs[:1])
    assert not frd.separable[np.isfinite(frd.response)].any() and "reference_sets" in frd.metadata
    full = tf.assemble_closed_loop(runs)
    k = int(np.argmin(np.abs(full.frequency - 0.4)))
    assert np.allclose(full.response[:, :, k], G[:, :4]) and np.allclose(full.conjugate[:, 1:, k], G[:, 4:])
