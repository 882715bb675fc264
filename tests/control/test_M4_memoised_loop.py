"""The control stage's searches inside the model's memo (:func:`analysis.model.memo.memoised`, as the fat jobs
``control_products`` and ``control_table_5_2`` run them) give the numbers of the plain searches bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.config import load_config
from analysis.control.products import ControlSetup
from analysis.control.saturation import saturated_stall_point
from analysis.model.memo import memoised

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(REPO / "config/config.yaml")
    setup = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    setup.settings = setup.settings.with_harmonics(16, 8)
    return setup


def _searches(setup):
    """Two closed-loop searches from the top (they share their first plants) and a rotated one, then a saturated
    search continuing one steady solver."""
    df = setup.stall("d08", "DF")
    hf = setup.stall("d08", "HF")
    turned = setup.stall("d08", "HF", theta_o_deg=30.0, guess=hf.mean_flow)
    solver = setup.settings.solver(setup.compressor, setup.distortion("d08"))
    sat = saturated_stall_point(
        solver,
        setup.structure("upstream_16"),
        setup.controller("DF"),
        np.deg2rad(3.0),
        0.1,
        df.mean_flow,
        df.mean_flow + 0.01,
        n_samples=200,
        xtol=1e-3,
    )
    return df, hf, turned, sat


def test_memoised_closed_loop_searches_are_the_plain_ones(setup):
    plain = _searches(setup)
    with memoised():
        memo = _searches(setup)
        again = _searches(setup)  # every plant now from the memo
    for a, b, c in zip(plain[:3], memo[:3], again[:3]):
        assert a.mean_flow == b.mean_flow == c.mean_flow
        assert a.eigenvalue == b.eigenvalue == c.eigenvalue
        assert np.array_equal(a.loop.matrix, b.loop.matrix) and np.array_equal(a.loop.matrix, c.loop.matrix)
    assert plain[3] == memo[3] == again[3]
