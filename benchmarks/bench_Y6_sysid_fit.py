"""Warm CPU cost of the science of one ci ``sysid_fit`` job (order-selected fits of the 4 diagonal g_jj of one FRD).

Run: ``python benchmarks/bench_Y6_sysid_fit.py FRD.npz [--repeat N] [--orders LO HI]`` (e.g. a copy of a ci run's
``data/sysid/synthetic/d19_0.500.npz``). The fits run once to warm up, then ``--repeat`` times; the minimum and the
median CPU seconds (``time.process_time``: the machine may be shared) are printed. Put another tree first on
``PYTHONPATH`` to time its code on the same data. One BLAS thread, as in the workflow.
"""

# ruff: noqa: E402  (the BLAS thread count is set before numpy is imported)
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import statistics
import time

from analysis.rigdata.frd import read_frd
from analysis.sysid.campaign import fit_diagonal


def main() -> None:
    """Time :func:`analysis.sysid.campaign.fit_diagonal` on the FRD file of the command line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frd")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--orders", type=int, nargs=2, default=(1, 12))
    a = ap.parse_args()
    frd = read_frd(a.frd)
    orders = range(a.orders[0], a.orders[1] + 1)
    fit_diagonal(frd, orders)
    times = []
    for _ in range(a.repeat):
        t = time.process_time()
        fit_diagonal(frd, orders)
        times.append(time.process_time() - t)
    print(f"min {min(times):.3f} s  median {statistics.median(times):.3f} s  ({a.repeat} runs)")


if __name__ == "__main__":
    main()
