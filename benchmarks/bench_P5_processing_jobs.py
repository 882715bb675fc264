"""Warm CPU time of the processing stage's jobs, with the job server's imports paid before the clock starts.

Run inside a workflow folder (a scratch copy of a complete ``ci`` run, since the jobs write their products) with a
file of job command lines, one a line, as ``snakemake -n -p`` prints them after ``python -m analysis.jobs``::

    python benchmarks/bench_P5_processing_jobs.py cmds.txt [filter] [--repeat N]

Each job runs in a fresh interpreter that first does what :mod:`bench_F4_jobs` does (the step's modules, the figure
stack, one small figure drawn and saved as PNG and SVG) and then imports what :func:`analysis.jobserver._preload`
imports (every module of the package, as the warm job server has); then the step runs through
:func:`analysis.jobs.run` and ``time.process_time`` (user + sys) is printed. ``--repeat N`` runs each job N times
(fresh interpreters) and prints the minimum and every time. The code measured is the working folder's ``analysis``
package, or that of the folder ``$P5_CODE`` names (to compare two commits on the same products).

Reference (ci, 2-core machine shared with other work, ±10 %): see the commit messages of the P5 slice.
"""

import json
import os
import shlex
import subprocess
import sys

#: the code measured: ``$P5_CODE`` (a folder holding ``analysis/``, e.g. another commit's), else the working folder's
sys.path.insert(0, os.environ.get("P5_CODE") or os.getcwd())
sys.path.insert(1, os.path.dirname(os.path.abspath(__file__)))

import bench_F4_jobs as F4  # noqa: E402

_figure_warm_up = F4.warm_up


def warm_up(target: str) -> None:
    """:func:`bench_F4_jobs.warm_up`, then every module the warm job server imports.

    Parameters
    ----------
    target : str
        ``analysis.<module>:<function>``.
    """
    import analysis.jobserver as server

    _figure_warm_up(target)
    server._preload()


F4.warm_up = warm_up


def main(argv: list) -> None:
    """Run each job of the command file (optionally those containing ``filter``) in its own interpreter.

    Parameters
    ----------
    argv : list of str
        The command file, optionally a filter string and ``--repeat N``.
    """
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("cmd_file")
    ap.add_argument("filter", nargs="?", default="")
    ap.add_argument("--repeat", type=int, default=1)
    opts = ap.parse_args(argv)
    repeat = opts.repeat
    cmds = [c for c in (line.strip() for line in open(opts.cmd_file)) if c and opts.filter in c]
    total = 0.0
    for cmd in cmds:
        words = shlex.split(cmd)
        log_file = words[3] if len(words) > 3 and words[2] == "--log" else ""
        args = [sys.executable, __file__, "--one", words[0], words[1], log_file, ""]
        cpus = []
        for _ in range(repeat):
            out = subprocess.run(args, capture_output=True, text=True)
            if out.returncode:
                sys.stdout.write(out.stderr[-3000:])
                raise SystemExit(f"job failed: {cmd[:200]}")
            cpus.append(json.loads(out.stdout.strip().splitlines()[-1])["cpu_s"])
        total += min(cpus)
        every = " ".join(f"{c:.2f}" for c in cpus)
        print(f"{min(cpus):7.2f} s  {words[0].partition(':')[2]:30s} {words[1][:48]:48s} [{every}]", flush=True)
    print(f"{total:7.2f} s  total of {len(cmds)} jobs")


if __name__ == "__main__":
    if sys.argv[1] == "--one":
        F4.one(sys.argv[2], sys.argv[3], sys.argv[4] or None, sys.argv[5] or None)
    else:
        main(sys.argv[1:])
