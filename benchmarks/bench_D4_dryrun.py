"""Time `snakemake -n` (plain and `--quiet rules`) in one or more checkouts, alternating between them.

The machine is shared: each round runs every checkout once, back to back, and the CPU time (user + sys of the
Snakemake process, from ``resource.getrusage``) is reported beside the wall time; compare the medians. A checkout
is a fresh copy (nothing built) or a built tree (a copy whose outputs and ``.snakemake/`` metadata exist).

    .venv/bin/python benchmarks/bench_D4_dryrun.py [--rounds 3] [--quiet] DIR [DIR ...] [-- extra snakemake args]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def dry_run(folder: Path, quiet: bool, extra: list[str]) -> tuple[float, float, int]:
    """One dry run in ``folder``: (wall s, CPU s, bytes printed).

    Parameters
    ----------
    folder : Path
        The checkout (its Snakefile and config/config.yaml).
    quiet : bool
        Add ``--quiet rules`` (no job list, only the table of jobs per rule).
    extra : list of str
        Further Snakemake arguments (e.g. ``--config ...``).

    Returns
    -------
    tuple
        Wall time (s), user + sys CPU time of the Snakemake process (s), characters it printed.
    """
    args = [str(SNAKEMAKE), "-n", *(["--quiet", "rules"] if quiet else []), *extra]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    env["PATH"] = f"{SNAKEMAKE.parent}{os.pathsep}{env.get('PATH', '')}"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(args, cwd=folder, capture_output=True, text=True, env=env, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode:
        raise SystemExit(f"{folder}: snakemake -n failed:\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, len(proc.stdout) + len(proc.stderr)


def main(argv: list[str] | None = None) -> None:
    """Run the rounds and print, per checkout, the median (and min) wall and CPU time.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = argv[argv.index("--") + 1 :] if "--" in argv else []
    argv = argv[: argv.index("--")] if "--" in argv else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--quiet", action="store_true", help="--quiet rules")
    opts = parser.parse_args(argv)
    times: dict[Path, list[tuple[float, float, int]]] = {f: [] for f in opts.folders}
    for _ in range(opts.rounds):
        for folder in opts.folders:
            times[folder].append(dry_run(folder, opts.quiet, extra))
    for folder, runs in times.items():
        walls, cpus = [w for w, _, _ in runs], [c for _, c, _ in runs]
        print(
            f"{folder}: wall median {statistics.median(walls):.2f} s (min {min(walls):.2f}), "
            f"cpu median {statistics.median(cpus):.2f} s (min {min(cpus):.2f}), {runs[-1][2]:,} characters printed"
        )


if __name__ == "__main__":
    main()
