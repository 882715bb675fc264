"""CPU time of the rig simulator per run of a campaign sheet (slice S of issue 11): warm per-run costs.

One :class:`analysis.rig.simulator.Simulator` (cold start timed apart: imports + ``make_simulator``), then each
selected run of ``config/campaigns/<campaign>.tsv`` simulated into ``--out`` (``raw/`` and ``truth/``), with its
CPU seconds (``time.process_time``). The files written are the workflow's (compare them with a reference tree).

Run::

    .venv/bin/python benchmarks/bench_S_simulate.py --campaign ci --out /tmp/S_out [--kind forced] [RUN_ID ...]
    .venv/bin/python benchmarks/bench_S_simulate.py --campaign ci --out /tmp/S_out --profile /tmp/S.prof RUN_ID
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> None:
    """Simulate the selected runs and print their CPU seconds.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", help="run ids (default: every run of --kind, or all)")
    ap.add_argument("--campaign", default="ci")
    ap.add_argument("--kind", default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--profile", default=None, help="cProfile output of the warm runs")
    args = ap.parse_args(argv)
    t0 = time.process_time()
    from analysis.rig.campaign import load_config, make_simulator
    from analysis.rigdata.formats import read_run_sheet

    cfg = load_config(REPO / "config" / "config.yaml")
    sim = make_simulator(cfg, args.campaign, REPO)
    cold = time.process_time() - t0
    sheet = read_run_sheet(REPO / "config" / "campaigns" / f"{args.campaign}.tsv")
    rows = list(enumerate(sheet.to_dict("records")))
    if args.runs:
        rows = [(i, r) for i, r in rows if r["run_id"] in set(args.runs)]
    elif args.kind:
        rows = [(i, r) for i, r in rows if r["kind"] == args.kind]
    out = Path(args.out)
    print(f"cold start (imports + make_simulator): {cold:.2f} s CPU")
    prof = None
    if args.profile:
        import cProfile

        prof = cProfile.Profile()
    total = 0.0
    for index, row in rows:
        t = time.process_time()
        if prof is not None:
            prof.enable()
        sim.run(row, out / "raw", out / "truth", run_index=index)
        if prof is not None:
            prof.disable()
        dt = time.process_time() - t
        total += dt
        print(f"{row['run_id']:48s} {row['kind']:12s} {row['duration_s']:6.1f} s  {dt:7.3f} s CPU", flush=True)
    print(f"total {len(rows)} runs: {total:.2f} s CPU")
    if prof is not None:
        prof.dump_stats(args.profile)


if __name__ == "__main__":
    main()
