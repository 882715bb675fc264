"""The extended model against the thesis's own numbers (Table 4.1, §4.2.1), tolerances stated.

The thesis values are read from config/thesis_reference.yaml (reference data, never used by code paths).
Errata (shared/docs/thesis-errata.md) say a correct implementation lands within about +-0.01.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.model import Compressor, Distortion, stall_point

REF = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "thesis_reference.yaml").read_text())
COMP = Compressor.mit_three_stage()
DISTORTIONS = {
    "uniform": Distortion.uniform(),
    "d08": Distortion.square(0.8, 120, 180),
    "d19": Distortion.square(1.9, 120, 180),
}


@pytest.fixture(scope="module")
def stall_points():
    return {k: stall_point(COMP, d) for k, d in DISTORTIONS.items()}


@pytest.mark.parametrize("key", ["uniform", "d08", "d19"])
def test_table_4_1_xhg_stall_points(stall_points, key):
    # tolerance 0.0025 in flow coefficient (the thesis prints 3 decimals; errata: ~0.01 reproducibility)
    assert abs(stall_points[key].mean_flow - REF["table_4_1_xhg_stall"][key]) < 0.0025


def test_distortion_raises_stall_point_in_order(stall_points):
    assert stall_points["uniform"].mean_flow < stall_points["d08"].mean_flow < stall_points["d19"].mean_flow


def test_section_4_2_1_eigenvalues_at_neutral_stability(stall_points):
    modes = {m.number: m.eigenvalue for m in stall_points["d19"].linear_model.modes(radius=1.5) if m.number >= 0}
    for k in range(4):
        re, im = REF["eigenvalues_4_2_1"][f"lambda{k}"]
        assert abs(modes[k] - complex(re, im)) < 0.015, (k, modes[k])
    # the neutral mode is the first mode (Fig. 3.3 numbering)
    assert stall_points["d19"].mode.number == 1
