"""check_wire_signals counts a wire's distinct ADC values by histogram: the count in its 'stuck' flag is numpy's
np.unique count, for integer and float counts."""

from __future__ import annotations

import re

import numpy as np
import pytest

from analysis.rigdata import plausibility as pl


@pytest.mark.parametrize("dtype", [np.uint16, np.int64, np.float64])
@pytest.mark.parametrize("n_values", [1, 2])
def test_stuck_wire_flag_counts_the_distinct_values(dtype, n_values):
    rng = np.random.default_rng(4)
    counts = np.round(20000 + rng.standard_normal((3000, 16)) * 100)
    counts[:, 9] = 31000 + rng.integers(0, n_values, 3000) * 7  # stuck on n_values levels
    counts[:5, 9] = 65535  # rail samples are left out of the count
    counts = counts.astype(dtype)
    names = [f"HW{k + 1:02d}" for k in range(16)]
    adc = {"conversion": 7.6e-5, "adc_bits": 16}
    found, dead = pl.check_wire_signals(
        counts, counts * 7.6e-5, path="x.h5", labels=names, thresholds=pl.DEFAULTS, **adc
    )
    assert dead == [9]
    found_n = int(re.search(r"stuck: (\d+) distinct", found[0].found).group(1))
    valid = counts[(counts[:, 9] > 0) & (counts[:, 9] < 65535), 9]
    assert found_n == np.unique(valid).size == n_values
