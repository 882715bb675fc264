"""Batches of runs (analysis.processing.campaign.plan_batches) and the light job runner (analysis.jobs).

Checked against the properties the workflow relies on (issue 11): every run in exactly one batch, in sheet order;
the record-time budget; one operating-point set per forced batch (its transfer function is one job's input);
appending a run changes only the last batch of its group; a failing run is named, not skipped.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from analysis.processing.campaign import opset_name, plan_batches
from analysis.rigdata.formats import read_run_sheet

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def thesis_sheet() -> pd.DataFrame:
    return read_run_sheet(ROOT / "config" / "campaigns" / "thesis.tsv")


def test_every_run_in_exactly_one_batch_in_sheet_order(thesis_sheet):
    batches = plan_batches(thesis_sheet, record_s=600.0, max_runs=64)
    flat = [r for runs in batches.values() for r in runs]
    assert sorted(flat) == sorted(thesis_sheet["run_id"].astype(str))
    assert len(flat) == len(set(flat))
    position = {r: i for i, r in enumerate(thesis_sheet["run_id"].astype(str))}
    for runs in batches.values():
        assert [position[r] for r in runs] == sorted(position[r] for r in runs)


def test_budget_and_one_operating_point_set_per_forced_batch(thesis_sheet):
    record_s, max_runs = 300.0, 20
    batches = plan_batches(thesis_sheet, record_s=record_s, max_runs=max_runs)
    rows = {str(r["run_id"]): r for _, r in thesis_sheet.iterrows()}
    for batch, runs in batches.items():
        seconds = sum(float(rows[r]["duration_s"]) for r in runs)
        assert len(runs) <= max_runs
        assert seconds <= record_s or len(runs) == 1, (batch, seconds)
        kinds = {rows[r]["kind"] for r in runs}
        assert len(kinds) == 1, batch
        if kinds == {"forced"}:
            assert len({opset_name(rows[r]) for r in runs}) == 1, batch
    # far fewer jobs than runs: the point of batching (432 runs -> a few dozen batches)
    assert len(batches) < len(thesis_sheet) / 5


def test_simulator_batches_group_by_kind_within_the_budget(thesis_sheet):
    """group_by="kind" (the simulator's plan): one kind per batch, forced sets mixed, the same budget, fewer jobs."""
    record_s, max_runs = 1200.0, 128
    batches = plan_batches(thesis_sheet, record_s=record_s, max_runs=max_runs, group_by="kind")
    rows = {str(r["run_id"]): r for r in thesis_sheet.to_dict("records")}
    assert sorted(r for runs in batches.values() for r in runs) == sorted(rows)
    for batch, runs in batches.items():
        (kind,) = {rows[r]["kind"] for r in runs}
        assert batch.startswith(f"{kind}__"), batch
        assert len(runs) <= max_runs
        assert sum(float(rows[r]["duration_s"]) for r in runs) <= record_s or len(runs) == 1, batch
    forced = [runs for b, runs in batches.items() if b.startswith("forced__")]
    assert any(len({opset_name(rows[r]) for r in runs}) > 1 for runs in forced)  # sets share a simulate job
    # the kinds' budgets filled in sheet order: the fewest batches that the limits allow for each kind
    for kind in set(thesis_sheet["kind"]):
        runs = thesis_sheet[thesis_sheet["kind"] == kind]
        seconds = float(runs["duration_s"].astype(float).sum())
        n = sum(b.startswith(f"{kind}__") for b in batches)
        assert n >= max(len(runs) / max_runs, seconds / record_s)
    assert len(batches) < len(plan_batches(thesis_sheet, record_s=record_s, max_runs=max_runs))


def test_appending_a_run_changes_only_the_last_batch_of_its_group(thesis_sheet):
    before = plan_batches(thesis_sheet)
    last_forced = thesis_sheet[thesis_sheet["kind"] == "forced"].iloc[-1].copy()
    last_forced["run_id"] = str(last_forced["run_id"]) + "_repeat"
    after = plan_batches(pd.concat([thesis_sheet, last_forced.to_frame().T], ignore_index=True))
    changed = {b for b in after if before.get(b) != after[b]}
    group = opset_name(last_forced)
    assert len(changed) == 1
    (batch,) = changed
    assert batch.startswith(group + "__")
    assert batch == max(b for b in after if b.startswith(group + "__"))


@pytest.mark.parametrize("kwargs", [{"record_s": 0.0}, {"record_s": -1.0}, {"max_runs": 0}])
def test_bad_budget_is_refused(thesis_sheet, kwargs):
    with pytest.raises(ValueError, match="record_s > 0 and max_runs >= 1"):
        plan_batches(thesis_sheet, **kwargs)


def test_unknown_grouping_is_refused(thesis_sheet):
    with pytest.raises(ValueError, match="grouped by 'set' or 'kind', got group_by='opset'"):
        plan_batches(thesis_sheet, group_by="opset")


def test_a_failing_run_is_named_and_the_others_still_run(tmp_path):
    """Two runs, one with no raw folder: the job fails, the log names that run and the error, the other run is tried."""
    good_dir = ROOT / "data" / "raw" / "sample" / "steady_d19_0.500"
    plan = [
        {"run_id": "steady_d19_0.500", "run_dir": str(good_dir), "interim": str(tmp_path / "good.h5")},
        {"run_id": "missing_run", "run_dir": str(tmp_path / "missing_run"), "interim": str(tmp_path / "bad.h5")},
    ]
    log = tmp_path / "job.log"
    spec = {
        "name": "processing_ingest_test",
        "params": {
            "runs": plan,
            "ingest_settings": {
                "rig": str(ROOT / "config" / "rigs" / "mit_three_stage.yaml"),
                "plausibility": None,
                "consistency": None,
            },
        },
        "log": str(log),
    }
    proc = subprocess.run(
        [sys.executable, "-m", "analysis.jobs", "analysis.processing.steps:ingest_batch", json.dumps(spec)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 1
    text = log.read_text()
    assert "1 of 2 run(s) failed to ingest" in text and "missing_run:" in text
    assert "[1/2] ingest steady_d19_0.500 (" in text and "[2/2] ingest missing_run FAILED" in text
    assert (tmp_path / "good.h5").is_file() and not (tmp_path / "bad.h5").exists()
    # the progress lines reach the terminal (Snakemake shows the job's stderr)
    assert "[1/2] ingest steady_d19_0.500" in proc.stderr


def test_runner_refuses_targets_outside_the_package():
    proc = subprocess.run(
        [sys.executable, "-m", "analysis.jobs", "os:system", "{}"], capture_output=True, text=True, cwd=ROOT
    )
    assert proc.returncode != 0 and "analysis.<module>:<function>" in proc.stderr


def test_batch_summary_digests_every_file_and_a_failed_batch_writes_none(tmp_path):
    """The summary a batch job writes last (what the campaign-wide rules depend on): the SHA-256 of each of its
    files, computed here independently; a batch that fails writes no summary (its dependents cannot run on it)."""
    import hashlib

    good_dir = ROOT / "data" / "raw" / "sample" / "steady_d19_0.500"
    settings = {
        "rig": str(ROOT / "config" / "rigs" / "mit_three_stage.yaml"),
        "plausibility": None,
        "consistency": None,
    }

    def job(plan, summary):
        spec = {
            "name": "processing_ingest_test",
            "params": {"runs": plan, "ingest_settings": settings},
            "output": {"summary": str(summary), "files": [e["interim"] for e in plan], "folders": [str(good_dir)]},
            "log": str(tmp_path / "job.log"),
        }
        return subprocess.run(
            [sys.executable, "-m", "analysis.jobs", "analysis.processing.steps:ingest_batch", json.dumps(spec)],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )

    good = [{"run_id": "steady_d19_0.500", "run_dir": str(good_dir), "interim": str(tmp_path / "good.h5")}]
    proc = job(good, tmp_path / "batches" / "ok.json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads((tmp_path / "batches" / "ok.json").read_text())
    expected = {
        str(p): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in [tmp_path / "good.h5", *sorted(good_dir.iterdir())]
        if p.is_file()
    }
    assert summary["files"] == expected and len(expected) >= 4
    bad = good + [
        {"run_id": "missing_run", "run_dir": str(tmp_path / "missing_run"), "interim": str(tmp_path / "bad.h5")}
    ]
    assert job(bad, tmp_path / "batches" / "bad.json").returncode == 1
    assert not (tmp_path / "batches" / "bad.json").exists()
