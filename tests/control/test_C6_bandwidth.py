"""The Kalman-bandwidth test of the LQG design from the filter's eigendecomposition (helper C6, issue 11): its
gains are the LU solves' (``_filter_gain``, the plain resolvent) to round-off, and ``_bandwidth_exceeds`` answers
as the plain ``kalman_bandwidth(A, C, L) > target`` does, also where a grid gain sits at the threshold and for a
filter matrix without a complete set of eigenvectors."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.control.lqg import (
    _BANDWIDTH_GRID,
    _bandwidth_exceeds,
    _filter_gain,
    _modal_filter_gain,
    care_gain,
    kalman_bandwidth,
)


def _system(seed: int, n: int = 12, p: int = 3):
    """A random stable plant and its Kalman gain (``control.lqe``'s, through :func:`care_gain`)."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) - 3.0 * np.eye(n)
    C = rng.standard_normal((p, n))
    return A, C, rng


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_modal_gain_is_the_resolvent_gain(seed):
    A, C, _ = _system(seed)
    L = care_gain(A.T, C.T, np.eye(A.shape[0]), 0.5 * np.eye(C.shape[0])).T
    ref = _filter_gain(A - L @ C, C, L, _BANDWIDTH_GRID)
    np.testing.assert_allclose(_modal_filter_gain(A - L @ C, C, L, _BANDWIDTH_GRID), ref, rtol=1e-10)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_bandwidth_exceeds_is_the_plain_comparison(seed):
    A, C, _ = _system(seed)
    for c in 10.0 ** np.linspace(-4, 4, 9):
        L = care_gain(A.T, C.T, np.eye(A.shape[0]), c * np.eye(C.shape[0])).T
        bw = kalman_bandwidth(A, C, L)
        for target in (0.0, 0.5, 1.5, 3.0, bw, bw - 1e-9, bw + 1e-9):
            assert _bandwidth_exceeds(A, C, L, max(target, 0.0)) == (bw > max(target, 0.0))


def test_gain_at_the_threshold_is_decided_by_the_lu_solves():
    """The grid's largest gain scaled to 1/sqrt(2) (to round-off, and 1e-12 either side): the plain answer."""
    A, C, _ = _system(5)
    L = care_gain(A.T, C.T, np.eye(A.shape[0]), np.eye(C.shape[0])).T
    g = _filter_gain(A - L @ C, C, L, _BANDWIDTH_GRID).max()  # the grid's largest gain
    Af = A - L @ C
    for scale in (1.0 / np.sqrt(2) / g * (1 + e) for e in (-1e-12, 0.0, 1e-12)):
        Cs = scale * C  # the same filter matrix Af = As - L Cs, its gain scaled: 1/sqrt(2) at w[j]
        As = Af + L @ Cs
        gains = _filter_gain(Af, Cs, L, _BANDWIDTH_GRID[_BANDWIDTH_GRID > 0.0])
        assert abs(gains.max() / (1 / np.sqrt(2)) - 1) < 1e-6  # the grid's largest gain is at the threshold
        assert _bandwidth_exceeds(As, Cs, L, 0.0) == bool(np.any(gains >= 1 / np.sqrt(2)))


def test_defective_filter_falls_back_to_the_lu_solves():
    """A Jordan block (no complete set of eigenvectors): NaN modal gains, the plain answer."""
    Af = np.array([[-1.0, 1.0], [0.0, -1.0]])
    C, L = np.eye(2), np.zeros((2, 2))
    A = Af + L @ C
    assert np.all(np.isnan(_modal_filter_gain(Af, C, L, _BANDWIDTH_GRID[:3]))) or np.allclose(
        _modal_filter_gain(Af, C, L, _BANDWIDTH_GRID[:3]), _filter_gain(Af, C, L, _BANDWIDTH_GRID[:3])
    )
    L = np.array([[2.0, 0.0], [0.0, 2.0]])
    A = Af + L @ C
    for target in (0.0, 1.0, 2.0, 4.0):
        assert _bandwidth_exceeds(A, C, L, target) == (kalman_bandwidth(A, C, L) > target)
