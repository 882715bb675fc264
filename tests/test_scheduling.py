"""A local run without Snakemake's default rate limiter (analysis.scheduling): one scheduling round per finished job.

The integration test runs a real Snakemake on a toy workflow (16 half-second jobs on 2 cores, then one that gathers
them) with a driver that counts the scheduler's job selections. Each finished job frees a core and starts one
round, so a run needs about one selection per job; the default limiter's re-evaluation timers add rounds that grow
with every finished job while jobs wait for a core (the bound below is what Snakemake itself shows without the fix).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from analysis.scheduling import drop_default_rate_limiter

ROOT = Path(__file__).resolve().parents[1]
N_JOBS = 16

_SNAKEFILE = f"""
import sys
from analysis.scheduling import drop_default_rate_limiter

rule all:
    input: "gathered.txt"

rule wait:
    output: "w/{{i}}.txt"
    shell: "sleep 0.5; echo {{wildcards.i}} > {{output}}"

rule gather:
    input: expand("w/{{i}}.txt", i=range({N_JOBS}))
    output: "gathered.txt"
    shell: "cat {{input}} > {{output}}"

onstart:
    if config.get("drop_limiter"):
        print("dropped:", drop_default_rate_limiter(workflow.scheduler, sys.argv), file=sys.stderr)
"""

# counts JobScheduler.job_selector calls of a real `snakemake` command line (sys.argv[0] named as the command)
_DRIVER = """
import sys
from snakemake.scheduling import job_scheduler
calls = []
select = job_scheduler.JobScheduler.job_selector
job_scheduler.JobScheduler.job_selector = lambda self, jobs: calls.append(1) or select(self, jobs)
sys.argv = ["snakemake", *sys.argv[1:]]
from snakemake.cli import main
try:
    main()
except SystemExit as exc:
    code = exc.code
print("selections", len(calls), file=sys.stderr)
sys.exit(code)
"""


def _selections(work: Path, *args: str) -> tuple[int, str]:
    """(job selections, stderr) of a toy run in ``work``."""
    (work / "Snakefile").write_text(_SNAKEFILE)
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    env.pop("SNAKEMAKE_PROFILE", None)
    run = subprocess.run(
        [sys.executable, "-c", _DRIVER, "-j2", "--quiet", *args],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert (work / "gathered.txt").read_text().split() == [str(i) for i in range(N_JOBS)]
    line = [ln for ln in run.stderr.splitlines() if ln.startswith("selections ")][-1]
    return int(line.split()[1]), run.stderr


def test_without_the_default_limiter_a_run_selects_jobs_once_per_finished_job(tmp_path):
    """16 + 1 jobs: at most one selection per job plus the first; Snakemake's default needs many more."""
    (tmp_path / "fixed").mkdir()
    (tmp_path / "default").mkdir()
    fixed, err = _selections(tmp_path / "fixed", "--config", "drop_limiter=1")
    assert "dropped: True" in err
    assert fixed <= N_JOBS + 2
    default, _ = _selections(tmp_path / "default")
    # the timers' rounds: ~1.5-2.5x the jobs here, ~10x for 40 one-second jobs; the fix is what removes them
    assert default > 1.3 * (N_JOBS + 2)


@pytest.mark.parametrize(
    "argv, limit, dropped",
    [
        (["snakemake", "-j2"], (100, 1.0), True),
        (["/x/.venv/bin/snakemake", "--cores", "2", "all"], (100, 1.0), True),
        (["snakemake", "-j2", "--max-jobs-per-timespan", "100/1s"], (100, 1.0), False),  # asked for: kept
        (["snakemake", "-j2", "--max-jobs-per-second=5"], (5, 1.0), False),
        (["snakemake", "-j2"], (50, 60.0), False),  # not the default (a profile's setting)
        (["snakemake", "-j2", "--profile", "workflow/profiles/slurm"], (100, 1.0), False),  # a cluster's
        (["snakemake", "-n"], (100, 1.0), False),  # no local jobs
    ],
)
def test_only_a_local_run_with_the_default_limit_loses_its_limiter(argv, limit, dropped):
    limiter = SimpleNamespace(max_jobs=limit[0], timespan=limit[1])
    scheduler = SimpleNamespace(job_rate_limiter=limiter)
    assert drop_default_rate_limiter(scheduler, argv, environ={}) is dropped
    assert scheduler.job_rate_limiter is (None if dropped else limiter)


def test_a_scheduler_without_a_limiter_is_left_alone():
    """A Snakemake that keeps no ``job_rate_limiter`` (another version, a dry run's scheduler) is not changed."""
    scheduler = SimpleNamespace()
    assert drop_default_rate_limiter(scheduler, ["snakemake", "-j2"], environ={}) is False
    assert not hasattr(scheduler, "job_rate_limiter")
    assert drop_default_rate_limiter(None, ["snakemake", "-j2"], environ={}) is False
