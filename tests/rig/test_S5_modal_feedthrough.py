"""The modal plant leaves out the products by its all-zero feedthrough blocks (slice S5 of issue 11): its outputs
equal, bit for bit, those of the sum over every block's feedthrough (the formula before, written out here), for
input blocks as the simulator passes them (``[gamma, W]``: a feedthrough, none; one block all zero; one chunk or
several)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from analysis.rig.dynamics import ModalPlant


def _simulate_every_block(plant, U, chunk):
    """:meth:`ModalPlant.simulate` with every input block's feedthrough product summed (the plain reference)."""
    blocks = [np.asarray(b, float) for b in U]
    widths = np.cumsum([0] + [b.shape[1] for b in blocks])
    Bs = [(plant.Bm.real[:, a:b], plant.Bm.imag[:, a:b], plant.D[:, a:b]) for a, b in zip(widths[:-1], widths[1:])]
    nonzero = [bool(np.any(b)) for b in blocks]
    blocks = [b for b, nz in zip(blocks, nonzero) if nz] or blocks[:1]
    Bs = [x for x, nz in zip(Bs, nonzero) if nz] or Bs[:1]
    Cr, Ci = plant.Cm.real, plant.Cm.imag
    n = blocks[0].shape[0]
    Y = np.empty((n, plant.Cm.shape[0]))
    w = np.zeros(plant.lam.size, complex)
    b0, b1 = plant.gain1, plant.gain - plant.gain1
    state = None
    for start in range(0, n, chunk):
        sl = slice(start, start + chunk)
        Q = np.empty((plant.lam.size, min(chunk, n - start)), complex)
        Q.real = sum(br @ b[sl].T for b, (br, _, _) in zip(blocks, Bs))
        Q.imag = sum(bi @ b[sl].T for b, (_, bi, _) in zip(blocks, Bs))
        Wc = np.empty_like(Q)
        if state is None:
            state = w - b0 * Q[:, 0]
        for k in range(plant.lam.size):
            Wc[k], zf = scipy.signal.lfilter([b0[k], b1[k]], [1.0, -plant.pole[k]], Q[k], zi=[state[k]])
            state[k] = zf[0]
        Y[sl] = (Cr @ Wc.real - Ci @ Wc.imag).T + sum(b[sl] @ d.T for b, (_, _, d) in zip(blocks, Bs))
    return Y


def _rig_like_system(rng, n=40, p=17, m1=17, m2=18):
    """A stable system of the rig's sizes (random, shifted left: complex and real modes), D nonzero on the first
    input block only."""
    A = 0.3 * rng.standard_normal((n, n)) - 2.5 * np.eye(n)
    B, C = rng.standard_normal((n, m1 + m2)), rng.standard_normal((p, n))
    return A, B, C, np.hstack([rng.standard_normal((p, m1)), np.zeros((p, m2))])


@pytest.mark.parametrize("zero_block", [None, 0, 1])
@pytest.mark.parametrize("chunk", [32768, 1500])
def test_outputs_without_zero_feedthrough_products_are_bit_for_bit(zero_block, chunk):
    rng = np.random.default_rng(11 + (zero_block or 0))
    A, B, C, D = _rig_like_system(rng)
    plant = ModalPlant(A, B, C, D, 0.05)
    n_s = 4000
    U1 = np.sin(0.9 * np.arange(n_s) * 0.05)[:, None] * rng.standard_normal(17) + rng.standard_normal((n_s, 17))
    U2 = rng.standard_normal((n_s, 18)) * np.exp(-np.arange(18))  # noise-like, decaying per harmonic
    U1[:7] = 0.0  # the servos start at rest: exact zeros (and signed zeros) in the first samples
    U2[:3] = -0.0
    if zero_block is not None:
        (U1, U2)[zero_block][:] = 0.0
    got = plant.simulate([U1, U2], chunk=chunk)
    want = _simulate_every_block(plant, [U1, U2], chunk)
    assert np.array_equal(got, want)
    assert np.array_equal(np.signbit(got), np.signbit(want))
