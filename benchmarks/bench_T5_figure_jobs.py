"""Warm CPU time of the figure jobs of a campaign, each job forked from one process that did the imports (as the
job server does), and the hit rates of the shared text caches (:func:`analysis.report.plots.text_cache_stats`).

Run inside a workflow folder (a scratch copy of a complete ``ci`` run with the code to time in ``analysis/``),
with the campaign's job commands as ``snakemake -n -p`` prints them (one ``<module>:<step> <spec> [--log F]`` a
line, ``cmds.txt``) and the steps to time::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_T5_figure_jobs.py cmds.txt 3 \\
        model_products sysid_bases control_products

Each job runs ``repeat`` times, each time in a fresh fork of the warmed process (so no cache of one run helps the
next); the user + sys CPU of the fork (``os.times`` of the child) is printed, with the minimum and median. The
jobs write their products where their specs say: run it in a copy. With ``T5_CACHE_STATS=1`` each run also prints
the hits, misses and entries of the shared text caches. Reference (ci, 2-core machine under load, one BLAS thread,
the least of runs interleaved with the other commit's): model_products 32.4 s at 7a9ee2f, 22.6-27.9 s at 365c31c
(shared caches, memoised passes); sysid_bases 3.55 -> 3.14 s; processing_figures_transfer 14.8 -> 14.2 s.
"""

import os
import shlex
import statistics
import sys
import time

sys.path.insert(0, os.getcwd())


def _job_lines(cmds: str, steps: list[str]) -> list[tuple[str, list[str]]]:
    """The ``(step, argv)`` of each line of ``cmds`` whose step is one of ``steps`` (all when empty)."""
    out = []
    for line in open(cmds):
        argv = shlex.split(line)
        if not argv:
            continue
        step = argv[0].partition(":")[2]
        if not steps or step in steps:
            out.append((step, argv))
    return out


def _fork_cpu(argv: list[str]) -> float:
    """User + sys CPU (s) of one fork that runs ``analysis.jobs.main(argv)``, its output sent to /dev/null."""
    import analysis.jobs as jobs

    before = os.times()
    pid = os.fork()
    if pid == 0:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        status = 1
        try:
            status = jobs.main(argv)
            if os.environ.get("T5_CACHE_STATS"):
                from analysis.report import plots

                os.write(3, f"{argv[0]}: {plots.text_cache_stats()}\n".encode())
        finally:
            os._exit(status)
    _, status = os.waitpid(pid, 0)
    after = os.times()
    if status:
        raise RuntimeError(f"job {argv[0]} failed (status {status})")
    return (after.children_user - before.children_user) + (after.children_system - before.children_system)


def main(cmds: str, repeat: int, steps: list[str]) -> None:
    """Time each selected job ``repeat`` times, each in a fresh fork of this warmed process.

    Parameters
    ----------
    cmds : str
        File of job command lines (``<module>:<step> <spec> [--log FILE]``).
    repeat : int
        Runs per job.
    steps : list of str
        Steps to time (all the file's when empty).
    """
    from analysis import jobserver

    t0 = time.process_time()
    failed = jobserver._preload()
    print(f"imports {time.process_time() - t0:.2f} s (failed: {failed})", flush=True)
    if os.environ.get("T5_CACHE_STATS"):
        os.dup2(2, 3)
    for step, argv in _job_lines(cmds, steps):
        cpu = [_fork_cpu(argv) for _ in range(repeat)]
        runs = " ".join(f"{c:6.2f}" for c in cpu)
        print(f"{step:32s} min {min(cpu):6.2f}  median {statistics.median(cpu):6.2f}  [{runs}]", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
