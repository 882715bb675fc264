"""Fixtures shared by the control tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.config import load_config
from analysis.control.nonlinear import QuadraticModel
from analysis.control.products import ControlSetup

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def qm():
    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    setup = ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)
    setup.settings = setup.settings.with_harmonics(16, 8)
    lin = setup.settings.linear(setup.compressor, setup.distortion("d08"), 0.467)
    return QuadraticModel(lin, "psi")
