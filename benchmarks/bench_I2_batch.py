"""CPU time of one processing batch job's per-run science (slice I2 of issue 11), the run report page left out.

Runs ``analysis.processing.steps.process_batch`` on the job description of a ``processing_batch_<batch>`` rule
(the JSON argument of its ``python -m analysis.jobs`` command: ``snakemake -n -p --forcerun <rule> -- <target>``
prints it) inside a workflow folder, with ``write_run_report`` replaced by a no-op unless ``--with-report``, and
prints the CPU seconds (``time.process_time``) of each run; the first run (imports, caches) is reported apart.
The files written are the workflow's: compare them with a reference tree afterwards.

Run (inside the workflow folder, e.g. a copy of a ``ci`` run)::

    .venv/bin/python benchmarks/bench_I2_batch.py /tmp/cmd.sh [--code DIR] [--profile FILE] [--with-report]

where ``/tmp/cmd.sh`` holds the batch's shell command (``python -m analysis.jobs <step> '<json>' --log ...``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import json  # noqa: E402
import shlex  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402


def _spec(command_file: str) -> dict:
    """The job description of a batch's ``python -m analysis.jobs`` shell command: inline JSON or ``@<file>``."""
    words = shlex.split(Path(command_file).read_text())
    argument = next(w for w in words if w.startswith(("{", "@")))
    return json.loads(argument) if argument.startswith("{") else json.loads(Path(argument[1:]).read_text())


def main(argv=None) -> None:
    """Run the batch and print the CPU seconds per run.

    Parameters
    ----------
    argv : list of str, optional
        The batch's command file and options (default: this script's command line).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", help="file holding the batch's shell command")
    ap.add_argument("--profile", default=None, help="cProfile output of the runs after the first")
    ap.add_argument("--with-report", action="store_true", help="also draw each run's report page")
    ap.add_argument("--code", default=os.getcwd(), help="folder holding the analysis package (default: here)")
    args = ap.parse_args(argv)
    sys.path.insert(0, args.code)  # that folder's analysis package, not an installed one
    c0 = time.process_time()
    from analysis.jobs import Job
    from analysis.processing import run_report, steps

    spec = _spec(args.command)
    if not args.with_report:
        run_report.write_run_report = lambda *a, **k: None
    job = Job.from_spec(spec)
    runs = list(job.params.runs)
    times = []
    prof = None
    if args.profile:
        import cProfile

        prof = cProfile.Profile()
    orig = steps.process_run

    def timed(entry, *a, **k):
        t = time.process_time()
        if prof is not None and len(times) > 0:
            prof.enable()
        try:
            return orig(entry, *a, **k)
        finally:
            if prof is not None:
                prof.disable()
            times.append(time.process_time() - t)

    steps.process_run = timed
    ingest = steps._ingest

    def timed_ingest(entry, settings):
        t = time.process_time()
        if prof is not None and len(times) > 0:
            prof.enable()
        try:
            return ingest(entry, settings)
        finally:
            if prof is not None:
                prof.disable()
            ingest_times.append(time.process_time() - t)

    ingest_times: list[float] = []
    steps._ingest = timed_ingest
    steps.process_batch(job)
    total = time.process_time() - c0
    both = [a + b for a, b in zip(ingest_times, times)] if ingest_times else times
    warm = both[1:]
    print(f"{job.name}: {len(runs)} runs, total CPU {total:.2f} s (imports and setup included)")
    print(f"  first run {both[0]:.3f} s; warm runs: mean {sum(warm) / max(len(warm), 1):.3f} s")
    if ingest_times:
        wi = ingest_times[1:]
        print(f"  warm ingest mean {sum(wi) / max(len(wi), 1):.3f} s, process mean {sum(times[1:]) / len(wi):.3f} s")
    if prof is not None:
        prof.dump_stats(args.profile)


if __name__ == "__main__":
    main()
