"""CPU time of the per-run processing science (slice I of issue 11): warm seconds per run and step.

Ingests the calibration runs of a simulated campaign's raw folder and fits the calibration (King's law, no
figure), then for each selected forced run: ingest (raw logs -> interim HDF5), calibrate + harmonics (-> processed
HDF5), read it back and sine-correlate it with the anti-alias filter divided out (what ``processing_transfer`` and
the run report do per run). The first forced run is the warm-up (imports, caches) and is reported apart. The files
written are the workflow's (compare them with a reference tree).

Run::

    .venv/bin/python benchmarks/bench_I_processing.py --raw data/simulated/ci/raw --out /tmp/I_out [RUN_ID ...]
    .venv/bin/python benchmarks/bench_I_processing.py --raw ... --out ... --profile /tmp/I.prof
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # this checkout's analysis package, not an installed one


def _settings() -> dict:
    """Config ``processing`` of ``config/config.yaml``, the schema's defaults filled in."""
    from analysis.config import load_yaml
    from analysis.processing.stages import processing_defaults

    proc = dict(load_yaml(REPO / "config" / "config.yaml", what="config")["processing"])
    for key in ("rig", "compressor"):
        proc[key] = str(REPO / proc[key])
    return processing_defaults(proc)


def _forced_run(run: str, raw: Path, out: Path, proc: dict, rig: dict, rigcfg, times: dict) -> None:
    """Ingest, process and correlate one forced run, adding each step's CPU seconds to ``times``."""
    from analysis.processing import pipeline, stages

    def timed(step, func, *args, **kw):
        c0 = time.process_time()
        result = func(*args, **kw)
        times.setdefault(step, []).append(time.process_time() - c0)
        return result

    cal = proc["calibration"]
    timed("ingest", stages.run_ingest, raw / run, out / f"{run}.h5", proc["consistency"], rig=rigcfg,
          plausibility=proc["plausibility"])  # fmt: skip
    timed("calibrate+harmonics", stages.run_process, out / f"{run}.h5", out / "calibration.json",
          out / f"{run}.processed.h5", mean_radius_m=rig["mean_radius_m"], n_max=proc["n_harmonics"],
          hw_cfg=rig["hotwire"], max_out_of_range=cal["max_out_of_range"],
          vane_sector_deg=rig["vane_sector_deg"])  # fmt: skip
    p = timed("read_processed", pipeline.read_processed, out / f"{run}.processed.h5")
    tr = proc["transfer"]
    timed("correlate", pipeline.correlate_forced_run, p, settle_s=tr["settle_s"], mode=tr["mode"],
          anti_alias=tr["anti_alias"] or None)  # fmt: skip


def main(argv=None) -> None:
    """Process the selected runs and print the CPU seconds of each step.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", help="forced run ids (default: every forced run of the raw folder)")
    ap.add_argument("--raw", required=True, help="the campaign's raw folder (runs.tsv and one folder per run)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--profile", default=None, help="cProfile output of the warm runs")
    args = ap.parse_args(argv)
    c0 = time.process_time()
    from analysis.processing import stages
    from analysis.rigdata.description import RigConfig
    from analysis.rigdata.formats import read_run_sheet

    raw, out = Path(args.raw), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    proc = _settings()
    rig, rigcfg = stages.rig_settings(proc), RigConfig.from_yaml(proc["rig"])
    sheet = read_run_sheet(raw / "runs.tsv")
    print(f"imports and settings: {time.process_time() - c0:.3f} s")
    c0 = time.process_time()
    cal_runs = list(sheet.loc[sheet["kind"] == "calibration", "run_id"])
    for run in cal_runs:
        stages.run_ingest(
            raw / run, out / f"{run}.h5", proc["consistency"], rig=rigcfg, plausibility=proc["plausibility"]
        )
    stages.run_calibration([out / f"{r}.h5" for r in cal_runs], out / "calibration.json",
                           pitot_angles_deg=rig["pitot_angles_deg"], hw_cfg=rig["hotwire"],
                           max_rel_error=proc["calibration"]["max_rel_error"])  # fmt: skip
    print(f"calibration runs ({len(cal_runs)}) ingested and fitted: {time.process_time() - c0:.3f} s")
    runs = args.runs or list(sheet.loc[sheet["kind"] == "forced", "run_id"])
    warm_up: dict = {}
    _forced_run(runs[0], raw, out, proc, rig, rigcfg, warm_up)
    print("warm-up run " + runs[0] + ": " + ", ".join(f"{k} {v[0]:.3f} s" for k, v in warm_up.items()))
    prof = None
    if args.profile:
        import cProfile

        prof = cProfile.Profile()
        prof.enable()
    times: dict = {}
    for run in runs[1:]:
        _forced_run(run, raw, out, proc, rig, rigcfg, times)
    if prof is not None:
        prof.disable()
        prof.dump_stats(args.profile)
    print(f"warm, per forced run (mean of {len(runs) - 1}):")
    for step, v in times.items():
        print(f"  {step:22s} {sum(v) / len(v):.4f} s")
    print(f"  {'total':22s} {sum(sum(v) for v in times.values()) / max(len(runs) - 1, 1):.4f} s")


if __name__ == "__main__":
    main()
