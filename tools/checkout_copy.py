"""Copy a checkout's tracked files into a scratch folder: what a clean clone holds, without `.venv`, data or reports.

The one copy behind the workflow tests (``tests/workflow/scratch.py``), the workflow benchmark
(``benchmarks/bench_workflow.py``) and the SLURM test (``tests/cluster/run_local_slurm.sh``)::

    python tools/checkout_copy.py DEST      # copies the checkout this file is in into DEST

Tracked symbolic links stay links (``analysis/resources/``: the packaged schemas, rigs and compressors point into
``workflow/`` and ``config/``); a copy that skipped them would leave a tree whose ``analysis.config`` finds no
schemas. Without git (an unpacked source archive), everything but ``.venv``, ``.git``, ``data``, ``reports``,
``logs`` and ``.snakemake`` is copied.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tracked_files(root: Path = ROOT) -> list[str] | None:
    """Paths of the files git tracks in ``root`` (relative, ``/``-separated), or None without git or a repository."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=True).stdout
    except (subprocess.CalledProcessError, FileNotFoundError):
        return None
    return [f.decode() for f in out.split(b"\0") if f] or None


def copy_checkout(dest: Path, root: Path = ROOT) -> None:
    """Copy the tracked files of ``root`` into ``dest`` (created if missing), links as links, times kept."""
    dest = Path(dest)
    files = tracked_files(root)
    if files is None:
        shutil.copytree(
            root,
            dest,
            symlinks=True,
            dirs_exist_ok=True,
            ignore=shutil.ignore_patterns(".venv", ".git", "data", "reports", "logs", ".snakemake"),
        )
        return
    for name in files:
        src, dst = root / name, dest / name
        if src.is_symlink():
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.symlink_to(os.readlink(src))
        elif src.is_file():  # a tracked file deleted in the working tree is not copied
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tools/checkout_copy.py DEST")
    copy_checkout(Path(sys.argv[1]))
