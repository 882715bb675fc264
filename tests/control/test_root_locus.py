"""The batched root locus (Fig. 5.5) against the loop built gain by gain, and its zero-gain row against the open
loop; Table 5.2's simulated-rig column from a per-run stall table (mean per controller, "not run", "did not stall")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.config import load_config, load_yaml, validate_config
from analysis.control.loop import discrete_loop, root_locus
from analysis.control.products import ControlSetup, rig_controller_of, rig_stall_points

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    return ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)


@pytest.mark.parametrize("name", ["HF", "DF"])
def test_batched_locus_equals_each_gains_loop(setup, name):
    lin = setup.settings.linear(setup.compressor, setup.distortion("d19"), 0.468)
    st = setup.structure("upstream_16")
    gains = np.array([0.0, 0.3, 1.0])
    lam = root_locus(lin, st, setup.controller(name), gains)
    for g, row in zip(gains, lam):
        ref = discrete_loop(lin, st, setup.controller(name), gain=g).eigenvalues
        near = ref[np.abs(ref) < 5.0]  # every eigenvalue a figure could show
        assert np.max(np.min(np.abs(near[:, None] - row[None, :]), axis=1)) < 1e-9
        assert np.all(np.diff(row.real) <= 0)  # sorted by decreasing real part
    # zero gain: the open-loop modes of the plant are closed-loop eigenvalues
    for m in lin.modes(radius=1.5):
        assert np.min(np.abs(lam[0] - m.eigenvalue)) < 1e-8


def test_rig_column_from_per_run_stall_points():
    runs = pd.DataFrame(
        {
            "run_id": ["stall_d08_DF", "stall_d08_DF_2", "stall_d08_HF", "stall_d19"],
            "distortion": ["d08", "d08", "d08", "d19"],
            "controller": ["DF", "DF", "HF", "none"],
            "phi_stall_experiment": [0.440, 0.444, np.nan, 0.47],
            "stalled": [True, True, False, True],
        }
    )
    assert rig_stall_points(runs, "d08", "DF") == (pytest.approx(0.442), 2, "")
    assert rig_stall_points(runs, "d08", "HF")[2] == "did not stall"
    assert rig_stall_points(runs, "d08", "LQG")[2] == "not run"
    assert rig_stall_points(None, "d19", "none")[2] == "not run"  # a recorded campaign without stall runs
    assert rig_stall_points(runs, "d19", "none")[0] == pytest.approx(0.47)
    rotor1, upstream_8, default = _validated_rows(
        {"label": "a", "controller": "DF", "layout": "rotor1_8"},
        {"label": "b", "controller": "DF", "layout": "upstream_8", "rig_controller": "DF-8"},
        {"label": "c", "controller": "HF"},  # no layout: the schema's default, upstream_16
    )
    assert rig_controller_of(rotor1) is None  # no sensors behind rotor 1
    assert rig_controller_of(upstream_8) == "DF-8"
    assert rig_controller_of(default) == "HF"


def _validated_rows(*rows):
    """Table 5.2 rows as the workflow and the CLI see them: in the project's config, validated (defaults filled)."""
    cfg = load_yaml(REPO / "config/config.yaml", what="config file")
    cfg["control"]["table_5_2"]["rows"] = [dict(r) for r in rows]
    return validate_config(cfg)["control"]["table_5_2"]["rows"]
