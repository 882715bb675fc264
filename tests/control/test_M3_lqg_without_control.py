"""The LQG design's Padé delay, LQR/Kalman gains and Tustin discretization without python-control or scipy.signal
(analysis.control.loop.pade_state_space, analysis.control.lqg.care_gain, tustin): the same numbers, bit for bit, as
the reference implementations control.pade + scipy.signal.tf2ss, control.lqr / control.lqe and
scipy.signal.cont2discrete(method="bilinear")."""

import numpy as np
import pytest

control = pytest.importorskip("control")
import scipy.signal  # noqa: E402

from analysis.control.loop import pade_state_space  # noqa: E402
from analysis.control.lqg import care_gain, tustin  # noqa: E402

RNG = np.random.default_rng(1996)


@pytest.mark.parametrize("order", [1, 2, 3, 5])
@pytest.mark.parametrize("tau", [0.0123, 0.3, 2.5])
def test_pade_state_space_is_pade_tf2ss(tau, order):
    ref = scipy.signal.tf2ss(*control.pade(tau, order))
    for got, want in zip(pade_state_space(tau, order), ref):
        assert got.shape == want.shape and np.array_equal(got, want)


def _plant(n=9, m=3, p=4):
    A = RNG.normal(size=(n, n)) - 2.5 * np.eye(n)
    return A, RNG.normal(size=(n, m)), RNG.normal(size=(p, n))


def test_care_gain_is_lqr_and_lqe():
    A, B, C = _plant()
    Q = 2.0 * C.T @ C + 1e-3 * np.eye(A.shape[0])
    R = 0.7 * np.eye(B.shape[1])
    assert np.array_equal(care_gain(A, B, Q, R), np.asarray(control.lqr(A, B, Q, R)[0]))
    k, G = A.shape[0], np.eye(A.shape[0])
    L = care_gain(A.T, C.T, G @ np.eye(k) @ G.T, 0.05 * np.eye(C.shape[0])).T
    assert np.array_equal(L, np.asarray(control.lqe(A, np.eye(k), C, np.eye(k), 0.05 * np.eye(C.shape[0]))[0]))


def test_tustin_is_cont2discrete_bilinear():
    A, B, C = _plant()
    D = RNG.normal(size=(C.shape[0], B.shape[1]))
    ref = scipy.signal.cont2discrete((A, B, C, D), 0.081, method="bilinear")
    for got, want in zip(tustin(A, B, C, D, 0.081), ref[:4]):
        assert np.array_equal(got, want)
