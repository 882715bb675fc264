"""The control stage's workflow steps (analysis.control.steps) reached without Snakemake.

``control_table_5_1`` runs for real, from Python and through the light runner's command line, with the settings
rule ``control_table_5_1`` passes (the validated ``control:`` keys of ``ControlSetup``, the model's numerics). The
table is checked against the rig file itself: every constant-gain controller's |k_pq| is its ``kpq`` entry times
``gain_scale`` and β_pq its ``bpq`` entry (deg); an extra controller is its base with the overridden entries.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.config import load_config
from analysis.control import steps
from analysis.jobs import Job, job_spec

ROOT = Path(__file__).resolve().parents[2]
CFG = load_config(ROOT / "config" / "config.yaml")
# what workflow/rules/control.smk passes: CONTROL_SETTINGS[""] and MODEL_NUMERICS
SETUP_KEYS = ("rig", "max_harmonic", "extra_controllers", "loop_overrides", "layouts", "search")
CONTROL = {k: CFG["control"][k] for k in SETUP_KEYS if k in CFG["control"]}
MODEL = {k: v for k, v in CFG["model"].items() if k not in ("figures", "thesis_reference")}
RIG = yaml.safe_load((ROOT / CFG["control"]["rig"]).read_text())["control"]


def _expected_gains() -> dict[str, dict[str, float]]:
    """{controller: {"k11": |k|, "beta11_deg": deg, ...}} straight from the rig file and the extra controllers."""
    gains = {name: dict(entries) for name, entries in RIG["controllers"].items()}
    for name, extra in CONTROL["extra_controllers"].items():
        gains[name] = gains[extra["base"]] | {k: v for k, v in extra.items() if k not in ("base", "description")}
    out = {}
    for name, entries in gains.items():
        row = {}
        for key, value in entries.items():
            pq = key[1:]
            if key.startswith("k"):
                row[f"k{pq}"] = value * RIG["gain_scale"]
            else:
                row[f"beta{pq}_deg"] = value
        out[name] = row
    return out


def _check_table(csv: Path) -> None:
    table = pd.read_csv(csv).set_index("controller")
    expected = _expected_gains()
    assert list(table.index) == list(expected)
    for name, row in expected.items():
        for col, value in row.items():
            assert table.loc[name, col] == pytest.approx(value, abs=1e-9), (name, col)
        for col in table.columns:
            if col.startswith("k") and col not in row:  # a gain the rig file does not give: zero, phase undefined
                assert table.loc[name, col] == 0.0, (name, col)
                assert np.isnan(table.loc[name, f"beta{col[1:]}_deg"]), (name, col)


def test_table_5_1_step_gives_the_rig_files_gains(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)  # the config's rig path is relative to the checkout, as in a workflow job
    out = {"csv": str(tmp_path / "table_5_1.csv"), "md": str(tmp_path / "table_5_1.md")}
    steps.control_table_5_1(Job(output=out, params={"control": CONTROL, "model": MODEL}))
    _check_table(Path(out["csv"]))
    assert Path(out["md"]).read_text().count("|") > 10


def test_the_runner_runs_table_5_1_with_the_rules_log(tmp_path):
    out = {"csv": str(tmp_path / "t.csv"), "md": str(tmp_path / "t.md")}
    spec = job_spec(
        "",
        {"rig": CFG["control"]["rig"]},
        out,
        {"control": CONTROL, "model": MODEL},
        sort_keys=False,
    )
    log = tmp_path / "logs" / "table_5_1.log"
    step = "analysis.control.steps:control_table_5_1"
    cmd = [sys.executable, "-m", "analysis.jobs", step, spec, "--log", str(log)]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    _check_table(Path(out["csv"]))
    text = log.read_text()
    assert "Table 5.1" in text and "HFC" in text and "done in" in text
    assert json.loads(spec)["params"]["control"]["rig"] == CFG["control"]["rig"]


def test_offset_sweep_leaves_out_an_unknown_controller():
    class Setup:
        controllers = {"HF": "hf-controller"}

    extra = {"LQG": {"d08": "lqg-d08", "d19": "lqg-d19"}}
    got = steps._sweep_controllers(Setup(), ["LQG", "nope", "HF"], extra, "d08")
    assert got == {"LQG": "lqg-d08", "HF": "hf-controller"}
