"""Where a processing batch job's CPU goes, per run: inclusive CPU time of its named steps (slice P3 of issue 11).

Runs ``analysis.processing.steps.process_batch`` on the job description of a ``processing_batch_<batch>`` rule (as
``benchmarks/bench_I2_batch.py``: the batch's ``python -m analysis.jobs`` shell command in a file, inline JSON or
``@<spec file>``) inside a workflow folder, with each function of :data:`STEPS` wrapped by a CPU timer
(``time.process_time``, no profiler: h5py's many small calls are not inflated), and prints the milliseconds per run
of each, largest first. Times are inclusive (``ingest.ingest_run`` contains ``formats.validate_run``, ...).

Run (inside the workflow folder)::

    .venv/bin/python benchmarks/bench_P3_batch_stages.py /tmp/cmd.sh [--code DIR] [--no-report]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import importlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

#: ``module:function`` of the steps timed
STEPS = (
    "analysis.processing.ingest:ingest_run",
    "analysis.processing.ingest:write_interim",
    "analysis.processing.ingest:read_interim",
    "analysis.rigdata.formats:validate_run",
    "analysis.processing.ingest:_hotwire_record",
    "analysis.processing.ingest:_align_agv_record",
    "analysis.processing.ingest:align_agv_clock",
    "analysis.processing.ingest:resample_to",
    "analysis.rigdata.plausibility:check_wire_signals",
    "analysis.rigdata.plausibility:check_encoder",
    "analysis.processing.stages:run_process",
    "analysis.processing.pipeline:process_run",
    "analysis.processing.pipeline:write_processed",
    "analysis.processing.pipeline:read_processed",
    "analysis.processing.stages:run_spectra_stage",
    "analysis.processing.run_report:write_run_report",
    "analysis.processing.run_report:_traces_section",
    "analysis.processing.run_report:_psd_section",
    "analysis.processing.run_report:_transfer_section",
    "analysis.processing.pipeline:correlate_forced_run",
    "analysis.report.render:render_page",
)


def _timed(totals: dict, key: str, func):
    def wrapper(*args, **kwargs):
        t = time.process_time()
        try:
            return func(*args, **kwargs)
        finally:
            totals[key][0] += time.process_time() - t
            totals[key][1] += 1

    return wrapper


def _wrap_all(totals: dict) -> None:
    """Replace each step of :data:`STEPS` by its timed wrapper, in its module and where another module imported it."""
    for target in STEPS:
        module_name, name = target.split(":")
        module = importlib.import_module(module_name)
        func = getattr(module, name, None)
        if func is None:
            continue
        key = f"{module_name.rsplit('.', 1)[-1]}.{name}"
        totals[key] = [0.0, 0]
        wrapper = _timed(totals, key, func)
        for other in list(sys.modules.values()):
            if getattr(other, "__name__", "").startswith("analysis") and getattr(other, name, None) is func:
                setattr(other, name, wrapper)


def main(argv=None) -> None:
    """Run the batch with its steps timed and print the CPU milliseconds per run of each.

    Parameters
    ----------
    argv : list of str, optional
        The batch's command file and options (default: this script's command line).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", help="file holding the batch's shell command")
    ap.add_argument("--code", default=os.getcwd(), help="folder holding the analysis package (default: here)")
    ap.add_argument("--no-report", action="store_true", help="leave the run report pages out")
    args = ap.parse_args(argv)
    sys.path.insert(0, args.code)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    c0 = time.process_time()
    from bench_I2_batch import _spec

    from analysis.jobs import Job
    from analysis.processing import run_report, steps

    c1 = time.process_time()
    totals: dict = {}
    _wrap_all(totals)
    if args.no_report:
        run_report.write_run_report = lambda *a, **k: None
    job = Job.from_spec(_spec(args.command))
    n = len(job.params.runs)
    c2 = time.process_time()
    steps.process_batch(job)
    c3 = time.process_time()
    print(
        f"{job.name}: {n} runs; imports {c1 - c0:.2f} s CPU; batch {c3 - c2:.2f} s = {1e3 * (c3 - c2) / n:.1f} ms a run"
    )
    for key, (seconds, calls) in sorted(totals.items(), key=lambda kv: -kv[1][0]):
        if calls:
            print(f"  {key:40s} {1e3 * seconds / n:8.1f} ms a run  ({calls} calls)")


if __name__ == "__main__":
    main()
