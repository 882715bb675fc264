"""Warm CPU of the model's plant numerics (helper M6): steady solves, linearizations, a stall search.

Run: ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_M6_plant.py``. Prints the CPU time
(``time.process_time``) per call of each part, best of a few repeats, imports and caches paid beforehand.
"""

from __future__ import annotations

import time
from pathlib import Path

import yaml

from analysis.model import Compressor, Distortion, linearize, solve_steady_state
from analysis.model.stall import stall_point
from analysis.model.sweeps import flow_sweep

ROOT = Path(__file__).resolve().parents[1]


def _best(fn, repeats: int = 5) -> float:
    """Best CPU seconds of ``fn()`` over ``repeats`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def main() -> None:
    """Time the steady solves of a flow sweep, their linearizations and one stall search."""
    comp = Compressor.from_dict(yaml.safe_load((ROOT / "config/compressors/mit_three_stage.yaml").read_text()))
    dist = Distortion.square(1.0, 120.0, 180.0)
    flows = [0.60 - 0.01 * k for k in range(15)]

    def sweep():
        ops, last = [], None
        for phi in flows:
            last = solve_steady_state(comp, dist, phi, initial=last)
            ops.append(last)
        return ops

    ops = sweep()
    t_steady = _best(sweep) / len(flows)
    t_lin = _best(lambda: [linearize(op) for op in ops]) / len(ops)
    lins = [linearize(op) for op in ops]
    t_eig = _best(lambda: [lin._decompose() for lin in lins]) / len(lins)
    t_zeros = _best(lambda: [lin.zeros(1) for lin in lins], 2) / len(lins)
    t_stall = _best(lambda: stall_point(comp, dist), 3)
    t_flow_sweep = _best(lambda: flow_sweep(comp, dist, flows), 2) / len(flows)
    print(f"steady solve (warm start) {1e3 * t_steady:7.2f} ms")
    print(f"linearize                 {1e3 * t_lin:7.2f} ms")
    print(f"eig of A                  {1e3 * t_eig:7.2f} ms")
    print(f"zeros of g_11             {1e3 * t_zeros:7.2f} ms")
    print(f"stall search              {1e3 * t_stall:7.1f} ms")
    print(f"flow-sweep point          {1e3 * t_flow_sweep:7.2f} ms")


if __name__ == "__main__":
    main()
