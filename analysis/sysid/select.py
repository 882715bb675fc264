"""Model-order selection against the data's own noise level (thesis App. D.3, step 3).

For each candidate order the model is fitted on a training subset (every point not held out) and
judged on the held-out validation points. With ``std`` the rule is statistical: the validation
chi^2 per point, ``sum 2|e|^2/std^2 / (2 n_val)``, and the training chi^2 per degree of freedom must be
consistent with 1 (below ``1 + z sqrt(2/dof)``); the smallest such order is chosen, so extra poles that
only fit noise are rejected. If the held-out points reject every order (too few or too sparse
frequencies to be predicted by interpolation), the smallest order whose training chi^2 is consistent
with 1 is chosen, and if none is, the order of minimum validation chi^2 - both with a ``FitWarning``
that says so. Without ``std`` the smallest order whose validation RMS error is within ``rel_tol`` of
the best one is chosen. The chosen order is then refitted on all data.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from analysis.sysid import _validate as V
from analysis.sysid.fit import FitResult, FitWarning, fit_frd, n_parameters, prepare_data


@dataclass
class OrderSelection:
    """Result of :func:`select_order`.

    Attributes
    ----------
    order : int
        Chosen order.
    fit : FitResult
        Fit of the chosen order on all data.
    table : list of dict
        Per candidate: ``order``, ``train_chi2_per_dof``, ``val_chi2_per_point`` (with ``std``),
        ``val_rms`` (unweighted RMS error on the validation points), ``accepted``.
    rule : str
        Description of the rule that picked the order.
    """

    order: int
    fit: FitResult
    table: list = field(default_factory=list)
    rule: str = ""


def select_order(
    frequency,
    response,
    orders=None,
    *,
    std=None,
    weights=None,
    holdout: int = 4,
    z: float = 3.0,
    rel_tol: float = 0.05,
    **fit_kwargs,
) -> OrderSelection:
    """Choose the model order by validation residual against the data's STD.

    Parameters
    ----------
    frequency, response : see :func:`analysis.sysid.fit.fit_frd`
    orders : iterable of int, optional
        Candidate orders (default ``1..min(20, supported)``).
    std : array_like, optional
        Standard deviation of the complex estimate (see :mod:`analysis.sysid.fit`); enables the
        chi^2 rule.
    weights : array_like, optional
        Per-point weights when no ``std`` is known.
    holdout : int
        Every ``holdout``-th frequency point is held out for validation (>= 2).
    z : float
        Number of standard deviations of the chi^2 distribution allowed above 1.
    rel_tol : float
        Without ``std``: tolerance on the validation RMS relative to the best candidate.
    **fit_kwargs
        Passed to :func:`fit_frd` (e.g. ``real``, ``proper``, ``criterion``).

    Returns
    -------
    OrderSelection
    """
    w, g, W, siso, has_std = prepare_data(frequency, response, weights=weights, std=std,
                                          real=fit_kwargs.get("real", False))
    holdout = V.positive_int(holdout, "holdout", 2)
    n_out, n_in, N = g.shape
    val = np.zeros(N, bool)
    val[holdout // 2 :: holdout] = True
    tr = ~val
    sd = None if std is None else np.broadcast_to(np.asarray(std, float), g.shape)
    wt = None if weights is None else np.broadcast_to(np.asarray(weights, float), g.shape)
    proper = fit_kwargs.get("proper", True)
    real = fit_kwargs.get("real", False)
    if orders is None:
        n_tr = int(tr.sum())
        orders = [n for n in range(1, 21)
                  if n_parameters(n, n_out, n_in, proper=proper, real=real) < 2 * n_tr * n_out * n_in and n < n_tr]
    orders = sorted({V.positive_int(int(n), "orders") for n in orders})
    if not orders:
        raise ValueError("orders: expected at least one candidate order the data support, got none")
    table = []
    for n in orders:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FitWarning)
            try:
                f = fit_frd(w[tr], g[..., tr], n,
                            std=None if sd is None else sd[..., tr],
                            weights=None if wt is None else wt[..., tr], **fit_kwargs)
            except ValueError as exc:
                table.append({"order": n, "error": str(exc), "accepted": False})
                continue
        e = f.model.frequency_response(w[val]) - g[..., val]
        row = {"order": n, "val_rms": float(np.sqrt(np.mean(np.abs(e) ** 2))),
               "train_chi2_per_dof": f.chi2_per_dof}
        if has_std:
            n_val = e.size
            row["val_chi2_per_point"] = float(np.sum(2 * np.abs(e) ** 2 / sd[..., val] ** 2) / (2 * n_val))
            bound_v = 1 + z * np.sqrt(2.0 / (2 * n_val))
            bound_t = 1 + z * np.sqrt(2.0 / max(f.dof, 1))
            row["train_consistent"] = bool(f.chi2_per_dof <= bound_t)
            row["accepted"] = bool(row["val_chi2_per_point"] <= bound_v and row["train_consistent"])
        table.append(row)
    ok_rows = [r for r in table if "val_rms" in r]
    if not ok_rows:
        raise ValueError(f"orders: every candidate order failed to fit: {table}")
    if has_std:
        acc = [r for r in ok_rows if r["accepted"]]
        if acc:
            chosen = acc[0]["order"]
            rule = f"smallest order with validation and training chi^2 consistent with 1 (z = {z})"
        elif any(r["train_consistent"] for r in ok_rows):
            # the held-out points reject every order: with few, sparse frequencies they cannot be predicted
            # by interpolation; fall back on the smallest order that fits the training points to their std
            chosen = next(r["order"] for r in ok_rows if r["train_consistent"])
            rule = "no order passes validation; smallest order with training chi^2 consistent with 1"
            warnings.warn(f"select_order: no candidate order in {orders} predicts the held-out points within their "
                          f"std (too few or too sparse frequencies to validate); chose {chosen}, the smallest order "
                          "whose training residual is consistent with the std", FitWarning, stacklevel=2)
        else:
            chosen = min(ok_rows, key=lambda r: r["val_chi2_per_point"])["order"]
            rule = "no order consistent with the std; order of minimum validation chi^2"
            warnings.warn(f"select_order: no candidate order in {orders} gives a residual consistent with the "
                          f"data's std; chose {chosen} (minimum validation chi^2)", FitWarning, stacklevel=2)
    else:
        best = min(r["val_rms"] for r in ok_rows)
        for r in ok_rows:
            r["accepted"] = bool(r["val_rms"] <= (1 + rel_tol) * best)
        chosen = next(r["order"] for r in ok_rows if r["accepted"])
        rule = f"smallest order with validation RMS within {rel_tol:.0%} of the best"
    fit = fit_frd(w, g, chosen, std=std, weights=weights, **fit_kwargs)
    return OrderSelection(order=chosen, fit=fit, table=table, rule=rule)
