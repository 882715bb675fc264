"""Helpers of the workflow tests: a scratch copy of the checkout, running snakemake in it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
from checkout_copy import copy_checkout  # noqa: E402  (the one copy of a checkout, re-exported)

SNAKEMAKE = Path(sys.executable).with_name("snakemake")

__all__ = ["ROOT", "SNAKEMAKE", "copy_checkout", "run_snakemake", "dry_run_jobs"]


def run_snakemake(work: Path, *args: str, timeout: float = 1500) -> subprocess.CompletedProcess:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PATH"] = f"{SNAKEMAKE.parent}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run([str(SNAKEMAKE), *args], cwd=work, env=env, capture_output=True, text=True, timeout=timeout)


def dry_run_jobs(work: Path, *args: str) -> dict[str, int]:
    """Jobs per rule that ``snakemake -n`` would run in ``work`` (without the total and the target rule ``all``)."""
    import re

    dry = run_snakemake(work, "-n", "-j2", "--quiet", "rules", *args)
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = {rule: int(n) for rule, n in re.findall(r"^(\w+)\s+(\d+)$", dry.stdout + dry.stderr, flags=re.M)}
    jobs.pop("total", None)
    jobs.pop("all", None)  # the target rule, not a job that computes anything
    return jobs
