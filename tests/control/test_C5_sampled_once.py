"""Inside the model's memo a plant is sampled once per loop (C5): the loops of two controllers closed on the same
plant object share one zero-order hold (and the saturated loop one vane-space sampling), and give the matrices and
eigenvalues of the plain computation (outside the memo) bit for bit."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import analysis.control.loop as loop
import analysis.control.saturation as saturation
from analysis.config import load_config
from analysis.control.products import ControlSetup
from analysis.model.memo import memoised

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup():
    """The config's control setup at 16 steady and 8 perturbation harmonics (a small plant)."""
    cfg = load_config(REPO / "config/config.yaml")
    full = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    return dataclasses.replace(full, settings=full.settings.with_harmonics(16, 8))


def _counting_exponentials(monkeypatch):
    """The calls of ``scipy.linalg.expm`` from now on: one per sampling of a plant (the zero-order hold)."""
    calls = []
    original = scipy.linalg.expm

    def counted(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(scipy.linalg, "expm", counted)
    return calls


def test_two_controllers_share_one_sampling_and_match_the_plain_loops(setup, monkeypatch):
    st = setup.structure("upstream_16")
    lin = setup.settings.linear(setup.compressor, setup.distortion("d08"), 0.47)
    plain = [loop.discrete_loop(lin, st, setup.controller(c)) for c in ("DF", "HF")]
    calls = _counting_exponentials(monkeypatch)
    with memoised():
        memo_loops = [loop.discrete_loop(lin, st, setup.controller(c)) for c in ("DF", "HF")]
    assert len(calls) == 1
    for a, b in zip(plain, memo_loops):
        assert np.array_equal(a.matrix, b.matrix) and np.array_equal(a.eigenvalues, b.eigenvalues)
    # outside the memo every loop samples its plant again
    loop.discrete_loop(lin, st, setup.controller("DF"))
    assert len(calls) == 2


def test_saturated_loop_samples_its_vane_space_once(setup, monkeypatch):
    st = setup.structure("upstream_16")
    lin = setup.settings.linear(setup.compressor, setup.distortion("d08"), 0.47)
    ctrl = setup.controller("DF")
    plain = [saturation.saturated_returns(lin, st, ctrl, np.deg2rad(lim), 0.1, 120) for lim in (3.0, 15.0)]
    reference = saturation._vane_space(lin, st)
    calls = _counting_exponentials(monkeypatch)
    with memoised():
        memo_runs = [saturation.saturated_returns(lin, st, ctrl, np.deg2rad(lim), 0.1, 120) for lim in (3.0, 15.0)]
        shared = saturation._vane_space(lin, st)
    assert len(calls) == 1 and memo_runs == plain
    assert all(np.array_equal(a, b) for a, b in zip(shared[:3], reference[:3])) and shared[3] == reference[3]
