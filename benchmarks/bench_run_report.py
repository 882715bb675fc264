"""Benchmark of the per-run HTML report (issue 11): warm CPU seconds of ``write_run_report`` per run kind.

Reads the products of a finished ``ci`` workflow folder (default: this checkout; any folder with
``data/interim/ci``, ``data/processed/ci/{runs,spectra}`` and ``data/processed/ci/calibration.json``) and writes
each chosen run's page into a scratch folder (``reports/runs/<run_id>/report.html`` below it), after one warm-up
call per run (imports, font cache). Prints CPU seconds per page (``time.process_time``) and the page size.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_run_report.py [root] [--runs f001,s001,...]
[--repeat 3] [--out DIR] [--profile FILE]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_inputs(root: Path, run_id: str, campaign: str = "ci") -> dict:
    """The inputs of ``write_run_report`` for one run of a finished workflow folder.

    Parameters
    ----------
    root : Path
        The workflow folder.
    run_id : str
        The run.
    campaign : str
        Campaign name (the folder below ``data/interim`` and ``data/processed``).

    Returns
    -------
    dict
        ``interim``, ``calibration`` and, where they exist, ``processed`` and ``spectrum`` (paths as str).
    """
    out = root / "data" / "processed" / campaign
    inputs = {
        "interim": str(root / "data" / "interim" / campaign / f"{run_id}.h5"),
        "calibration": str(out / "calibration.json"),
    }
    for key, path in (("processed", out / "runs" / f"{run_id}.h5"), ("spectrum", out / "spectra" / f"{run_id}.npz")):
        if path.exists():
            inputs[key] = str(path)
    return inputs


def main(argv=None) -> None:
    """Write each chosen run's page once to warm up, then ``--repeat`` times timed; print CPU s and KiB per page.

    Parameters
    ----------
    argv : sequence of str or None
        The options of the module docstring (None: the command line).
    """
    from analysis.config import validate_config
    from analysis.processing.run_report import write_run_report
    from analysis.rig.campaign import load_config

    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name, default in (("--runs", ""), ("--out", ""), ("--profile", "")):
        options.add_argument(name, default=default)
    options.add_argument("--repeat", type=int, default=3)
    options.add_argument("root", nargs="?", default=str(REPO))
    args = options.parse_args(argv)
    root = Path(args.root)
    proc = validate_config(load_config(REPO / "config" / "config.yaml"))["processing"]
    runs = [r for r in args.runs.split(",") if r] or sorted(
        p.stem for p in (root / "data" / "interim" / "ci").glob("*.h5") if not p.stem.startswith("cal")
    )
    out = Path(args.out or tempfile.mkdtemp(prefix="bench_run_report_"))
    profiler = None
    if args.profile:
        import cProfile

        profiler = cProfile.Profile(time.process_time)
    for run_id in runs:
        inputs = run_inputs(root, run_id)
        page = out / "reports" / "runs" / run_id / "report.html"
        page.parent.mkdir(parents=True, exist_ok=True)
        write_run_report(inputs, page, proc)  # warm-up
        if profiler:
            profiler.enable()
        t0 = time.process_time()
        for _ in range(args.repeat):
            write_run_report(inputs, page, proc)
        cpu = (time.process_time() - t0) / args.repeat
        if profiler:
            profiler.disable()
        kinds = "+".join(k for k in ("processed", "spectrum") if k in inputs) or "interim only"
        print(f"{run_id:12s} {kinds:20s} {cpu:7.3f} s CPU/page  {page.stat().st_size / 1024:8.1f} KiB", flush=True)
    if profiler:
        profiler.dump_stats(args.profile)
    print(f"pages in {out}")


if __name__ == "__main__":
    main()
