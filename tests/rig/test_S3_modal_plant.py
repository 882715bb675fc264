"""The modal plant of the open-loop runs (slice S3 of issue 11) against an independent simulation of the same
continuous system: :func:`scipy.signal.lsim` (matrix exponential, inputs linear between samples: exactly the
first-order hold :class:`analysis.rig.dynamics.ModalPlant` assumes), with input blocks as the simulator passes them
(``[gamma, W]``: one block with a feedthrough, one without; an all-zero block), oscillatory and real modes."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from analysis.rig.dynamics import ModalPlant


def _system(rng, n=8, p=3, m1=2, m2=3):
    """A stable system with complex and real modes; D nonzero on the first input block only."""
    lam = [-0.05 + 0.7j, -0.05 - 0.7j, -0.2 + 2.1j, -0.2 - 2.1j, -0.4, -1.3, -0.02 + 0.3j, -0.02 - 0.3j][:n]
    V = rng.standard_normal((n, n)) + 3 * np.eye(n)
    J = np.zeros((n, n))
    k = 0
    while k < n:  # real block-diagonal form of the eigenvalues
        if lam[k].imag:
            J[k : k + 2, k : k + 2] = [[lam[k].real, lam[k].imag], [-lam[k].imag, lam[k].real]]
            k += 2
        else:
            J[k, k] = lam[k].real
            k += 1
    A = V @ J @ np.linalg.inv(V)
    B = rng.standard_normal((n, m1 + m2))
    C = rng.standard_normal((p, n))
    D = np.hstack([rng.standard_normal((p, m1)), np.zeros((p, m2))])
    return A, B, C, D


@pytest.mark.parametrize("zero_block", [None, 0, 1])
def test_modal_plant_is_the_continuous_system_with_inputs_linear_between_samples(zero_block):
    rng = np.random.default_rng(5 + (zero_block or 0))
    A, B, C, D = _system(rng)
    h, n_s = 0.05, 3000
    t = np.arange(n_s) * h
    U1 = np.sin(0.9 * t)[:, None] * rng.standard_normal(2) + 0.1 * rng.standard_normal((n_s, 2))
    U2 = np.cos(1.7 * t)[:, None] * rng.standard_normal(3)
    if zero_block is not None:
        (U1, U2)[zero_block][:] = 0.0
    got = ModalPlant(A, B, C, D, h).simulate([U1, U2], chunk=1024)  # several chunks
    _, want, _ = scipy.signal.lsim((A, B, C, D), np.hstack([U1, U2]), t, interp=True)
    assert np.abs(got - want).max() <= 1e-9 * np.abs(want).max()
