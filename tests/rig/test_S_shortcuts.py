"""The simulator's shortcuts compute what they replace (slice S of issue 11): Horner for ``numpy.polyval``, the
stalled characteristic's branches, the per-point memo of :class:`analysis.rig.runs.context.RigSetup`."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.rig.dynamics import StalledCharacteristic, horner


@pytest.mark.parametrize("degree", range(6))
def test_horner_is_polyval_bit_for_bit(degree):
    rng = np.random.default_rng(degree)
    for _ in range(100):
        p = rng.standard_normal(degree + 1) * 10 ** rng.uniform(-3, 3)
        x = rng.standard_normal(64) * rng.uniform(0.01, 10)
        assert np.array_equal(horner(p, x), np.polyval(p, x))
        assert horner(p, float(x[0])) == np.polyval(p, float(x[0]))


def test_stalled_characteristic_branches_analytic():
    """Above the branch the cubic; at the valley psi_valley with zero slope; below it the reverse-flow parabola;
    C1 at the branch flow (finite differences)."""
    coeffs = (-2.0, 1.0, 1.5, 0.2)  # psi = -2 phi^3 + phi^2 + 1.5 phi + 0.2
    ch = StalledCharacteristic(coeffs, phi_branch=0.3, phi_valley=0.1, psi_valley=0.35, reverse_curvature=5.0)
    phi = np.array([0.31, 0.5, 0.8])
    assert np.allclose(ch(phi), -2 * phi**3 + phi**2 + 1.5 * phi + 0.2, rtol=1e-14)
    assert ch(np.array(0.1)) == pytest.approx(0.35, abs=1e-14)
    low = np.array([-0.2, 0.0, 0.05])
    assert np.allclose(ch(low), 0.35 + 5.0 * (low - 0.1) ** 2, rtol=1e-14)
    e = 1e-7
    for x in (0.1, 0.3):
        left = (ch(np.array(x)) - ch(np.array(x - e))) / e
        right = (ch(np.array(x + e)) - ch(np.array(x))) / e
        assert left == pytest.approx(right, abs=1e-5)
    mixed = np.array([0.05, 0.2, 0.6])  # one flow on each branch at once: each its own branch
    assert np.array_equal(ch(mixed), np.concatenate([ch(mixed[i : i + 1]) for i in range(3)]))


def test_rig_setup_memo_builds_once_and_forgets_the_oldest():
    from analysis.rig.runs.context import RigSetup

    setup = RigSetup.__new__(RigSetup)  # the memo needs no rig
    setup._memo = {}
    calls = []

    def build(k):
        calls.append(k)
        return [k]

    first = setup.memo(("a", 0), lambda: build(0))
    assert setup.memo(("a", 0), lambda: build(0)) is first and calls == [0]
    for k in range(1, RigSetup.memo_size + 1):
        setup.memo(("a", k), lambda k=k: build(k))
    assert len(setup._memo) == RigSetup.memo_size and ("a", 0) not in setup._memo
    setup.memo(("a", 0), lambda: build(0))
    assert calls.count(0) == 2
