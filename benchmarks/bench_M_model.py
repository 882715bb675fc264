"""Warm per-point CPU cost of the model stage's building blocks (slice M of issue 11, workflow throughput).

Plain script: ``.venv/bin/python benchmarks/bench_M_model.py [--repeat N]``. Each line is the CPU time
(``time.process_time``, imports and first calls paid before timing) of one operation of the XHG model with the
thesis numerics (32 steady / 16 perturbation harmonics, 1.9 dynamic heads over 120 degrees, phi = 0.5): the steady
solve from the uniform guess and warm-started from a neighbouring point (what a sweep does), the state space,
the eigenmodes, the zeros of g_11, the transfer functions on 400 frequencies, and one stall-point search.
Run with ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`` (the workflow's jobs are single-threaded).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from analysis.model import Compressor, Distortion, ModelSettings, linearize, solve_steady_state

COMPRESSOR = Path(__file__).resolve().parents[1] / "config" / "compressors" / "mit_three_stage.yaml"


def cpu_ms(fn, repeat: int) -> float:
    """Mean CPU time of ``fn()`` in milliseconds, after one untimed call.

    Parameters
    ----------
    fn : callable
        The operation, no arguments.
    repeat : int
        Timed calls.

    Returns
    -------
    float
        CPU milliseconds per call.
    """
    fn()
    t0 = time.process_time()
    for _ in range(repeat):
        fn()
    return (time.process_time() - t0) / repeat * 1e3


def main(repeat: int = 10) -> dict[str, float]:
    """Time the model's per-point operations and print one line each.

    Parameters
    ----------
    repeat : int
        Timed calls per operation (the stall point: ``max(1, repeat // 5)``).

    Returns
    -------
    dict of str to float
        CPU milliseconds per call, by operation.
    """
    comp = Compressor.from_yaml(COMPRESSOR)
    dist = Distortion.square(1.9, 120.0, 180.0)
    settings = ModelSettings()
    op = solve_steady_state(comp, dist, 0.5)
    neighbour = solve_steady_state(comp, dist, 0.505)
    lin = linearize(op, 16)

    def modes():
        lin._eig = None
        return lin.modes()

    omega = np.linspace(-3.0, 3.0, 400)
    ops = {
        "steady (cold start)": lambda: solve_steady_state(comp, dist, 0.5),
        "steady (warm start, dphi = 0.005)": lambda: solve_steady_state(comp, dist, 0.5, initial=neighbour),
        "linearize (100 states)": lambda: linearize(op, 16),
        "modes (eig + numbering)": modes,
        "zeros of g_11": lambda: lin.zeros(1),
        "transfer functions 4x4, 400 frequencies": lambda: lin.transfer_function(omega),
    }
    out = {name: cpu_ms(fn, repeat) for name, fn in ops.items()}
    out["stall point search (d19)"] = cpu_ms(lambda: settings.stall_point(comp, dist), max(1, repeat // 5))
    for name, ms in out.items():
        print(f"{name:45s} {ms:9.2f} ms")
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=10, help="timed calls per operation")
    main(parser.parse_args().repeat)
