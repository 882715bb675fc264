"""Model-order selection against the data's own noise level (thesis App. D.3, step 3).

For each candidate order the model is fitted on a training subset (every point not held out) and
judged on the held-out validation points. With ``std`` the rule is statistical: the validation
chi^2 per point, ``sum 2|e|^2/std^2 / (2 n_val)``, and the training chi^2 per degree of freedom must be
consistent with 1 (below ``1 + z sqrt(2/dof)``); the smallest such order is chosen, so extra poles that
only fit noise are rejected. If the held-out points reject every order (too few or too sparse
frequencies to be predicted by interpolation), the smallest order whose training chi^2 is consistent
with 1 is chosen, and if none is, the order of minimum validation chi^2 - both with a ``FitWarning``
that says so. Without ``std`` the smallest order whose validation RMS error is within ``rel_tol`` of
the best one (or exact to round-off, :data:`EXACT_RMS`) is chosen. The chosen order is then refitted on all data.

The candidate range matters: an order at the top of it, or a validation error still falling at the top,
means the data may call for more poles. :func:`select_order` then warns (``OrderSelection.at_top``,
``messages``). Without explicit ``orders`` the range grows instead: ``1..12`` first, doubled while the
choice is at the top, up to :func:`max_supported_order` (the largest order the training points can determine).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from analysis.sysid import _validate as V
from analysis.sysid.fit import FitResult, FitWarning, fit_frd, n_parameters, prepare_data

#: first candidate range without explicit ``orders`` (1..FIRST_TOP), doubled while the choice is at its top
FIRST_TOP = 12
#: validation RMS error, relative to the RMS of the held-out data, below which an order is exact to round-off
EXACT_RMS = 1e-10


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
    orders : list of int
        The candidate orders tried (for default ``orders``: the grown range).
    max_supported : int
        :func:`max_supported_order` of the data (the ceiling of the default range).
    at_top : bool
        The chosen order is the largest candidate, or the validation error is still falling there (the best of
        the top quarter of the candidates, at least two, is below the best of the orders under them by more
        than ``rel_tol``; never when an order is consistent with the std or exact to round-off): the data may
        call for a higher order.
    messages : list of str
        The ``FitWarning`` messages of the selection (not those of the final fit: ``fit.messages``).
    """

    order: int
    fit: FitResult
    table: list = field(default_factory=list)
    rule: str = ""
    orders: list = field(default_factory=list)
    max_supported: int = 0
    at_top: bool = False
    messages: list = field(default_factory=list)


def max_supported_order(n_train: int, n_out: int = 1, n_in: int = 1, *, proper: bool = True, real: bool = False) -> int:
    """Largest model order the training points can determine (0 if none).

    The largest ``n`` with at least two real data values per real parameter, ``2 n_parameters(n) <=
    2 n_train n_out n_in`` (poles, residues and feedthrough, :func:`analysis.sysid.fit.n_parameters`), and
    fewer poles than training frequencies.

    Parameters
    ----------
    n_train : int
        Number of training frequencies (the points not held out).
    n_out, n_in : int
        Channels fitted with the common denominator.
    proper, real : bool
        As in :func:`analysis.sysid.fit.fit_frd`.

    Returns
    -------
    int
        The largest such order ``n >= 0``.
    """
    n, m = 0, n_out * n_in
    while n + 1 < n_train and n_parameters(n + 1, n_out, n_in, proper=proper, real=real) <= n_train * m:
        n += 1
    return n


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
        Candidate orders. Default: ``1..12``, extended (the top doubled) while the selection is at the top
        (``at_top``), up to :func:`max_supported_order` of the training points.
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
        Without ``std``: tolerance on the validation RMS relative to the best candidate. Also the relative fall
        of the validation error towards the largest candidates that counts as still falling (``at_top``).
    **fit_kwargs
        Passed to :func:`fit_frd` (e.g. ``real``, ``proper``, ``criterion``, ``known_dynamics``).

    Returns
    -------
    OrderSelection

    Warns
    -----
    FitWarning
        No order consistent with the std (or none predicting the held-out points); the chosen order at the top
        of the candidates (``at_top``).
    """
    w, g, W, siso, has_std = prepare_data(
        frequency, response, weights=weights, std=std, real=fit_kwargs.get("real", False)
    )
    holdout = V.positive_int(holdout, "holdout", 2)
    n_out, n_in, N = g.shape
    val = np.zeros(N, bool)
    val[holdout // 2 :: holdout] = True
    tr = ~val
    sd = None if std is None else np.broadcast_to(np.asarray(std, float), g.shape)
    wt = None if weights is None else np.broadcast_to(np.asarray(weights, float), g.shape)
    n_max = max_supported_order(
        int(tr.sum()), n_out, n_in, proper=fit_kwargs.get("proper", True), real=fit_kwargs.get("real", False)
    )
    grow = orders is None
    if grow:
        orders = list(range(1, min(FIRST_TOP, n_max) + 1))
    orders = sorted({V.positive_int(int(n), "orders") for n in orders})
    if not orders:
        raise ValueError(
            f"orders: expected at least one candidate order the data support, got none ({int(tr.sum())} "
            f"training frequencies x {n_out * n_in} channel(s) determine no order)"
        )
    scale = float(np.sqrt(np.mean(np.abs(g[..., val]) ** 2)))
    table = []

    def add(candidates):
        for n in candidates:
            table.append(_candidate(n, w, g, tr, val, sd, wt, has_std, z, fit_kwargs))

    add(orders)
    while True:
        chosen, rule, msgs, at_top = _choose(table, orders, has_std, z, rel_tol, scale)
        if not (grow and at_top and orders[-1] < n_max):
            break
        more = list(range(orders[-1] + 1, min(2 * orders[-1], n_max) + 1))
        add(more)
        orders = orders + more
    if at_top:
        last = orders[-1]
        why = (
            f"the largest order the data support ({int(tr.sum())} training frequencies x {n_out * n_in} "
            f"channel(s), two data values per parameter)"
            if grow
            else "widen the candidate orders"
        )
        what = (
            f"chose {chosen}, the largest candidate order"
            if chosen == last
            else f"chose {chosen}, but the validation error still falls towards the largest candidate order {last}"
        )
        msgs.append(f"select_order: {what} of {_span(orders)}; the data may call for a higher order: {why}")
    for msg in msgs:
        warnings.warn(msg, FitWarning, stacklevel=2)
    fit = fit_frd(w, g, chosen, std=std, weights=weights, **fit_kwargs)
    return OrderSelection(
        order=chosen,
        fit=fit,
        table=table,
        rule=rule,
        orders=list(orders),
        max_supported=n_max,
        at_top=at_top,
        messages=msgs,
    )


def _span(orders) -> str:
    """``"1-12"`` for a contiguous range, else the list."""
    return f"{orders[0]}-{orders[-1]}" if orders == list(range(orders[0], orders[-1] + 1)) else str(orders)


def _candidate(n, w, g, tr, val, sd, wt, has_std, z, fit_kwargs) -> dict:
    """Table row of order ``n``: fitted on the training points, judged on the held-out ones."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        try:
            f = fit_frd(
                w[tr],
                g[..., tr],
                n,
                std=None if sd is None else sd[..., tr],
                weights=None if wt is None else wt[..., tr],
                **{**fit_kwargs, "pole_std": False},  # a candidate's pole uncertainties are never reported
            )
        except ValueError as exc:
            return {"order": n, "error": str(exc), "accepted": False}
    e = f.model.frequency_response(w[val]) - g[..., val]
    row = {"order": n, "val_rms": float(np.sqrt(np.mean(np.abs(e) ** 2))), "train_chi2_per_dof": f.chi2_per_dof}
    if has_std:
        n_val = e.size
        row["val_chi2_per_point"] = float(np.sum(2 * np.abs(e) ** 2 / sd[..., val] ** 2) / (2 * n_val))
        bound_v = 1 + z * np.sqrt(2.0 / (2 * n_val))
        bound_t = 1 + z * np.sqrt(2.0 / max(f.dof, 1))
        row["train_consistent"] = bool(f.chi2_per_dof <= bound_t)
        row["accepted"] = bool(row["val_chi2_per_point"] <= bound_v and row["train_consistent"])
    return row


def _choose(table, orders, has_std, z, rel_tol, scale):
    """``(chosen, rule, messages, at_top)`` from the rows of the candidate ``orders``."""
    ok_rows = [r for r in table if "val_rms" in r and r["order"] in orders]
    if not ok_rows:
        raise ValueError(f"orders: every candidate order failed to fit: {table}")
    msgs = []
    key = "val_chi2_per_point" if has_std else "val_rms"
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
            msgs.append(
                f"select_order: no candidate order in {orders} predicts the held-out points within their "
                f"std (too few or too sparse frequencies to validate); chose {chosen}, the smallest order "
                "whose training residual is consistent with the std"
            )
        else:
            chosen = min(ok_rows, key=lambda r: r["val_chi2_per_point"])["order"]
            rule = "no order consistent with the std; order of minimum validation chi^2"
            msgs.append(
                f"select_order: no candidate order in {orders} gives a residual consistent with the "
                f"data's std; chose {chosen} (minimum validation chi^2)"
            )
        settled = bool(acc) or any(r["train_consistent"] for r in ok_rows)
    else:
        best = min(r["val_rms"] for r in ok_rows)
        for r in ok_rows:
            r["accepted"] = bool(r["val_rms"] <= max((1 + rel_tol) * best, EXACT_RMS * scale))
        chosen = next(r["order"] for r in ok_rows if r["accepted"])
        rule = f"smallest order with validation RMS within {rel_tol:.0%} of the best (or exact to round-off)"
        settled = ok_rows[-1]["val_rms"] <= EXACT_RMS * scale
    # still falling: the best validation error of the top quarter of the candidates (at least 2) is below the best
    # of the orders under it by more than rel_tol (not at a noise floor, where extra orders gain nothing)
    k = max(2, -(-len(ok_rows) // 4))
    falling = (
        not settled
        and len(ok_rows) > k
        and min(r[key] for r in ok_rows[-k:]) < (1 - rel_tol) * min(r[key] for r in ok_rows[:-k])
    )
    return chosen, rule, msgs, bool(chosen == orders[-1] or falling)
