"""Recorded campaigns through the whole workflow, never touched (issue 9).

In the session's scratch checkout (after the ``ci`` workflow, whose model-stage products are reused):

* the committed worked example ``data/raw/sample`` (a recorded campaign: no truth, no simulator-only columns) is
  processed end to end by ``snakemake -j2``; every raw file's SHA-256 is the same after the run, after a second run
  with a changed run sheet (a run withdrawn, as a lab would) and a changed config, and no file appears in it;
* a configuration whose outputs would land inside the recorded campaign is refused before any job runs;
* a campaign written with h5py directly from ``docs/raw-formats.md`` (``tests/recorded/docwriter.py``, not the
  simulator's writers) is processed end to end and its known transfer function is recovered.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from scratch import ROOT, dry_run_jobs, run_snakemake

SAMPLE = "data/raw/sample"


def _digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _recorded(path: str) -> str:
    return f"campaign={{kind: recorded, path: {path}}}"


@pytest.fixture(scope="module")
def sample_runs(ci_run, ci_report_zip):
    """Two workflow runs on the sample with a run-sheet and config change in between; digests around each.

    After the ``ci`` workflow and its report archive (conftest.py): the model-stage products are reused.
    """
    work, _ = ci_run
    camp = work / SAMPLE
    assert (camp / "runs.tsv").is_file(), "the sample campaign is not in the checkout"
    before = _digest(camp)
    first = run_snakemake(work, "-j2", "--config", _recorded(SAMPLE))
    after_first = _digest(camp)
    index_first = (work / "reports" / "index.html").read_text() if (work / "reports" / "index.html").exists() else ""
    # the lab withdraws one forced run from its sheet (its folder stays), and a setting changes
    sheet = camp / "runs.tsv"
    lines = sheet.read_text().splitlines()
    withdrawn = "forced_d19_p7.0_h1_w1.2000_co"
    sheet.write_text("\n".join(l for l in lines if not l.startswith(withdrawn + "\t")) + "\n")
    edited = _digest(camp)
    # a setting changes too (a config file beside the default one, outside the campaign; --config would pass
    # nested numbers as strings)
    (work / "extra_config.yaml").write_text("sysid:\n  fit:\n    pole_tolerance: 0.03\n")
    second = run_snakemake(
        work, "-j2", "--configfile", "config/config.yaml", "extra_config.yaml", "--config", _recorded(SAMPLE)
    )
    after_second = _digest(camp)
    return dict(
        work=work,
        before=before,
        first=first,
        after_first=after_first,
        index_first=index_first,
        edited=edited,
        second=second,
        after_second=after_second,
        withdrawn=withdrawn,
    )


def test_sample_processes_end_to_end(sample_runs):
    r = sample_runs
    assert r["first"].returncode == 0, r["first"].stderr[-4000:]
    page = r["index_first"]
    assert "(missing)" not in page
    assert "Campaign <b>sample</b> (recorded" in page
    # ground truth does not exist for a recorded campaign: the recovery report is not applicable, not missing
    assert "not applicable to a recorded campaign" in page
    for ident in ("fig_2_5", "fig_4_12", "fig_4_15", "fig_4_18", "table_4_1_experiment", "data_quality"):
        assert f">{ident}<" in page


def test_sample_raw_files_never_change(sample_runs):
    r = sample_runs
    assert r["after_first"] == r["before"], "a rule wrote into the recorded campaign"
    assert r["second"].returncode == 0, r["second"].stderr[-4000:]
    assert r["after_second"] == r["edited"], "a rule wrote into the recorded campaign"
    assert len(r["before"]) > 40  # every run folder's files were hashed (11 runs, 2.2 MB)


def test_changed_sheet_is_followed(sample_runs):
    """The withdrawn run leaves the products; the data-quality table lists exactly the sheet's runs."""
    r = sample_runs
    import pandas as pd

    dq = pd.read_csv(r["work"] / "reports" / "tables" / "data_quality.csv")
    sheet = [l.split("\t")[0] for l in (r["work"] / SAMPLE / "runs.tsv").read_text().splitlines()[2:]]
    assert sorted(dq["run_id"]) == sorted(sheet) and r["withdrawn"] not in set(dq["run_id"])
    frd = np.load(r["work"] / "data" / "processed" / "sample" / "frd" / "d19_stall+7.0pct_none.npz")
    assert r["withdrawn"] not in str(frd["metadata"])


def test_touching_one_raw_file_reruns_only_its_batch(sample_runs):
    """Issue 11 on a recorded campaign: every file of a run folder is an input of its batch; changing one forced
    run's hot-wire log (in the scratch copy) re-runs that batch and what depends on it (<= 10 jobs), nothing else."""
    from analysis.jobs import rule_name
    from analysis.processing.campaign import plan_batches
    from analysis.rigdata.formats import read_run_sheet

    r = sample_runs
    work = r["work"]
    assert r["second"].returncode == 0
    args = ("--configfile", "config/config.yaml", "extra_config.yaml", "--config", _recorded(SAMPLE))
    run = "forced_d19_p7.0_h1_w0.4000"
    (batch,) = [b for b, runs in plan_batches(read_run_sheet(work / SAMPLE / "runs.tsv")).items() if run in runs]
    log = work / SAMPLE / run / "hotwire.h5"
    # a change of content (a lab re-exports the log): Snakemake 9 keeps inputs' checksums (files up to 1 MB) and
    # does not re-run a job whose input was only touched; the bytes are put back after the dry run
    original = log.read_bytes()
    log.write_bytes(original + b"\0")
    try:
        jobs = dry_run_jobs(work, *args)
    finally:
        log.write_bytes(original)
    assert sum(jobs.values()) <= 10, jobs
    batch_rule = rule_name("processing_batch", batch)
    assert [j for j in jobs if j.startswith(("processing_batch_", "processing_ingest_"))] == [batch_rule], jobs
    assert not [j for j in jobs if j.startswith("model_")], jobs


@pytest.mark.parametrize(
    "override",
    [
        "processing={interim_dir: data/raw/sample/interim}",
        "reports_dir=data/raw/sample",
    ],
)
def test_outputs_inside_a_recorded_campaign_are_refused(scratch_checkout, override):
    work = scratch_checkout
    before = _digest(work / SAMPLE)
    proc = run_snakemake(work, "-n", "-j2", "--config", _recorded(SAMPLE), override, timeout=300)
    assert proc.returncode != 0
    assert "would be written inside the recorded campaign data/raw/sample" in proc.stdout + proc.stderr
    assert _digest(work / SAMPLE) == before


def _docwriter():
    path = ROOT / "tests" / "recorded" / "docwriter.py"
    if not path.exists():
        pytest.skip("tests/recorded/docwriter.py not present")
    spec = importlib.util.spec_from_file_location("docwriter", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def h5py_campaign(scratch_checkout, sample_runs):
    """A recorded campaign written with h5py from the format document, processed by the workflow."""
    dw = _docwriter()
    work = scratch_checkout
    camp = work / "data" / "raw" / "lab_h5py"
    truth = dw.write_campaign(camp, dw.standard_spec(11))
    before = _digest(camp)
    proc = run_snakemake(work, "-j2", "--config", _recorded("data/raw/lab_h5py"))
    return dict(work=work, camp=camp, truth=truth, before=before, proc=proc, after=_digest(camp))


def test_h5py_written_campaign_processes_end_to_end(h5py_campaign):
    r = h5py_campaign
    assert r["proc"].returncode == 0, r["proc"].stderr[-4000:]
    assert r["after"] == r["before"], "a rule wrote into the recorded campaign"
    page = (r["work"] / "reports" / "index.html").read_text()
    assert "Campaign <b>lab_h5py</b> (recorded" in page and "(missing)" not in page


def test_h5py_written_campaign_recovers_its_transfer_function(h5py_campaign):
    """g11 of every forced run against the writer's known K/(i w - lam): within 3 reported STDs."""
    r = h5py_campaign
    frds = sorted((r["work"] / "data" / "processed" / "lab_h5py" / "frd").glob("*.npz"))
    assert len(frds) == 1, frds
    with np.load(frds[0], allow_pickle=False) as d:
        freq, g, sd = d["frequency"], d["response"][1, 1], d["std"][1, 1]
    runs = {k: v for k, v in r["truth"]["runs"].items() if v.get("g11") is not None}
    z = []
    for run in runs.values():
        k = int(np.argmin(np.abs(freq - run["frequency"])))
        assert abs(freq[k] - run["frequency"]) < 1e-3 * abs(run["frequency"]), (freq, run["frequency"])
        z.append(abs(g[k] - run["g11"]) / sd[k])
    print("z =", np.round(z, 2), json.dumps({"points": len(z)}))
    assert len(z) == len(runs) >= 3 and max(z) < 3.0, z
