"""How the thesis's open interpretation choices move the model's headline numbers.

The thesis leaves several modelling choices open (``shared/docs/thesis-errata.md``, "Open choices"). This
module recomputes the Table 4.1 stall points and the §4.2.1 eigenvalues under each alternative so that
the differences from the thesis are reported, not hidden.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.stall import stall_point

__all__ = ["VARIANTS", "interpretation_choices"]

#: name -> (description, keyword overrides of :func:`analysis.model.stall_point`)
VARIANTS = {
    "baseline": (
        "lagged rotor loss in the steady state, dynamic heads at the operating flow, Eq. 3.63 as printed, "
        "32/16 harmonics",
        {},
    ),
    "dynamic_head_ref_0.46": (
        "dynamic heads converted at a fixed phi = 0.46 (Eq. 2.2)",
        {"dynamic_head_reference": 0.46},
    ),
    "keep_tau_perturbation": (
        "keep the perturbation of tau_r(phi) that Eq. 3.63 drops",
        {"keep_tau_perturbation": True},
    ),
    "quasi_steady_losses": (
        "quasi-steady losses in the steady state (l_r = l_rs(phi_s))",
        {"steady_losses": "quasi-steady"},
    ),
    "harmonics_12_6": ("12 steady / 6 perturbation harmonics", {"n_steady": 12, "n_perturbation": 6}),
    "harmonics_48_24": ("48 steady / 24 perturbation harmonics", {"n_steady": 48, "n_perturbation": 24}),
    "basic_model": ("basic Hynes-Greitzer model (no loss lags), modes up to harmonic 3", {"model": "basic"}),
}


def interpretation_choices(
    compressor: Compressor,
    distortions: dict[str, Distortion],
    *,
    base: dict | None = None,
    variants: dict | None = None,
    eigen_key: str = "d19",
) -> pd.DataFrame:
    """Stall points (one column per distortion) and the four dominant eigenvalues at neutral stability.

    Parameters
    ----------
    compressor : Compressor
    distortions : dict name -> Distortion (e.g. ``uniform``, ``d08``, ``d19``)
    base : dict, optional
        Keyword arguments common to all variants (e.g. harmonic counts from the config).
    variants : dict, optional
        Subset of :data:`VARIANTS` (default all).
    eigen_key : str
        Distortion whose neutral-stability eigenvalues are reported (§4.2.1 uses 1.9 dynamic heads).

    Returns
    -------
    DataFrame with columns ``variant, description, stall_<name>..., lambda0..lambda3`` (complex as text);
    a variant whose stall search fails has NaN and the reason in ``note``.
    """
    base = dict(base or {})
    rows = []
    for name, (description, overrides) in (variants or VARIANTS).items():
        kwargs = {**base, **overrides}
        row = {"variant": name, "description": description, "note": ""}
        for key, dist in distortions.items():
            try:
                sp = stall_point(compressor, dist, **kwargs)
                row[f"stall_{key}"] = sp.mean_flow
                if key == eigen_key:
                    modes = {m.number: m.eigenvalue for m in sp.linear_model.modes(radius=2.0) if m.number >= 0}
                    for k in range(4):
                        z = modes.get(k)
                        row[f"lambda{k}"] = "" if z is None else f"{z.real:+.3f}{z.imag:+.3f}i"
            except ValueError as exc:
                row[f"stall_{key}"] = np.nan
                row["note"] = (row["note"] + f" {key}: {exc}").strip()
        rows.append(row)
    cols = (
        ["variant"] + [f"stall_{k}" for k in distortions] + [f"lambda{k}" for k in range(4)] + ["description", "note"]
    )
    df = pd.DataFrame(rows)
    for c in cols:
        if c not in df:
            df[c] = ""
    return df[cols]
