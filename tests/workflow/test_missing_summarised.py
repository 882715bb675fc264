"""A file that a batch summary covers but Snakemake does not track one by one (an interim, processed, spectrum or
truth file), deleted by hand after its batch ran, makes the batch run again (issue 11: the per-run files are
declared through the batch summaries, ``workflow/rules/common.smk``: ``missing_outputs``, ``with_missing``).

The summaries are written here as the batch jobs write them (``analysis.jobs.write_summary``: ``{"job", "files":
{path: sha256}}``) in a scratch checkout where nothing has run; a forced dry run shows what each job declares and
requests: the batch declares the missing file as an output, and the jobs that read it (through the summary) and the
final target request it, so that Snakemake re-runs the batch — while the files that exist are not named.
"""

import json
import re

from scratch import copy_checkout, run_snakemake

CI = "campaign={kind: simulated, name: ci}"


def _jobs(text: str) -> dict[str, list[dict]]:
    jobs: dict[str, list[dict]] = {}
    current = None
    for line in text.splitlines():
        if m := re.match(r"(?:local)?rule (\w+):$", line):
            current = {"input": [], "output": []}
            jobs.setdefault(m.group(1), []).append(current)
        elif current is not None and (m := re.match(r"    (input|output): (.*)$", line)):
            current[m.group(1)] = m.group(2).split(", ")
    return jobs


def _summary(path, files):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"job": "test", "files": {f: "0" * 64 for f in files}}))


def test_a_deleted_summarised_file_makes_its_batch_run_again(tmp_path):
    copy_checkout(tmp_path)
    gone_truth = "data/simulated/ci/truth/cal_d19_1/truth.h5"
    kept_truth = "data/simulated/ci/truth/cal_d19_2/truth.h5"
    (tmp_path / kept_truth).parent.mkdir(parents=True)
    (tmp_path / kept_truth).write_bytes(b"present")
    manifest = "data/simulated/ci/raw/cal_d19_1/manifest.yaml"  # declared anyway: not named twice
    _summary(tmp_path / "data/simulated/ci/batches/calibration__00.json", [gone_truth, kept_truth, manifest])
    gone_processed = "data/processed/ci/runs/noise_d19_p1.0.h5"
    _summary(tmp_path / "data/processed/ci/batches/noise__00.batch.json", [gone_processed])
    (tmp_path / "data/processed/ci/batches/steady__00.batch.json").write_text("not JSON")  # ignored, no error

    dry = run_snakemake(tmp_path, "-n", "-F", "-j1", "--config", CI, timeout=600)
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = _jobs(dry.stdout + dry.stderr)
    sim = jobs["simulate_batch_calibration__00"][0]
    assert gone_truth in sim["output"] and kept_truth not in sim["output"]
    assert sim["output"].count(manifest) == 1
    assert gone_processed in jobs["processing_batch_noise__00"][0]["output"]
    # requested by the job that reads the truth through the summaries, and by the final target
    assert gone_truth in jobs["processing_recovery"][0]["input"]
    assert {gone_truth, gone_processed} <= set(jobs["all"][0]["input"])
