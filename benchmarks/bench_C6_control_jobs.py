"""Warm CPU of the two control jobs of a campaign (``control_products``, ``control_lqg_products``), run in-process
after the job server's preload (every module imported once, as in a workflow run), in a work tree that holds
their inputs (issue 11, helper C6).

Plain script (one core)::

    cd <work tree with the campaign's data/ and .snakemake/stallscope/specs/>
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python <repo>/benchmarks/bench_C6_control_jobs.py cmds.txt [PATTERN]

``cmds.txt``: the job command lines (``snakemake -n -p``), one per line; the lines naming ``PATTERN``
(default ``analysis.control.steps``) are run in turn, each printing its warm CPU (user + sys of this process).
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import shlex  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402


def main():
    sys.path.insert(0, os.getcwd())
    from analysis import jobs, jobserver

    jobserver._preload()
    pattern = sys.argv[2] if len(sys.argv) > 2 else "analysis.control.steps"
    with open(sys.argv[1]) as fh:
        lines = [ln.strip() for ln in fh if pattern in ln]
    for line in lines:
        argv = shlex.split(line)
        c0 = time.process_time()
        jobs.main(argv)
        print(f"{argv[0].partition(':')[2]:<28s} {time.process_time() - c0:8.2f} s CPU", flush=True)


if __name__ == "__main__":
    main()
