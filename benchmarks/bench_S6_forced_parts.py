"""Warm CPU time of the simulator's forced runs, stage by stage (slice S6 of issue 11).

One simulator (``make_simulator``), the first three forced runs of the campaign simulated once to warm the
per-point memo, then every forced run of the sheet simulated with the stages below timed by ``time.process_time``
(nested: a stage's time includes the stages it calls). The files written are the workflow's (into ``--out``).

Run::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_S6_forced_parts.py --out /tmp/S6_out
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the workflow

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def _timed(acc, mod, name, label=None):
    """Replace ``mod.name`` by a wrapper adding its CPU seconds to ``acc[label]``."""
    func, label = getattr(mod, name), label or name

    def wrapper(*args, **kwargs):
        t0 = time.process_time()
        try:
            return func(*args, **kwargs)
        finally:
            acc[label] = acc.get(label, 0.0) + time.process_time() - t0

    setattr(mod, name, wrapper)


def main(argv=None) -> None:
    """Simulate the campaign's forced runs and print the CPU seconds of each stage.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="ci")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    import analysis.rig.dynamics as dynamics
    import analysis.rig.instruments as instruments
    import analysis.rig.runs.dynamic as dynamic
    import analysis.rig.runs.loop as loop
    import analysis.rig.runs.records as records
    import analysis.rig.simulator as simulator
    import analysis.rigdata.formats as formats
    from analysis.rig.campaign import load_config, make_simulator

    sim = make_simulator(load_config(REPO / "config" / "config.yaml"), args.campaign, REPO)
    sheet = formats.read_run_sheet(REPO / "config" / "campaigns" / f"{args.campaign}.tsv")
    rows = [(i, r) for i, r in enumerate(sheet.to_dict("records")) if r["kind"] == "forced"]
    out = Path(args.out)
    for i, r in rows[:3]:
        sim.run(r, out / "raw", out / "truth", run_index=i)
    acc: dict = {}
    for mod, name, label in [
        (simulator, "write_truth", "write_truth (rigdata)"),
        (formats, "write_manifest", "write_manifest (rigdata)"),
        (formats, "write_hotwire_log", "write_hotwire_log (rigdata)"),
        (formats, "write_agv_log", "write_agv_log (rigdata)"),
        (dynamic, "_dynamics", None),
        (dynamic, "_write_records", None),
        (dynamic, "_truth", None),
        (dynamic, "closed_loop", None),
        (dynamic, "process_noise", None),
        (dynamic, "disturbance_terms", None),
        (dynamic, "hotwire_record", None),
        (dynamic, "agv_log", None),
        (dynamics.ModalPlant, "simulate", "ModalPlant.simulate"),
        (instruments.Servo, "run", "Servo.run"),
        (loop, "_step_closed_loop", None),
        (loop, "sampled_loop_eigenvalues", None),
        (loop, "lifted", "lifted (closed loop)"),
        (records, "one_over_f_noise", "hot-wire 1/f noise"),
    ]:
        _timed(acc, mod, name, label)
    t0 = time.process_time()
    for i, r in rows:
        sim.run(r, out / "raw", out / "truth", run_index=i)
    total = time.process_time() - t0
    n_cl = sum(r["controller"] != "none" for _, r in rows)
    print(f"{len(rows)} forced runs ({n_cl} closed loop): {total:.2f} s CPU")
    for label, t in sorted(acc.items(), key=lambda kv: -kv[1]):
        print(f"  {t:7.2f} s  {label}")


if __name__ == "__main__":
    main()
