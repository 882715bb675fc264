"""What every run of a simulator shares, computed once (slice S6 of issue 11): the anti-alias filters' initial
conditions per unit input (:attr:`RigSetup.sos_zi`) are ``scipy.signal.sosfilt_zi`` of the filter, and a forced
run's truth ``excitation.g_pq`` (:func:`analysis.rig.runs.dynamic._excitation_g_pq`, kept per operating point and
signed frequency) is, bit for bit, the model's ``transfer_function([w])`` computed afresh for that run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from analysis.config import load_config
from analysis.rig.campaign import make_simulator
from analysis.rig.runs.dynamic import _excitation_g_pq

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def sim():
    return make_simulator(load_config(REPO / "config/config.yaml"), "test", REPO)


def _row(mean_flow):
    return {
        "run_id": "test_forced",
        "distortion": "d19",
        "distortion_magnitude": 1.9,
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": mean_flow,
        "controller": "none",
    }


def test_filter_initial_conditions_are_sosfilt_zi(sim):
    want = scipy.signal.sosfilt_zi(sim.sos)
    assert sim.sos_zi.shape == want.shape and np.array_equal(sim.sos_zi, want)
    volts = np.random.default_rng(2).standard_normal((300, 16)) + 2.0
    got, _ = scipy.signal.sosfilt(sim.sos, volts, axis=0, zi=sim.sos_zi[:, :, None] * volts[0][None, None, :])
    ref, _ = scipy.signal.sosfilt(sim.sos, volts, axis=0, zi=want[:, :, None] * volts[0][None, None, :])
    assert np.array_equal(got, ref)


def test_excitation_response_is_the_fresh_one_bit_for_bit(sim):
    for mean_flow in (0.468, 0.5):
        row = _row(mean_flow)
        lin = sim.operating_point(row)[1]
        for w in (0.4, -0.4, 1.2, 0.4):  # a repeat of the point and frequency returns the kept array
            got = _excitation_g_pq(sim, row, lin, w)
            want = lin.transfer_function([w])[:, :, 0]
            assert got.shape == want.shape and got.dtype == want.dtype
            assert np.array_equal(got.view(np.uint64), want.view(np.uint64))
        kept = sim.memo(("excitation_g_pq", *sim.point_key(row)), dict)
        assert sorted(kept) == [-0.4, 0.4, 1.2]
