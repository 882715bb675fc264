"""Convergence of the model with the number of harmonics (thesis §3.3.3).

The thesis's rule of thumb is about ``8 n`` steady and ``4 n`` perturbation harmonics for ``n`` modes. This
module measures it: dominant eigenvalues at a fixed operating point and the stall point for a ladder of
harmonic counts, with differences against the finest count.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import linearize
from analysis.model.stall import stall_point
from analysis.model.steady import solve_steady_state

__all__ = ["DEFAULT_LADDER", "harmonic_convergence"]

DEFAULT_LADDER = ((8, 4), (12, 6), (16, 8), (24, 12), (32, 16), (48, 24))


def harmonic_convergence(
    compressor: Compressor,
    distortion: Distortion,
    mean_flow: float,
    *,
    ladder=DEFAULT_LADDER,
    model: str = "xhg",
    n_modes: int = 4,
    with_stall_point: bool = True,
) -> pd.DataFrame:
    """Dominant eigenvalues (modes 0..n_modes-1) at ``mean_flow`` and the stall point per harmonic count.

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    mean_flow : float
        Mean flow coefficient ``Phi`` at which the eigenvalues are compared.
    ladder : sequence of (n_steady, n_perturbation)
        Harmonic counts, coarsest first; the last is the reference.
    model : {"xhg", "basic"}
        Extended or basic Hynes–Greitzer model.
    n_modes : int
        Modes compared, numbered 0..n_modes-1 by harmonic content (§3.6); each ``n_perturbation`` must be at
        least ``n_modes - 1``.
    with_stall_point : bool
        Also compute the stall point (:func:`stall_point`) per harmonic count (the slow part).

    Returns
    -------
    DataFrame
        One row per ladder entry, columns ``n_steady, n_perturbation, lambda<k>_re, lambda<k>_im`` (rotor
        frequencies; NaN if mode ``k`` lies outside ``|lambda| < 3``), ``max_eig_error`` and, with the stall point,
        ``stall_flow, stall_error``; errors are absolute differences from the last row.

    Raises
    ------
    ValueError
        If an ``n_perturbation`` is below ``n_modes - 1``.
    """
    rows = []
    for ns, npert in ladder:
        if npert < n_modes - 1:
            raise ValueError(f"n_perturbation = {npert} is too few harmonics for {n_modes} modes")
        lin = linearize(solve_steady_state(compressor, distortion, mean_flow, model=model, n_steady=ns), npert)
        modes = {m.number: m.eigenvalue for m in lin.modes(radius=3.0) if m.number >= 0}
        row = {"n_steady": ns, "n_perturbation": npert}
        for k in range(n_modes):
            z = modes.get(k, complex(np.nan, np.nan))
            row[f"lambda{k}_re"], row[f"lambda{k}_im"] = z.real, z.imag
        if with_stall_point:
            row["stall_flow"] = stall_point(
                compressor, distortion, model=model, n_steady=ns, n_perturbation=npert
            ).mean_flow
        rows.append(row)
    df = pd.DataFrame(rows)
    ref = df.iloc[-1]
    eig_cols = [c for c in df.columns if c.startswith("lambda")]
    df["max_eig_error"] = (df[eig_cols] - ref[eig_cols]).abs().max(axis=1)
    if with_stall_point:
        df["stall_error"] = (df["stall_flow"] - ref["stall_flow"]).abs()
    return df
