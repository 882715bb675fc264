"""Helpers of the workflow tests: a scratch copy of the checkout, running snakemake in it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def copy_checkout(dest: Path) -> None:
    """Copy the tracked files (a clean checkout) into ``dest``."""
    try:
        files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout.split(b"\0")
        files = [f.decode() for f in files if f]
    except (subprocess.CalledProcessError, FileNotFoundError):
        files = None
    if not files:
        shutil.copytree(
            ROOT,
            dest,
            dirs_exist_ok=True,
            ignore=shutil.ignore_patterns(".venv", ".git", "data", "reports", "logs", ".snakemake"),
        )
        return
    for f in files:
        src = ROOT / f
        if src.is_symlink():  # tracked links (analysis/resources/: the packaged schemas, rigs, compressors)
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            (dest / f).symlink_to(os.readlink(src))
        elif src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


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
