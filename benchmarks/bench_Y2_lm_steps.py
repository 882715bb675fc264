"""CPU cost of one Levenberg-Marquardt iteration of a common-denominator fit: dense route vs channel-block route.

Run: ``.venv/bin/python benchmarks/bench_Y2_lm_steps.py`` (a plain script; a few seconds).

A refinement iteration of :func:`analysis.sysid.refine.levenberg_marquardt` factorises the scaled Jacobian once and
solves the damped least-squares problem once per damping trial (about two per iteration in the thesis campaign's
fits), both after the QR of :func:`~analysis.sysid.kernels.qr_blocks`. Dense route (below ``BLOCK_SOLVE_MIN``
parameters; before, for all): a dense QR of ``[R; sqrt(lam) I]`` per trial. Block route:
:func:`~analysis.sysid.kernels.damped_blocks` once (a batched SVD of the channel blocks of ``R``) and
:func:`~analysis.sysid.kernels.damped_solve` per trial. Sizes: ``m``
channels (16 = the 4 x 4 transfer matrix of a thesis set), order ``n``, ``N`` frequencies (24 = a forced-response
set). Times are CPU seconds of this process (``time.process_time``), best of ``REPEAT``; one BLAS thread.
"""

# ruff: noqa: E402  (the BLAS thread count is set before numpy is imported)
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import time

import numpy as np

from analysis.sysid.kernels import damped_blocks, damped_solve, lstsq, qr_blocks

REPEAT = 5
TRIALS = 2


def block_jacobian(rng, m, n, N):
    """A random Jacobian with the structure of a common-denominator fit (per-channel residue columns, shared poles)."""
    k, ns = 2 * (n + 1), 2 * n
    nt = m * k + ns
    J = np.zeros((2 * N * m, nt))
    parts = []
    for c in range(m):
        rows, cols = np.arange(2 * N * c, 2 * N * (c + 1)), np.arange(c * k, (c + 1) * k)
        J[np.ix_(rows, cols)] = rng.standard_normal((2 * N, k))
        parts.append((rows, cols))
    shared = np.arange(m * k, nt)
    J[:, shared] = rng.standard_normal((J.shape[0], ns))
    return J, rng.standard_normal(J.shape[0]), (shared, parts)


def dense_iteration(J, r, blocks):
    """qr_blocks, then a dense QR of the damped system per trial (the route of small problems)."""
    R, qtr, _ = qr_blocks(np.asfortranarray(J), r, blocks)
    nt = R.shape[1]
    for lam in np.geomspace(1e-6, 1e-6 * 10 ** (TRIALS - 1), TRIALS):
        A = np.zeros((2 * nt, nt), order="F")
        A[:nt] = R
        A[nt + np.arange(nt), np.arange(nt)] = np.sqrt(lam)
        R @ lstsq(A, np.concatenate([-qtr, np.zeros(nt)]))


def block_iteration(J, r, blocks):
    """qr_blocks, damped_blocks once, damped_solve per trial (the route from BLOCK_SOLVE_MIN parameters on)."""
    R, qtr, _ = qr_blocks(np.asfortranarray(J), r, blocks)
    parts = damped_blocks(R, qtr, [c.size for _, c in blocks[1]])
    for lam in np.geomspace(1e-6, 1e-6 * 10 ** (TRIALS - 1), TRIALS):
        R @ damped_solve(parts, lam)


def best_cpu(fn, *args):
    """Best CPU seconds of ``REPEAT`` calls of ``fn(*args)``."""
    out = []
    for _ in range(REPEAT):
        t = time.process_time()
        fn(*args)
        out.append(time.process_time() - t)
    return min(out)


def main():
    """Print a Markdown table of the CPU milliseconds per iteration of both routes."""
    rng = np.random.default_rng(0)
    print(f"| m | n | N | parameters | dense ms | block ms | ratio |  ({TRIALS} damping trials per iteration)")
    print("|---|---|---|---|---|---|---|")
    for m, n, N in [(4, 6, 24), (4, 12, 24), (16, 3, 24), (16, 6, 24), (16, 12, 24), (16, 12, 60)]:
        J, r, blocks = block_jacobian(rng, m, n, N)
        d = best_cpu(dense_iteration, J.copy(), r, blocks)
        b = best_cpu(block_iteration, J.copy(), r, blocks)
        print(f"| {m} | {n} | {N} | {J.shape[1]} | {1e3 * d:.2f} | {1e3 * b:.2f} | {d / b:.1f} |")


if __name__ == "__main__":
    main()
