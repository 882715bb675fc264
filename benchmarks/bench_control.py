"""Benchmarks of the control package (issue 10 targets, one core).

* one closed-loop stall-point search: DF, 16 wires / 12 vanes, 1.9 dynamic heads, XHG 32/16 harmonics, exact
  sampled-data loop (servos, anti-alias filters, one-sample delay) (target <= 0.5 s);
* one root locus of 51 gains at one operating point (target <= 1 s).

Run either way::

    .venv/bin/python benchmarks/bench_control.py            # plain script, prints a table
    .venv/bin/python -m pytest benchmarks/bench_control.py --benchmark-enable   # pytest-benchmark
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the targets are stated

import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from analysis.config import load_config  # noqa: E402
from analysis.control import root_locus  # noqa: E402
from analysis.control.products import ControlSetup  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
_CFG = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
SETUP = ControlSetup.from_config(_CFG["control"], _CFG["model"], root=REPO)
LIN = SETUP.settings.linear(SETUP.compressor, SETUP.distortion("d19"), 0.468)
GAINS = np.linspace(0.0, 1.0, 51)


def stall_search():
    return SETUP.stall("d19", "DF").mean_flow


def locus():
    return root_locus(LIN, SETUP.structure("upstream_16"), SETUP.controllers["DF"], GAINS)


def test_closed_loop_stall_point(benchmark):
    phi = benchmark(stall_search)
    assert 0.43 < phi < 0.47


def test_root_locus(benchmark):
    lam = benchmark(locus)
    assert lam.shape[0] == 51


def _time(fn, repeat):
    """(median wall, best wall, best CPU) seconds; CPU time is the fairer number on a shared machine."""
    fn()
    t, c = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        t.append(time.perf_counter() - t0)
        c.append(time.process_time() - c0)
    return np.median(t), np.min(t), np.min(c)


if __name__ == "__main__":
    sp = _time(stall_search, 5)
    rl = _time(locus, 5)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("| benchmark | median wall | best wall | best CPU | target |")
    print("|---|---|---|---|---|")
    print(
        f"| closed-loop stall-point search (DF, 1.9 dyn. heads, 32/16) | {sp[0]:.3f} s | {sp[1]:.3f} s | {sp[2]:.3f} s | <= 0.5 s |"
    )
    print(
        f"| root locus, 51 gains (DF, 149-state sampled loop) | {rl[0]:.3f} s | {rl[1]:.3f} s | {rl[2]:.3f} s | <= 1 s |"
    )
