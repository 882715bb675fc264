"""Warm-started closed-loop stall search (Fig. 5.2's offset sweep): from a guess near the crossing it brackets and
returns the same stall point as the search from the top, to the search tolerance, in fewer closed loops; the
crossing it returns is a sign change of the growth rate of the exact sampled-data loop (checked on the loop itself);
a guess whose bracket fails falls back to the search from the top (the same number)."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.config import load_config
from analysis.control.loop import discrete_loop, rotate_plant
from analysis.control.products import ControlSetup

REPO = Path(__file__).resolve().parents[2]
XTOL = 1e-5


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    s = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    s.settings = s.settings.with_harmonics(16, 8)
    return s


@pytest.fixture(scope="module")
def cold(setup):
    return setup.stall("d08", "HFC", theta_o_deg=20.0, xtol=XTOL)


def _growth(setup, phi, theta_o):
    lin = setup.settings.linear(setup.compressor, setup.distortion("d08"), phi)
    return discrete_loop(
        rotate_plant(lin, theta_o), setup.structure("upstream_16"), setup.controllers["HFC"]
    ).growth_rate


@pytest.mark.parametrize("offset", [0.0, 3e-4, -8e-4])
def test_warm_start_finds_the_crossing_of_the_cold_search(setup, cold, offset):
    warm = setup.stall("d08", "HFC", theta_o_deg=20.0, xtol=XTOL, guess=cold.mean_flow + offset)
    assert abs(warm.mean_flow - cold.mean_flow) < 2 * XTOL
    assert warm.evaluations < cold.evaluations
    # independent of the search: the exact loop is unstable just below and stable just above
    assert _growth(setup, warm.mean_flow - 2 * XTOL, 20.0) > 0 > _growth(setup, warm.mean_flow + 2 * XTOL, 20.0)


def test_failed_warm_bracket_falls_back_to_the_search_from_the_top(setup, cold):
    # a guess far above the crossing: stable at every point of the warm brackets
    far = setup.stall("d08", "HFC", theta_o_deg=20.0, xtol=XTOL, guess=0.515)
    assert far.mean_flow == cold.mean_flow
