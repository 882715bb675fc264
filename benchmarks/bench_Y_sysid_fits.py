"""CPU cost of the sysid stage's fits as the workflow runs them (thesis App. D.3: order selection over 1..12).

Run: ``.venv/bin/python benchmarks/bench_Y_sysid_fits.py [FRD.npz ...]`` (a plain script; about a minute).

Without arguments it times two synthetic cases built from :func:`analysis.sysid.synthetic.random_system` with 1 %
noise (``std = 0.01 |g| + 1e-4 max |g|``, as ``sysid.synthetic``): ``diagonal`` - the four order-selected SISO
fits of a ``sysid_fit`` job (g_00 of a real system, complex-harmonic g_11..g_33; 60 frequencies per sign), and
``common denominator`` - the order-selected MIMO fit of a ``sysid_fit_opset`` job (4 x 4 channels, 8 frequencies
per sign). With FRD files (``data/sysid/synthetic/*.npz`` or ``data/processed/<campaign>/frd/*.npz``) it times
:func:`analysis.sysid.campaign.fit_diagonal` on each, and :func:`analysis.sysid.campaign.fit_common_denominator`
on those with harmonic 1 among several channels.

Times are CPU seconds of this process (``time.process_time``: the machine may be shared), best of ``REPEAT``
runs (imports paid before). One BLAS thread, as in the workflow.
"""

# ruff: noqa: E402  (the BLAS thread count is set before numpy is imported)
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import sys
import time
import warnings

import numpy as np

from analysis.rigdata.frd import FRD, read_frd
from analysis.sysid.campaign import fit_common_denominator, fit_diagonal
from analysis.sysid.synthetic import random_system

REPEAT = 2
ORDERS = range(1, 13)


def noisy(model, w, rng):
    """Response of ``model`` at ``w`` with the synthetic noise of ``sysid.synthetic``, and its std."""
    g = model.frequency_response(w)
    sd = 0.01 * np.abs(g) + 1e-4 * np.abs(g).max()
    noise = sd * (rng.standard_normal(g.shape) + 1j * rng.standard_normal(g.shape)) / np.sqrt(2)
    return g + noise, sd


def diagonal_case(rng):
    """Four diagonal channels of 60 frequencies per sign: three complex systems and one real one (g_00)."""
    w = np.geomspace(0.05, 3.0, 60)
    omega = np.concatenate([-w[::-1], w])
    G = np.full((4, 4, omega.size), np.nan + 0j)
    S = np.full(G.shape, np.nan)
    for k in range(4):  # g_00 of a real system (noisy at both signs, as model_frd's), then complex ones
        m = (
            random_system(rng, 4, real=True, decades=1.5, f_min=0.05)
            if k == 0
            else random_system(rng, 6, decades=1.5, f_min=0.05)
        )
        g, sd = noisy(m, omega, rng)
        G[k, k], S[k, k] = g[0, 0], sd[0, 0]
    return FRD(omega, G, S, {"harmonics": [0, 1, 2, 3]})


def mimo_case(rng):
    """A 4 x 4 common-denominator system measured at 8 frequencies per sign (a forced-response set)."""
    w = np.array([0.2, 0.35, 0.4, 0.45, 0.6, 0.8, 1.2, 1.5])
    omega = np.concatenate([-w[::-1], w])
    m = random_system(rng, 6, 4, 4, decades=1.0, f_min=0.2)
    g, sd = noisy(m, omega, rng)
    return FRD(omega, g, sd, {"harmonics": [0, 1, 2, 3], "controller": "none"})


def best_cpu(fn):
    """Best CPU seconds of ``REPEAT`` calls of ``fn`` (the imports are paid before; the first case warms up)."""
    out = []
    for _ in range(REPEAT):
        t = time.process_time()
        fn()
        out.append(time.process_time() - t)
    return min(out)


def main(paths):
    rng = np.random.default_rng(1996)
    cases = []
    if paths:
        for p in paths:
            frd = read_frd(p)
            cases.append((f"diagonal {p}", lambda f=frd: fit_diagonal(f, ORDERS)))
            harm = frd.metadata.get("harmonics", [])
            if 1 in harm and len(harm) > 1:
                k1 = harm.index(1)
                cases.append(
                    (f"common denominator {p}", lambda f=frd: fit_common_denominator(f, ORDERS, input_index=k1))
                )
    else:
        frd = diagonal_case(rng)
        cases.append(("diagonal (sysid_fit)", lambda: fit_diagonal(frd, ORDERS)))
        mimo = mimo_case(rng)
        cases.append(("common denominator 4x4 (sysid_fit_opset)", lambda: fit_common_denominator(mimo, ORDERS)))
    print("| case | CPU s (best of %d) |\n|---|---|" % REPEAT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, fn in cases:
            print(f"| {name} | {best_cpu(fn):.2f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
