"""Table 5.2 and Fig. 5.2 run in one job (rule control_table_5_2) and share the rig's LQG designs: each distortion's
design is made once per process for the same plant and loop settings, and a design is never shared between
different settings."""

from pathlib import Path

import pytest

from analysis.config import load_config
from analysis.control import steps
from analysis.control.lqg import rig_lqg_settings
from analysis.control.products import SETUP_KEYS, ControlSetup
from analysis.jobs import Job

ROOT = Path(__file__).resolve().parents[2]
CFG = load_config(ROOT / "config" / "config.yaml")
MODEL = {k: v for k, v in CFG["model"].items() if k not in ("figures", "thesis_reference")}


def _job(section, **control):
    cfg = {k: CFG["control"][k] for k in (*SETUP_KEYS, section) if k in CFG["control"]} | control
    return Job(params={"control": cfg, "model": MODEL})


@pytest.fixture
def designs(monkeypatch):
    """lqg_controllers replaced by a recorder that returns one fresh object per design."""
    calls = []

    def fake(setup, open_loop=None, distortions=None, log=None):
        calls.append(list(distortions))
        return {"LQG": {d: object() for d in distortions}}, {d: {"target": d} for d in distortions}

    monkeypatch.setattr(steps, "lqg_controllers", fake)
    monkeypatch.setattr(steps, "_LQG_DESIGNS", {})
    return calls


def test_each_design_is_made_once(designs):
    setup = ControlSetup.from_config(_job("table_5_2").params.control, MODEL, root=ROOT)
    targets = list(rig_lqg_settings(setup.rig).targets)
    assert "d19" in targets
    extra, summaries = steps._lqg_designs(_job("table_5_2"), setup)
    assert designs == [targets] and list(extra["LQG"]) == list(summaries) == targets
    again, _ = steps._lqg_designs(_job("offset_sweep"), setup, distortions=["d19"])  # Fig. 5.2's section
    assert designs == [targets]  # no new design
    assert list(again["LQG"]) == ["d19"] and again["LQG"]["d19"] is extra["LQG"]["d19"]


def test_other_settings_get_their_own_design(designs):
    setup = ControlSetup.from_config(_job("offset_sweep").params.control, MODEL, root=ROOT)
    first, _ = steps._lqg_designs(_job("offset_sweep"), setup, distortions=["d19"])
    search = dict(CFG["control"]["search"], xtol=CFG["control"]["search"]["xtol"] / 2)
    other, _ = steps._lqg_designs(_job("offset_sweep", search=search), setup, distortions=["d19"])
    assert designs == [["d19"], ["d19"]] and other["LQG"]["d19"] is not first["LQG"]["d19"]
