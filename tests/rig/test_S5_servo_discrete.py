"""The servos' discretization of every vane at once (slice S5 of issue 11): :meth:`Servo.discrete_all` gives, bit for
bit, what ``scipy.signal.cont2discrete`` gives vane by vane (:func:`_cont2discrete`, the plain reference), for the
rig's servos and for random natural frequencies, dampings and rates (complex and real poles)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from analysis.rig.instruments import Servo
from analysis.rigdata.description import RigConfig

REPO = Path(__file__).resolve().parents[2]


def _cont2discrete(servo, k):
    """Vane ``k``'s servo discretized by scipy (zero-order hold): ``(b, a)`` in ``lfilter`` order."""
    w = servo.omega_n[k]
    bd, ad, _ = scipy.signal.cont2discrete(([w**2], [1.0, 2 * servo.damping * w, w**2]), 1.0 / servo.fs_hz, "zoh")
    return np.ravel(bd), np.ravel(ad)


def _assert_same(servo):
    got = servo.discrete_all()
    assert len(got) == servo.omega_n.size
    for k, (b, a) in enumerate(got):
        want_b, want_a = _cont2discrete(servo, k)
        assert b.dtype == want_b.dtype and a.dtype == want_a.dtype
        assert np.array_equal(b, want_b) and np.array_equal(a, want_a)
        assert np.array_equal(np.signbit(b), np.signbit(want_b))


def test_rig_servos_discretize_bit_for_bit():
    rig = RigConfig.from_yaml(REPO / "config/rigs/mit_three_stage.yaml")
    rng = np.random.default_rng(3)
    for fs in (1000.0, 2000.0, 10000.0):
        for _ in range(20):
            _assert_same(Servo.from_rig(rig, rng, fs))


@pytest.mark.parametrize("damping", [0.05, 0.3, 0.7, 0.99, 1.0, 1.5, 3.0])
def test_random_servos_discretize_bit_for_bit(damping):
    rng = np.random.default_rng(int(damping * 100))
    for _ in range(30):
        wn = 10.0 ** rng.uniform(0.5, 3.5, 12)
        _assert_same(
            Servo(omega_n=wn, damping=damping, limit_deg=15.0, fs_hz=float(rng.choice([500.0, 1000.0, 8000.0])))
        )


def test_servo_run_is_lfilter_of_each_vane():
    rng = np.random.default_rng(8)
    servo = Servo(omega_n=rng.uniform(200, 400, 12), damping=0.7, limit_deg=15.0, fs_hz=1000.0)
    commands = servo.saturate(20 * rng.standard_normal((3000, 12)))
    want = np.stack([scipy.signal.lfilter(*_cont2discrete(servo, k), commands[:, k]) for k in range(12)], axis=1)
    assert np.array_equal(servo.run(commands), want)
