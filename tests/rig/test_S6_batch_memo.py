"""A simulate batch runs inside the model's memo of exact repeats (slice S6 of issue 11): the closed-loop stall runs of
one distortion walk the same grid of warm-started steady states and linear models from the same flow, and inside
:func:`analysis.model.memo.memoised` the second walk gets the first one's objects — with the numbers each walk
computes on its own outside the memo (the plain reference: fresh solvers, nothing kept), bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.config import load_config
from analysis.model.memo import memoised
from analysis.rig.campaign import make_simulator

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def sim():
    return make_simulator(load_config(REPO / "config/config.yaml"), "test", REPO)


def _walk(sim, row, grid):
    """One stall run's walk: a fresh solver, the linear model at each grid flow in turn (``ramp_closed_loop``)."""
    solver = sim.model.solver(sim.compressor_for(row), sim.distortion(row))
    return [solver.linear(float(phi)) for phi in grid]


def test_second_walk_is_the_first_and_the_fresh_one(sim):
    row = {"distortion": "d19", "distortion_magnitude": 1.9, "distortion_extent_deg": 120.0, "screen_angle_deg": 0.0}
    step = sim.s["stall_model"]["grid_step"]
    grid = np.arange(0.474867 + step, 0.474867 - 6.5 * step, -step)
    fresh = _walk(sim, row, grid)
    with memoised():
        first, second = _walk(sim, row, grid), _walk(sim, row, grid)
    for f, a, b in zip(fresh, first, second):
        assert b is a and b.steady is a.steady  # the repeat is the first walk's result
        for name in ("A", "Bz", "C", "Dz", "G", "E"):
            assert np.array_equal(getattr(b, name), getattr(f, name))
        assert np.array_equal(b.steady.phi, f.steady.phi)
