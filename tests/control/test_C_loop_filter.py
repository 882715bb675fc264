"""The loop's tabled anti-alias filter (analysis.control.loop._ANTI_ALIAS) is bit for bit SciPy's design: the
state space of scipy.signal.tf2ss(scipy.signal.bessel(...)) for the rig file's filter; an untabled filter is
SciPy's; the filter is -3 dB at its cut-off (an independent property of the design)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from analysis.control.loop import LoopSettings, anti_alias_state_space
from analysis.rigdata.description import RigConfig

REPO = Path(__file__).resolve().parents[2]


def _scipy(order, cutoff):
    b, a = scipy.signal.bessel(order, cutoff, btype="low", analog=True, norm="mag")
    return scipy.signal.tf2ss(b, a)[:3]


@pytest.mark.parametrize("cutoff", ["rig", 3.0])
def test_filter_is_scipys_design_bit_for_bit(cutoff):
    settings = LoopSettings.from_rig(RigConfig.from_yaml(REPO / "config/rigs/mit_three_stage.yaml"))
    wc = settings.filter_cutoff if cutoff == "rig" else cutoff
    ours, ref = anti_alias_state_space(settings.filter_order, wc), _scipy(settings.filter_order, wc)
    for x, y in zip(ours, ref):
        assert x.shape == y.shape and x.tobytes() == y.tobytes()
    Af, Bf, Cf = ours
    h = (Cf @ np.linalg.solve(1j * wc * np.eye(Af.shape[0]) - Af, Bf))[0, 0]
    assert abs(h) == pytest.approx(1 / np.sqrt(2), rel=1e-9)
