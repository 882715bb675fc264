"""check_wire_signals' statistics of the wires whose every sample is usable, computed for all of them at once (slice
P3 of issue 11): bit for bit numpy's std, mean and distinct-value count of each wire alone, and the same verdicts."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.rigdata import plausibility as pl


@pytest.mark.parametrize("n, seed", [(5000, 0), (30001, 1), (17, 2), (1000, 3)])
def test_whole_wire_statistics_are_numpys_per_wire(n, seed):
    rng = np.random.default_rng(seed)
    c = np.clip(np.round(rng.normal(30000, 40 * (1 + np.arange(16)), (n, 16))), 1, 65534).astype(np.uint16)
    c[:, 5] = 30000 + (np.arange(n) % 2)  # two distinct values
    v = c * (5.0 / 2**16) + 0.01
    whole = np.ones(16, bool)
    whole[[3, 9]] = False
    got = pl._whole_wire_statistics(c, v, whole)
    assert sorted(got) == [w for w in range(16) if whole[w]]
    for w, (std, mean, distinct) in got.items():
        assert std == float(np.std(c[:, w].astype(float)))  # exact: the same reduction of the same values
        assert mean == float(np.mean(np.ascontiguousarray(v[:, w])))
        assert distinct == np.unique(c[:, w]).size
    assert got[5][2] == 2


def test_verdicts_with_rails_dead_and_quiet_wires():
    rng = np.random.default_rng(7)
    n = 4000
    c = np.round(rng.normal(30000, 50, (n, 16))).astype(np.uint16)
    c[100:110, 2] = 65535  # rail samples: this wire goes the per-wire way
    c[:, 7] = 30000  # stuck
    c[:, 11] = 30000 + rng.integers(0, 3, n)  # quiet: std below the floor of the others
    v = np.where((c <= 0) | (c >= 65535), np.nan, c * (5.0 / 2**16))
    thr = pl.resolve_thresholds(None)
    labels = [f"HW{w + 1:02d}" for w in range(16)]
    found, dead = pl.check_wire_signals(
        c, v, conversion=5.0 / 2**16, adc_bits=16, path="hotwire.h5", labels=labels, thresholds=thr
    )
    assert dead == [7, 11]
    assert "stuck: 1 distinct ADC value(s)" in found[0].found
    assert "x the median" in found[1].found
