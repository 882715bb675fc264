"""CPU time of the simulator's closed loop (slice S3 of issue 11): ``analysis.rig.runs.loop.closed_loop`` against
the loop written out with whole products (``tests/rig/test_S3_closed_loop.py``'s reference, the simulator's loop
before S3), warm (imports and the model at the point paid once), the same inputs, the results compared bit for bit.

Run::

    .venv/bin/python benchmarks/bench_S3_closed_loop.py [--controller DF] [--seconds 14.1] [--repeat 3]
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


def main(argv=None) -> None:
    """Time both loops ``--repeat`` times, alternating, and print their CPU seconds.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", default="DF", help="DF, HF, HFC, DF-8, HF-8 or LQG")
    ap.add_argument("--seconds", type=float, default=14.1, help="simulated seconds (a ci forced run: 14.1)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    import numpy as np

    sys.path.insert(0, str(REPO / "tests" / "rig"))
    import test_S3_closed_loop as ref

    from analysis.config import load_config
    from analysis.rig.campaign import make_simulator
    from analysis.rig.runs.loop import closed_loop

    sim = make_simulator(load_config(REPO / "config/config.yaml"), "bench", REPO)
    row = ref._row(args.controller)
    lin = sim.operating_point(row)[1]
    inputs = ref._inputs(sim, 2.0, n_ctrl=int(round(args.seconds * sim.daq_rate)))
    for _ in range(args.repeat):
        t = time.process_time()
        old = ref._per_step_loop(sim, lin, *inputs, np.random.default_rng(7), row)
        t_old = time.process_time() - t
        t = time.process_time()
        new = closed_loop(sim, lin, *inputs, np.random.default_rng(7), row)
        t_new = time.process_time() - t
        same = all(np.array_equal(a, b) for a, b in zip(old[:3], new[:3]))
        print(f"whole products {t_old:.3f} s CPU, closed_loop {t_new:.3f} s CPU, bit for bit: {same}", flush=True)


if __name__ == "__main__":
    main()
