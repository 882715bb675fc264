"""The light step runner (``python -m analysis.jobs``) and its one job object, :class:`analysis.jobs.Job`.

Every ``steps.py`` rule of the workflow runs through it (issue 11: no Snakemake import in the job), so the job must
behave as the Snakemake object the steps were written for: entries by name, by position and with ``.get``; the
log file as ``log[0]``; settings in the config's order; stderr and logging in the rule's log.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.jobs import Job, NamedList, job_spec

ROOT = Path(__file__).resolve().parents[1]


def test_named_list_reads_as_snakemakes_named_lists():
    x = NamedList({"png": "a.png", "svg": "a.svg", "fits": ["f1.json", "f2.json"]})
    assert x[0] == "a.png" and x.svg == "a.svg" and x["fits"] == ["f1.json", "f2.json"] and x[-1] == x.fits
    assert list(x) == ["a.png", "a.svg", ["f1.json", "f2.json"]] and len(x) == 3
    assert x.get("csv") is None and x.get("csv", "b.csv") == "b.csv" and list(x.keys()) == ["png", "svg", "fits"]
    with pytest.raises(AttributeError, match="no entry 'csv'.*known"):
        x.csv
    with pytest.raises(KeyError, match="no entry 'csv'"):
        x["csv"]


def test_job_from_spec_keeps_the_settings_order_and_the_wildcards():
    settings = {"distortions": {"uniform": 0.0, "d08": 0.8, "d19": 1.9}}
    spec = json.loads(
        job_spec("r", {"_0": "in.json"}, {"png": "o.png"}, settings, "r.log", wildcards={"fig": "x"}, sort_keys=False)
    )
    job = Job.from_spec(spec)
    assert list(job.params.distortions) == ["uniform", "d08", "d19"]  # a step iterating over it sees config order
    assert job.input[0] == "in.json" and job.output.png == "o.png" and job.wildcards.fig == "x"
    assert job.log[0] == "r.log" and job.name == "r"
    assert list(json.loads(job_spec("r", {}, {}, settings))["params"]["distortions"]) == ["d08", "d19", "uniform"]
    assert len(Job().log) == 0


def test_the_runner_runs_a_model_step_with_the_rules_log(tmp_path):
    """``model_table_3_2`` through the command line: its products where the spec says, its log where --log says."""
    out = {"csv": str(tmp_path / "t.csv"), "md": str(tmp_path / "t.md")}
    spec = job_spec("", {"compressor": str(ROOT / "config/compressors/mit_three_stage.yaml")}, out, sort_keys=False)
    log = tmp_path / "logs" / "table_3_2.log"
    r = subprocess.run(
        [sys.executable, "-m", "analysis.jobs", "analysis.model.steps:model_table_3_2", spec, "--log", str(log)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert Path(out["csv"]).stat().st_size > 0 and Path(out["md"]).read_text().count("|") > 10
    text = log.read_text()
    assert "model_table_3_2: start" in text and "model_table_3_2: done" in text  # the name from the target
    bad = subprocess.run(
        [sys.executable, "-m", "analysis.jobs", "analysis.model.steps:model_table_3_2", spec, "--log"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert bad.returncode == 2 and "usage" in bad.stderr


def test_a_product_named_summary_is_not_taken_for_a_batch_summary(tmp_path, monkeypatch):
    """Fig. 3.7's rule calls its JSON product ``summary``: the runner must leave what the step wrote (a batch
    summary is written only for a batch job, whose outputs also name the files/folders it covers)."""
    import types

    from analysis import jobs

    step = types.ModuleType("analysis._test_summary_step")
    step.write = lambda job: Path(job.output.summary).write_text('{"pole_crossings_deg": [1.0]}')
    monkeypatch.setitem(sys.modules, "analysis._test_summary_step", step)
    import logging

    monkeypatch.setattr(sys, "stderr", sys.stderr)  # the runner points stderr at the job's log: restored after
    monkeypatch.setattr(logging.getLogger(), "handlers", [])  # and adds its handlers to the root logger
    out = tmp_path / "fig_3_7_summary.json"
    jobs.run("analysis._test_summary_step:write", {"output": {"summary": str(out)}, "log": str(tmp_path / "a.log")})
    assert json.loads(out.read_text()) == {"pole_crossings_deg": [1.0]}
    batch = tmp_path / "batch.json"
    (tmp_path / "run.h5").write_bytes(b"x")
    jobs.run(
        "analysis._test_summary_step:write",
        {"output": {"summary": str(batch), "files": [str(tmp_path / "run.h5")]}, "log": str(tmp_path / "b.log")},
    )
    assert list(json.loads(batch.read_text())["files"]) == [str(tmp_path / "run.h5")]  # the batch summary


def test_a_long_job_description_goes_to_a_file_named_by_its_hash(tmp_path):
    """Snakemake stores a job's command with every output's metadata: a batch's long description is written once,
    to a file named by the SHA-256 of its text (hashlib on the same bytes, an independent digest), and read back as
    the same description; a short one stays inline; an edited file is refused with its path."""
    import hashlib

    from analysis.jobs import read_spec, spec_argument

    short = job_spec("r", {}, {"csv": "a.csv"})
    assert spec_argument(short, tmp_path) == short and read_spec(short) == json.loads(short)
    runs = [{"run_id": f"forced_{k:03d}", "interim": f"data/interim/forced_{k:03d}.h5"} for k in range(200)]
    long = job_spec("processing_batch_x", {}, {"summary": "s.json"}, {"runs": runs})
    arg = spec_argument(long, tmp_path / "specs")
    path = Path(arg[1:])
    assert arg.startswith("@") and path.name == hashlib.sha256(long.encode()).hexdigest()[:16] + ".json"
    assert len(arg) < 200 < len(long) and read_spec(arg) == json.loads(long)
    assert spec_argument(long, tmp_path / "specs") == arg  # the same description, the same file, not rewritten
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary file left
    path.write_text(long.replace("forced_007", "forced_999"))
    with pytest.raises(ValueError, match=f"{path.name}.*does not match its name"):
        read_spec(arg)
