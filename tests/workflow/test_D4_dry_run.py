"""What Snakemake tracks of the per-run files (issue 11: the parse and the dry run), read from a forced dry run
(`snakemake -n -F -p`) of the ``ci`` campaign in the checkout: nothing runs.

Each run has two files Snakemake tracks one by one — its raw manifest (the input of its processing batch: a changed
run re-runs its batch only) and its report page (a target of its own); its interim, processed, spectrum and truth
files are covered by the summary of the batch that writes them. A rule whose job reads such a file depends on
that summary: checked here against the batch plan (analysis.processing.campaign.plan_batches) and the layout.
"""

import json
import re
import shlex

from scratch import ROOT, run_snakemake

from analysis.processing.campaign import plan_batches
from analysis.rigdata.formats import read_run_sheet

CI = "campaign={kind: simulated, name: ci}"


def _jobs(text: str) -> list[dict]:
    """Rule, inputs, outputs and the job description (its ``python -m analysis.jobs`` argument) of every job."""
    jobs: list[dict] = []
    for line in text.splitlines():
        if m := re.match(r"(?:local)?rule (\w+):$", line):
            jobs.append({"rule": m.group(1), "input": [], "output": [], "spec": None})
        elif jobs and (m := re.match(r"    (input|output): (.*)$", line)):
            jobs[-1][m.group(1)] = m.group(2).split(", ")
        elif jobs and (m := re.match(r"(?:Shell command: )?(python -m analysis\.jobs .*)$", line)):
            arg = shlex.split(m.group(1))[4]
            jobs[-1]["spec"] = json.loads((ROOT / arg[1:]).read_text() if arg.startswith("@") else arg)
    return jobs


def _files(value) -> list[str]:
    """Every string inside ``value`` (nested dicts and lists): the paths a job description names."""
    if isinstance(value, dict):
        return [f for v in value.values() for f in _files(v)]
    if isinstance(value, list):
        return [f for v in value for f in _files(v)]
    return [value] if isinstance(value, str) else []


def test_per_run_files_are_tracked_through_the_batch_summaries():
    dry = run_snakemake(ROOT, "-n", "-F", "-p", "-j1", "--config", CI, timeout=300)
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = _jobs(dry.stdout + dry.stderr)
    sheet = read_run_sheet(ROOT / "config" / "campaigns" / "ci.tsv")
    runs = [str(r) for r in sheet["run_id"]]
    proc_batch = {r: b for b, rs in plan_batches(sheet).items() for r in rs}
    sim_batch = {r: b for b, rs in plan_batches(sheet, 1200.0, 128, group_by="kind").items() for r in rs}
    # what a batch job declares: its summary, and per run the manifest (simulator) or the report page (processing)
    for job in jobs:
        if job["rule"].startswith("simulate_batch_"):
            assert all(f.endswith(("/manifest.yaml", ".json")) for f in job["output"]), job["output"]
        if job["rule"].startswith("processing_batch_"):
            assert all(f.endswith((".batch.json", "/report.html")) for f in job["output"]), job["output"]
    declared = {f for job in jobs for f in job["output"]}
    assert {f"reports/runs/{r}/report.html" for r in runs} <= declared
    assert {f"data/simulated/ci/raw/{r}/manifest.yaml" for r in runs} <= declared
    # a job reading a run's interim, processed, spectrum or truth file depends on the file or on its batch summary
    patterns = {
        r"data/interim/ci/(.+)\.h5$": lambda r: f"data/processed/ci/batches/{proc_batch[r]}.batch.json",
        r"data/processed/ci/runs/(.+)\.h5$": lambda r: f"data/processed/ci/batches/{proc_batch[r]}.batch.json",
        r"data/processed/ci/spectra/(.+)\.npz$": lambda r: f"data/processed/ci/batches/{proc_batch[r]}.batch.json",
        r"data/simulated/ci/truth/([^/]+)/truth\.h5$": lambda r: f"data/simulated/ci/batches/{sim_batch[r]}.json",
    }
    checked = set()
    for job in jobs:
        if job["spec"] is None or job["rule"].startswith(("processing_batch_", "processing_ingest_")):
            continue
        for f in _files(job["spec"].get("input")) + _files(job["spec"].get("params")):
            for pattern, summary in patterns.items():
                m = re.search(pattern, f)
                if m and m.group(1) in runs:
                    assert f in job["input"] or summary(m.group(1)) in job["input"], (job["rule"], f)
                    checked.add(job["rule"])
    assert {"processing_figures_steady", "processing_figures_stall", "processing_figures_spectra"} <= checked
    assert {"processing_transfer", "sysid_paramid", "processing_recovery", "processing_data_quality"} <= checked
