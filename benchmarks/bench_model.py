"""Benchmarks of the extended Hynes-Greitzer model (issue 2 targets, one core).

* one extended-model operating point, 32 steady / 16 perturbation harmonics: steady solve + state space
  + eigenvalues (target <= 20 ms);
* one stall-point search (target <= 0.3 s).

Run either way::

    .venv/bin/python benchmarks/bench_model.py            # plain script, prints a table
    .venv/bin/python -m pytest benchmarks/bench_model.py --benchmark-enable   # pytest-benchmark
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the targets are stated

import time  # noqa: E402

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion, linearize, solve_steady_state, stall_point  # noqa: E402

COMP = Compressor.mit_three_stage()
D19 = Distortion.square(1.9, 120, 180)


def operating_point(phi=0.48):
    op = solve_steady_state(COMP, D19, phi, model="xhg", n_steady=32)  # cold start
    lin = linearize(op, 16)
    return lin.eigenvalues()


def stall_search():
    return stall_point(COMP, D19, model="xhg", n_steady=32, n_perturbation=16).mean_flow


def test_operating_point(benchmark):
    ev = benchmark(operating_point)
    assert ev.size == 3 * 33 + 1


def test_stall_point(benchmark):
    phi = benchmark(stall_search)
    assert 0.46 < phi < 0.48


def _time(fn, repeat):
    fn()
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return np.median(t), np.min(t)


if __name__ == "__main__":
    med_op, min_op = _time(operating_point, 30)
    med_sp, min_sp = _time(stall_search, 7)
    print("| benchmark | median | best | target |")
    print("|---|---|---|---|")
    print(
        f"| XHG operating point (32/16 harmonics, cold start) | {med_op * 1e3:.1f} ms | {min_op * 1e3:.1f} ms | <= 20 ms |"
    )
    print(f"| XHG stall-point search (1.9 dyn. heads) | {med_sp:.3f} s | {min_sp:.3f} s | <= 0.3 s |")
