"""Warm CPU cost of each job of the sysid stage, run in one process from the workflow's own job commands.

Run (inside a work copy of a finished campaign, e.g. a copy of a ``ci`` run):
``python benchmarks/bench_Y4_sysid_jobs.py COMMANDS.txt [--only STEP ...] [--profile DIR] [--repeat N]``.
``COMMANDS.txt`` holds the ``python -m analysis.jobs <module>:<step> <spec> [--log FILE]`` lines that
``snakemake -n -p --forcerun <rules> -- <targets>`` prints (one a line, the ``Shell command:`` prefix removed). Every
module the jobs name is imported first, then each job's step runs as the runner calls it
(:class:`analysis.jobs.Job` of the spec; no log redirection), and its CPU seconds (``time.process_time``: the
machine may be shared) are printed, summed per step at the end. With ``--profile DIR`` each job is also profiled
with pyinstrument (if importable) into ``DIR/<n>_<step>.txt``. The jobs write their products where the workflow
would: compare them with the reference run afterwards. One BLAS thread, as in the workflow.
"""

# ruff: noqa: E402  (the BLAS thread count is set before numpy is imported)
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import importlib
import shlex
import time
from collections import defaultdict
from pathlib import Path

from analysis.jobs import Job, read_spec


def _jobs(path: str) -> list[tuple[str, dict]]:
    """The ``(target, spec)`` of each job command of the file ``path``."""
    jobs = []
    for line in Path(path).read_text().splitlines():
        words = shlex.split(line.replace("Shell command: ", ""))
        if "analysis.jobs" not in words:
            continue
        i = words.index("analysis.jobs")
        target, argument = words[i + 1], words[i + 2]
        spec = read_spec(argument)
        spec["name"] = spec.get("name") or target.partition(":")[2]
        spec["log"] = None
        jobs.append((target, spec))
    return jobs


def _step(target: str):
    """The step function ``module:name``."""
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def main() -> None:
    """Run and time each job of the commands file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commands")
    ap.add_argument("--only", nargs="*", default=None, help="step names to run (default: all)")
    ap.add_argument("--profile", help="folder for one pyinstrument text profile per job")
    a = ap.parse_args()
    jobs = [(t, s) for t, s in _jobs(a.commands) if a.only is None or t.partition(":")[2] in a.only]
    for target, spec in jobs:  # imports paid before the first job
        _step(target)
        for v in spec.get("inject", {}).values():
            _step(v)
    import matplotlib.pyplot  # noqa: F401  (the figure steps import it on first use)

    totals = defaultdict(float)
    for n, (target, spec) in enumerate(jobs):
        step = target.partition(":")[2]
        kwargs = {k: _step(v) for k, v in spec.get("inject", {}).items()}
        prof = None
        if a.profile:
            from pyinstrument import Profiler

            prof = Profiler(interval=0.002)
            prof.start()
        t = time.process_time()
        _step(target)(Job.from_spec(spec), **kwargs)
        dt = time.process_time() - t
        if prof:
            prof.stop()
            Path(a.profile).mkdir(parents=True, exist_ok=True)
            Path(a.profile, f"{n:02d}_{step}.txt").write_text(prof.output_text(unicode=False, color=False))
        totals[step] += dt
        wild = "/".join(str(v) for v in (spec.get("wildcards") or {}).values())
        print(f"{dt:8.2f} s  {step} {wild}", flush=True)
    for step, dt in sorted(totals.items(), key=lambda kv: -kv[1]):
        print(f"{dt:8.2f} s  total {step}")
    print(f"{sum(totals.values()):8.2f} s  total")


if __name__ == "__main__":
    main()
