"""The stall loops' per-step shortcuts compute what they replace (slice S2 of issue 11): matrix-vector products by
the blocks that are not zero (:func:`analysis.rig.dynamics.gemv_blocks`), the residual pressure rise with its
work arrays allocated once (:meth:`analysis.rig.dynamics.PsiResidual.stepper`), and the closed-loop ramp stepped
with both (:func:`analysis.rig.runs.stall._closed_loop_steps`) against the loop written out with whole products."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from analysis.rig.dynamics import PsiResidual, StalledCharacteristic, gemv_blocks
from analysis.rig.runs.stall import Ramp, _closed_loop_steps


def _loop_pattern(rng, n_s, n_p, n_f, n_cols=None, spread=2.0):
    """A random matrix with the augmented loop's zeros: servos on servos, plant on servos and plant, filters on all."""
    n = n_s + n_p + n_f
    M = rng.standard_normal((n, n_cols or n)) * np.exp(rng.standard_normal((n, n_cols or n)) * spread)
    if n_cols is None:
        M[:n_s, n_s:] = 0.0
        M[n_s : n_s + n_p, n_s + n_p :] = 0.0
    return M


@pytest.mark.parametrize("sizes", [(24, 100, 64), (8, 12, 8), (4, 36, 16), (12, 20, 12)])
def test_products_by_blocks_are_the_whole_products_bit_for_bit(sizes):
    rng = np.random.default_rng(sum(sizes))
    n_s, n_p, n_f = sizes
    bounds = [(0, n_s), (n_s, n_s + n_p), (n_s + n_p, n_s + n_p + n_f)]
    for _ in range(50):
        M = _loop_pattern(rng, *sizes)
        x = rng.standard_normal(M.shape[1]) * np.exp(rng.standard_normal(M.shape[1]) * 3)
        full, out = M @ x, np.full(M.shape[0], np.nan)
        blocks = gemv_blocks(M, bounds)
        for r0, r1, c0, c1, B in blocks:
            out[r0:r1] = B @ x[c0:c1]
        assert np.array_equal(out, full)
        assert sum(B.size for *_, B in blocks) < M.size  # fewer products


@pytest.mark.parametrize("shape", [(66, 188), (33, 64), (16, 188), (35, 30), (7, 9)])
def test_column_cuts_are_the_whole_products_for_any_rows(shape):
    """Leading and trailing columns of zeros (outputs of a few states), any number of rows."""
    rng = np.random.default_rng(shape[0])
    for lead, trail in [(0, 0), (4, 0), (0, 5), (8, 3), (1, 2)]:
        if lead + trail >= shape[1]:
            continue
        M = rng.standard_normal(shape)
        M[:, :lead] = 0.0
        M[:, shape[1] - trail :] = 0.0
        x = rng.standard_normal(shape[1])
        ((r0, r1, c0, c1, B),) = gemv_blocks(M, [(0, 4), (4, shape[0])])  # row blocks refused unless all of 4
        assert (r0, r1) == (0, shape[0]) and c0 % 4 == 0 and c0 <= lead and c1 >= shape[1] - trail
        assert np.array_equal(B @ x[c0:c1], M @ x)


def test_zero_blocks_written_or_left_out():
    M = np.zeros((8, 8))
    M[4:, :] = 1.0
    assert [b[:4] for b in gemv_blocks(M, [(0, 4), (4, 8)])] == [(0, 4, 0, 4), (4, 8, 0, 8)]
    assert [b[:4] for b in gemv_blocks(M, [(0, 4), (4, 8)], zero_blocks=False)] == [(4, 8, 0, 8)]
    x = np.arange(8.0)
    assert np.array_equal(gemv_blocks(M, [(0, 4), (4, 8)])[0][4] @ x[:4], np.zeros(4))


class _Compressor:
    """A cubic total-to-static characteristic (the compressor's polynomial of :class:`PsiResidual`)."""

    psi_coeffs = (-4.0, 2.5, 1.2, 0.1)

    def psi(self, phi):
        return np.polyval(self.psi_coeffs, phi)

    def dpsi_dphi(self, phi):
        return np.polyval(np.polyder(self.psi_coeffs), phi)


def _residual(N=3):
    comp = _Compressor()
    char = StalledCharacteristic(comp.psi_coeffs, phi_branch=0.3, phi_valley=0.1, psi_valley=0.35)
    res = PsiResidual(comp, char, N, n_grid=16, taylor=False)
    base = res.about(lambda theta: 0.45 + 0.02 * np.cos(theta - 0.3))
    return res, base


def test_residual_stepper_is_the_residual_bit_for_bit():
    """On the measured branch, across the branch flow and below the valley (the stalled branches)."""
    res, base = _residual()
    step = res.stepper(base)
    rng = np.random.default_rng(5)
    for scale in (1e-4, 1e-2, 0.1, 0.3, 0.6):
        for _ in range(40):
            coeffs = rng.standard_normal(7) * scale
            assert np.array_equal(step(coeffs), res(coeffs, base))


def test_residual_stepper_is_the_taylor_terms_of_the_cubic():
    """Above the branch the residual is exactly ``psi''/2 d^2 + psi'''/6 d^3`` of the cubic (to round-off)."""
    res, base = _residual()
    phis = base[0]
    p = np.asarray(_Compressor.psi_coeffs)
    coeffs = np.zeros(7)
    coeffs[0], coeffs[1] = 0.01, 0.02
    d = res.S @ coeffs
    r = np.polyval(np.polyder(p, 2), phis) / 2 * d**2 + p[0] * d**3
    assert np.allclose(res.stepper(base)(coeffs), res.P @ r, rtol=1e-9, atol=1e-15)


def _reference_loop(steps, model, ctrl, extra, W, lim, decim):
    """The closed-loop ramp with whole products (the loop of ``ramp_closed_loop`` before the shortcuts)."""
    m = steps.Y.shape[1]
    Kd, Ckd = np.rad2deg(ctrl.Dk), np.rad2deg(ctrl.Ck)
    Phi, Gc, Gw, Cof, Cy, base = model(0)[:6]
    res = model.residual
    x, xk = np.zeros(Phi.shape[0]), np.zeros(ctrl.n_states)
    c = nxt = np.zeros(Gc.shape[1])
    commands, Y = np.zeros((extra.shape[0], c.size)), np.empty_like(steps.Y)
    for k in range(W.shape[0]):
        if k % decim == 0:
            c = nxt
            commands[k // decim] = c
            y = Cy @ x + extra[k // decim]
            u = Kd @ y + Ckd @ xk
            xk = ctrl.Ak @ xk + ctrl.Bk @ y
            nxt = np.clip(u, -lim, lim)
        yo = Cof @ x
        Y[k] = yo[:m]
        w = W[k].copy()
        w[:m] += res(yo[m:], base)
        x = Phi @ x + Gc @ c + Gw @ w
    return Y, commands


class _Model:
    """``model(j)``: the one loop of the case at every grid flow (and its :class:`PsiResidual`)."""

    def __init__(self, loop, residual):
        self.loop, self.residual = loop, residual

    def __call__(self, j):
        return self.loop


def _loop_case(rng, gain, n_steps=400, amplitude=1e-3):
    """A random stable augmented loop with the rig loop's zeros; ``model(j)`` as :func:`ramp_closed_loop` gives it."""
    n_s, n_p, n_f, m, nv, ns = 8, 12, 8, 7, 4, 4
    n = n_s + n_p + n_f
    Phi = _loop_pattern(rng, n_s, n_p, n_f, spread=0.0) * 0.02
    for a, b, lam in [(0, n_s, 0.5), (n_s, n_s + n_p, 0.9), (n_s + n_p, n, 0.4)]:
        Phi[a:b, a:b] = np.diag([lam] + [0.5 * lam] * (b - a - 1)) + 0.01 * np.triu(
            rng.standard_normal((b - a, b - a)), 1
        )
    Gc = rng.standard_normal((n, nv)) * 0.1
    Gw = 0.1 * rng.standard_normal((n, m + 1))
    Gw[:n_s] = 0.0
    Cof = np.zeros((2 * m, n))
    Cof[:, : n_s + 10] = 0.1 * rng.standard_normal((2 * m, n_s + 10))
    Cy = np.zeros((ns, n))
    Cy[:, n_s + n_p :] = rng.standard_normal((ns, n_f))
    res, base = _residual()
    loop = (Phi, Gc, Gw, Cof, Cy, base, (res.stepper(base), n_s))
    ctrl = SimpleNamespace(
        Dk=gain * rng.standard_normal((nv, ns)),
        Ck=gain * rng.standard_normal((nv, 2)),
        Ak=np.diag([0.3, -0.2]),
        Bk=rng.standard_normal((2, ns)),
        n_states=2,
    )
    sim = SimpleNamespace(fs=1000.0, decim=2, s={"stall_model": {"detect_drop": 10.0, "grid_step": 0.0005}})
    steps = Ramp(sim, np.array([0.5, 0.4995]), (0.5, 0.5, 0.0, 1.0, 0, 10), n_steps, m)
    W = amplitude * rng.standard_normal((n_steps, m + 1))
    extra = 1e-4 * rng.standard_normal((n_steps // 2, ns))
    return sim, steps, _Model(loop, res), ctrl, extra, W


@pytest.mark.parametrize("gain", [0.0, 1.0, 30.0])
def test_closed_loop_steps_are_the_whole_loop_bit_for_bit(gain):
    """Unsaturated, saturating (``lim`` 2 degrees) and open (no gain): the flow at x_m and the commands."""
    rng = np.random.default_rng(int(gain))
    sim, steps, model, ctrl, extra, W = _loop_case(rng, gain)
    commands = _closed_loop_steps(sim, {"run_id": "t"}, steps, model, ctrl, extra, W, 2.0)
    Y, commands_ref = _reference_loop(steps, model, ctrl, extra, W, 2.0, sim.decim)
    assert steps.n_end == W.shape[0] and steps.stall_k is None
    assert np.array_equal(steps.Y, Y) and np.array_equal(commands, commands_ref)


def test_closed_loop_free_response_decays_at_the_transition_eigenvalue():
    """No control and one noise impulse: the flow at x_m decays as the plant block's eigenvalue 0.9 per step."""
    rng = np.random.default_rng(3)
    sim, steps, model, ctrl, extra, W = _loop_case(rng, 0.0, n_steps=300, amplitude=0.0)
    W[0, :] = 1e-3  # the residual's round-off (~1e-16) far below the response over 120 steps
    _closed_loop_steps(sim, {"run_id": "t"}, steps, model, ctrl, np.zeros_like(extra), W, 2.0)
    norms = np.linalg.norm(steps.Y, axis=1)
    rho = max(abs(np.linalg.eigvals(model(0)[0])))
    assert rho == pytest.approx(0.9, abs=1e-9)
    assert norms[120] / norms[119] == pytest.approx(rho, rel=1e-6)


def test_closed_loop_divergence_raises():
    rng = np.random.default_rng(4)
    sim, steps, model, ctrl, extra, W = _loop_case(rng, 0.0, n_steps=50)
    W[10, 0] = np.inf
    with np.errstate(all="ignore"), pytest.raises(FloatingPointError, match="diverged at t = 0.010 s"):
        _closed_loop_steps(sim, {"run_id": "t"}, steps, model, ctrl, extra, W, 2.0)
