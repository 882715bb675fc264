"""The closed loop's per-sample products computed ahead or by their nonzero columns (slice S5 of issue 11):
``K' extra_k`` of every control sample as one stacked matrix-vector product equals, bit for bit, the product of each
sample alone (the plain reference), for the controller view as :func:`analysis.rig.runs.loop.controller_view` makes
it (every ``decim``-th row of a filtered signal: a strided view); the sensors' products by the columns that are not
zero (``gemv_blocks``) equal the whole products. The loop itself is compared with the loop written out with whole
products in ``tests/rig/test_S3_closed_loop.py``."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.rig.dynamics import gemv_blocks


@pytest.mark.parametrize("n_out, n_in, decim", [(12, 16, 2), (12, 16, 1), (8, 16, 3), (30, 16, 2)])
def test_stacked_products_are_the_per_sample_products(n_out, n_in, decim):
    rng = np.random.default_rng(n_out + n_in + decim)
    K = rng.standard_normal((n_out, n_in)) * np.exp(2 * rng.standard_normal((n_out, n_in)))
    K[:, 1::2] = 0.0  # every other hot-wire unused (HF-8, DF-8)
    extra = (rng.standard_normal((3000 * decim, n_in)) * np.exp(3 * rng.standard_normal(n_in)))[::decim][:2900]
    stacked = np.matmul(K, extra[:, :, None])[:, :, 0]
    for k in range(extra.shape[0]):
        assert np.array_equal(stacked[k], K @ extra[k])


def test_sensor_products_by_their_columns_are_the_whole_products():
    rng = np.random.default_rng(4)
    n_s, n_p, n_f, n_sensors = 24, 100, 64, 16
    n = n_s + n_p + n_f
    Cy = np.zeros((n_sensors, n))
    for s in range(n_sensors):  # each sensor's filter output: one state of its 4
        Cy[s, n_s + n_p + 4 * s + 3] = rng.uniform(0.5, 2.0)
    Kp = rng.standard_normal((12, n_sensors))
    for M in (Cy, np.rad2deg(Kp) @ Cy):
        ((_, _, c0, c1, B),) = gemv_blocks(M)
        assert c1 - c0 < n
        for _ in range(300):
            x = rng.standard_normal(n) * np.exp(3 * rng.standard_normal(n))
            assert np.array_equal(B @ x[c0:c1], M @ x)
