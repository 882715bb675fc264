"""Shared test fixtures.

``ci_campaign`` (session scope) generates the ``ci`` synthetic campaign of the rig simulator once per
test session into a temporary folder (13 runs covering every run kind — calibration, steady speed line
and profile map, open-loop noise, forced response, closed-loop forced and noise, stall inception; about
10 s on 2 cores). It returns a :class:`CiCampaign` with

* ``raw`` — ``<tmp>/raw/ci``: ``runs.tsv`` and one folder per run (the raw logs; what the analysis reads),
* ``truth`` — ``<tmp>/truth/ci``: ``<run_id>/truth.h5`` and ``truth.yaml``, ``campaign.json`` (model stall
  points per distortion) — only tests and the ground-truth report may read these,
* ``run_sheet`` — ``raw / "runs.tsv"`` (identical to the committed ``config/campaigns/ci.tsv``),
* ``sheet`` — the run sheet as a DataFrame (:func:`analysis.rigdata.formats.read_run_sheet`),
* ``config`` — the parsed ``config/config.yaml`` used to generate it,
* ``run(kind=None, **match)`` — run ids of the sheet filtered by column values.

The files are shared by all tests of the session: treat them as read-only (copy a run folder to
``tmp_path`` before corrupting it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]


@dataclass
class CiCampaign:
    raw: Path
    truth: Path
    run_sheet: Path
    sheet: pd.DataFrame
    config: dict

    def runs(self, kind: str | None = None, **match) -> list[str]:
        df = self.sheet
        if kind is not None:
            df = df[df["kind"] == kind]
        for col, val in match.items():
            df = df[df[col] == val]
        return list(df["run_id"])


@pytest.fixture(scope="session")
def ci_campaign(tmp_path_factory) -> CiCampaign:
    """The ``ci`` campaign, generated once per session (see the module docstring)."""
    from analysis.rig.campaign import load_config, simulate_campaign
    from analysis.rigdata.formats import read_run_sheet

    cfg = load_config(REPO / "config" / "config.yaml")
    root = tmp_path_factory.mktemp("ci_campaign")
    raw, truth = root / "raw" / "ci", root / "truth" / "ci"
    sheet = read_run_sheet(REPO / cfg["simulation"]["campaigns_dir"] / "ci.tsv")
    simulate_campaign(cfg, "ci", sheet, raw, truth, jobs=2, root=REPO)
    return CiCampaign(
        raw=raw, truth=truth, run_sheet=raw / "runs.tsv", sheet=read_run_sheet(raw / "runs.tsv"), config=cfg
    )


# Tests that share an expensive session fixture run on one pytest-xdist worker (``make test`` runs
# ``pytest -n 2 --dist loadgroup``), which builds the fixture once: fixture -> xdist group.
XDIST_GROUPS = {
    # tests/workflow: the ci workflow, its report, then the recorded campaigns; and the tests that read the ci
    # workflow's products (tests/workflow/test_ci_recovery.py)
    "scratch_checkout": "workflow",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        groups = {XDIST_GROUPS[f] for f in getattr(item, "fixturenames", ()) if f in XDIST_GROUPS}
        for group in sorted(groups):
            item.add_marker(pytest.mark.xdist_group(group))
