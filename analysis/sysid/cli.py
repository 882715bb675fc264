"""``stallscope fit``: fit a rational model to a CSV or NPZ (FRD format) of frequency-response data.

Examples::

    stallscope fit data/processed/thesis/frd/d19_stall+17.0pct_none.npz --channel 1 1 --order 6
    stallscope fit g.csv --orders 1-12 --json model.json
    stallscope fit g.npz --json | jq .poles
    stallscope fit g.csv --order 4 --improper        # G(s) = s E + D + sum R_j / (s - p_j)
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from analysis.cli import add_json_option, emit

#: the default candidate orders, said in the help text (analysis.sysid.select: FIRST_TOP, max_supported_order)
DEFAULT_ORDERS_HELP = (
    "default: 1-12, the top doubled while the chosen order is the top of the range or the "
    "validation error still falls there, up to the largest order the data determine: at least "
    "two real data values per real parameter (poles, residues, feedthrough) on the training "
    "frequencies (3 of every 4) of the fitted channels"
)


def _orders(text: str) -> list[int]:
    """``--orders``: ``"1-12"``, ``"2,4,6-8"``; ascending ranges of orders >= 1, else a usage error."""
    out = []
    for part in text.split(","):
        a, sep, b = part.strip().partition("-")
        try:
            lo, hi = int(a), int(b if sep else a)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected orders as ascending ranges A-B or numbers, e.g. 1-12 or 2,4,6-8, got {text!r}"
            ) from None
        if lo < 1:
            raise argparse.ArgumentTypeError(f"expected orders >= 1, got {lo} in {text!r}")
        if hi < lo:
            raise argparse.ArgumentTypeError(
                f"expected an ascending range A-B (A <= B), got {part.strip()!r}; write {hi}-{lo}"
            )
        out.extend(range(lo, hi + 1))
    return out


def add_parser(subparsers) -> None:
    """Register the ``fit`` subcommand (its options, and :func:`run` as its handler).

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``stallscope`` command's subparsers (``ArgumentParser.add_subparsers()``).
    """
    p = subparsers.add_parser(
        "fit",
        help="fit a common-denominator rational model to frequency-response data (thesis App. D)",
        description="Fit G(s) = B(s)/a(s) (Eq. D.9) to an FRD file (.npz, docs/frd-format.md) or a CSV "
        "(frequency, re, im[, std] or re_<o>_<i>, im_<o>_<i>[, std_<o>_<i>]). Prints poles, zeros, residues "
        "and fit diagnostics; --json writes them to a file ('-' or no value: stdout). By default every measured "
        "channel of the file is fitted (a channel with at least one finite point).",
    )
    p.add_argument("path", help="FRD .npz or .csv file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--order", type=int, help="model order (number of poles)")
    g.add_argument(
        "--orders",
        type=_orders,
        help="candidate orders for selection, ascending, e.g. 1-12 or 2,4,6-8 "
        f"({DEFAULT_ORDERS_HELP}); a choice at the top of the range is warned about",
    )
    p.add_argument(
        "--channel",
        type=int,
        nargs=2,
        metavar=("P", "Q"),
        action="append",
        help="fit only g_PQ, from input harmonic Q to output harmonic P (the file's metadata.harmonics; "
        "the o, i of re_<o>_<i> columns; a SISO file's one channel answers to any P Q). Repeatable: "
        "channels fitted jointly with a common denominator. Default: every measured channel; "
        "frequencies where one of them is not measured (NaN) are dropped",
    )
    p.add_argument("--real", action="store_true", help="ordinary real system (conjugate symmetric), omega >= 0")
    p.add_argument("--strictly-proper", action="store_true", help="no feedthrough D")
    p.add_argument(
        "--improper",
        action="store_true",
        help="add a direct term growing with frequency, G(s) = s E + D + sum R_j/(s - p_j): E is found "
        "with the known dynamics (1 + s/c), c = the largest |omega| (Eq. D.5, one auxiliary pole), "
        "then the poles are fitted to G - s E; the order counts the poles p_j",
    )
    p.add_argument(
        "--criterion",
        choices=("linear", "log"),
        default="linear",
        help="criterion of the refinement: linear (Eq. D.1) or log (Eq. D.6) (default linear)",
    )
    p.add_argument(
        "--basis",
        choices=("orthonormal", "chebyshev", "monomial"),
        default="orthonormal",
        help="polynomial basis of the Sanathanan-Koerner iteration (default orthonormal)",
    )
    p.add_argument("--no-refine", action="store_true", help="skip the nonlinear least-squares refinement")
    p.add_argument("--stable", action="store_true", help="enforce stability (reflect right-half-plane poles)")
    p.add_argument("--no-std", action="store_true", help="ignore the file's std (unit weights)")
    add_json_option(p, "the model and diagnostics")
    p.set_defaults(func=run)


def _labels(frd) -> tuple[list[int], list[int]]:
    """Harmonic labels of the rows and columns: ``metadata.harmonics`` when it fits the shape, else the indices."""
    n_out, n_in = frd.shape
    harm = frd.metadata.get("harmonics") if isinstance(frd.metadata, dict) else None
    try:
        harm = [int(h) for h in harm] if harm is not None else None
    except (TypeError, ValueError):
        harm = None
    rows = harm if harm is not None and len(harm) == n_out else list(range(n_out))
    cols = harm if harm is not None and len(harm) == n_in else list(range(n_in))
    return rows, cols


def _select(frd, channels, path=""):
    """Frequencies, response ``(n_sel, 1, n)``, std and channel labels of the fitted channels.

    ``channels``: ``[(P, Q), ...]`` harmonic labels, or None for every measured channel. A SISO file's one channel
    takes the label given.
    """
    rows, cols = _labels(frd)
    n_out, n_in = frd.shape
    measured = np.isfinite(frd.response).any(axis=2)
    if channels:
        if n_out == n_in == 1 and frd.metadata.get("harmonics") is None:
            if len(channels) > 1:
                raise ValueError(f"{path}: --channel: expected one channel for a SISO file, got {len(channels)}")
            index, names = [(0, 0)], [tuple(channels[0])]
        else:
            index = []
            for o, i in channels:
                if o not in rows or i not in cols:
                    raise ValueError(
                        f"{path}: --channel {o} {i}: expected P in {_range(rows)} and Q in {_range(cols)} "
                        f"(the file's harmonics), got ({o}, {i})"
                    )
                index.append((rows.index(o), cols.index(i)))
            names = [tuple(c) for c in channels]
        unmeasured = [n for n, (a, b) in zip(names, index) if not measured[a, b]]
        if unmeasured:
            raise ValueError(
                f"{path}: --channel: expected measured channels, got {unmeasured} with no finite point; "
                f"measured: {_measured_names(measured, rows, cols)}"
            )
    else:
        index = [(a, b) for a in range(n_out) for b in range(n_in) if measured[a, b]]
        names = [(rows[a], cols[b]) for a, b in index]
        if not index:
            raise ValueError(f"{path}: response: expected at least one measured channel, got only NaN")
    if len(index) == n_out * n_in and not channels:  # every channel: the MIMO matrix, shape (n_out, n_in, n)
        resp, std = frd.response, frd.std
    else:  # the selected channels stacked as outputs of one input, shape (n_sel, 1, n)
        resp = np.stack([frd.response[a, b] for a, b in index])[:, None, :]
        std = None if frd.std is None else np.stack([frd.std[a, b] for a, b in index])[:, None, :]
    ok = np.all(np.isfinite(resp), axis=(0, 1))
    if not np.any(ok):
        raise ValueError(
            f"{path}: channels {names}: expected at least one frequency where every selected channel is "
            "measured, got none; select channels measured together with --channel P Q"
        )
    return frd.frequency[ok], resp[..., ok], None if std is None else std[..., ok], names


def _range(labels) -> str:
    return f"{labels[0]}..{labels[-1]}" if labels == list(range(labels[0], labels[-1] + 1)) else str(labels)


def _measured_names(measured, rows, cols):
    return [(rows[a], cols[b]) for a, b in zip(*np.nonzero(measured))]


def run(args) -> int:
    """Fit the file's selected channels (one order, or order selection) and print or write the result.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``stallscope fit`` (``path``, ``order``/``orders``, ``channel``, ``real``,
        ``strictly_proper``, ``improper``, ``criterion``, ``basis``, ``no_refine``, ``stable``, ``no_std``,
        ``json``).

    Returns
    -------
    int
        Exit status 0 (problems are raised as ``ValueError`` with the file name).
    """
    import io

    from analysis.rigdata.frd import read_frd
    from analysis.sysid import FitWarning, fit_frd, select_order

    try:
        frd = read_frd(args.path)
    except ValueError as exc:  # e.g. a CSV cell that is not a number: pandas' message does not say which file
        if Path(args.path).name in str(exc):
            raise
        raise ValueError(f"{args.path}: {exc}") from None
    w, g, sd, names = _select(frd, args.channel, args.path)
    notes = []
    if sd is not None and not args.no_std and not np.all(np.isfinite(sd) & (sd > 0)):
        bad = int(np.sum(~(np.isfinite(sd) & (sd > 0))))
        notes.append(f"std not estimated (NaN or 0) at {bad} of {sd.size} points: unit weights")
        sd = None
    if args.no_std:
        sd = None
    if args.improper and args.strictly_proper:
        raise ValueError(
            "--improper, --strictly-proper: expected at most one of them (an improper model has D), got both"
        )
    kw = dict(
        real=args.real,
        proper=not args.strictly_proper,
        criterion=args.criterion,
        basis=args.basis,
        refine=not args.no_refine,
        enforce_stability=args.stable,
    )
    with warnings.catch_warnings(record=True) as caught:  # said once, as `stallscope: warning:` lines
        warnings.simplefilter("always", FitWarning)
        E = None
        if args.improper:
            E, g_fit = _improper_term(w, g, sd, args, kw)
        else:
            g_fit = g
        if args.order is not None:
            res = fit_frd(w, g_fit, args.order, std=sd, **kw)
            selection = None
        else:
            sel = select_order(w, g_fit, args.orders, std=sd, **kw)
            res = sel.fit
            selection = {
                "order": sel.order,
                "rule": sel.rule,
                "orders": sel.orders,
                "max_supported_order": sel.max_supported,
                "at_top": sel.at_top,
                "warnings": list(sel.messages),
                "table": sel.table,
            }
    out = res.summary()
    zeros = None
    if E is not None:
        e = res.model.frequency_response(w) - g_fit
        out["rms_relative"] = float(np.sqrt(np.sum(np.abs(e) ** 2) / max(np.sum(np.abs(g) ** 2), 1e-300)))
        out["improper"] = np.stack([E.real, E.imag], axis=-1).tolist()
        zeros = {f"{o},{i}": _improper_zeros(res.model, E, o, i) for o in range(E.shape[0]) for i in range(E.shape[1])}
        out["zeros"] = {k: np.stack([z.real, z.imag], axis=-1).tolist() for k, z in zeros.items()}
    out["channels"] = [list(c) for c in names]
    out["source"] = str(args.path)
    out["n_points"] = int(w.size)
    out["notes"] = notes
    if selection:
        out["order_selection"] = selection
    for msg in dict.fromkeys(str(c.message) for c in caught if issubclass(c.category, FitWarning)):
        print(f"stallscope: warning: {msg}", file=sys.stderr)
    for c in caught:  # anything else keeps Python's own report
        if not issubclass(c.category, FitWarning):
            warnings.showwarning(c.message, c.category, c.filename, c.lineno)
    text = io.StringIO()
    _print(res, names, selection, w.size, notes, file=text, improper=E, zeros=zeros, rms=out["rms_relative"])
    return emit(args, out, text.getvalue().rstrip("\n"))


def _improper_term(w, g, sd, args, kw):
    """``E`` of ``G(s) = s E + D + sum R_j/(s - p_j)`` and the data ``G - s E`` left for the proper fit.

    The known dynamics ``g_k(s) = 1 + s/c`` (Eq. D.5, ``c`` = the largest ``|omega|``) take the growth: ``G/g_k``
    is proper with one pole more (near ``-c``), and its feedthrough ``D_k`` gives ``E = D_k / c``. The order is
    ``--order`` + 1, or chosen by :func:`select_order` among the candidates + 1.

    Returns
    -------
    E : complex ndarray, shape (n_out, n_in)
    g_fit : complex ndarray, shape like ``g``
    """
    from analysis.sysid import fit_frd, select_order

    c = float(np.max(np.abs(w)))
    if c <= 0:
        raise ValueError("--improper: expected a frequency other than 0 to find the term s E, got only omega = 0")
    lead = lambda s: 1.0 + s / c  # noqa: E731
    if args.order is not None:
        aux = fit_frd(w, g, args.order + 1, std=sd, known_dynamics=lead, **kw)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the selection of the proper part below says what matters
            aux = select_order(
                w, g, None if args.orders is None else [n + 1 for n in args.orders], std=sd, known_dynamics=lead, **kw
            ).fit
    E = aux.model.feedthrough / c
    return E, g - (1j * w)[None, None, :] * E[:, :, None]


def _improper_zeros(model, E, o: int, i: int) -> np.ndarray:
    """Zeros of channel ``(o, i)`` of ``s E + G_model(s)``: finite eigenvalues of the system pencil
    ``[[A - sI, B], [C, D + s E]]`` of the modal realization (as :meth:`RationalModel.zeros`, with the s E term)."""
    import scipy.linalg

    A, B, C, D = model.modal_realization()
    B, C, D = B[:, [i]], C[[o], :], D[[o]][:, [i]]
    n = A.shape[0]
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    N[n, n] = -E[o, i]
    with np.errstate(all="ignore"):
        z = scipy.linalg.eig(M, N, right=False)
    z = z[np.isfinite(z)]
    big = 1e8 * max(1.0, np.abs(np.diag(A)).max(initial=1.0))
    return np.sort_complex(z[np.abs(z) < big])


def _print(res, names, selection, n_points, notes=(), file=None, improper=None, zeros=None, rms=None):
    m = res.model
    file = file or sys.stdout
    pr = lambda *a: print(*a, file=file)  # noqa: E731
    pr(f"order {res.order}, {n_points} frequencies, channels (P, Q) {names}")
    for note in notes:
        pr(f"note: {note}")
    if selection:
        pr(f"order selection: {selection['rule']} (candidates {_range(selection['orders'])})")
    chi = "" if res.chi2_per_dof is None else f", chi2/dof = {res.chi2_per_dof:.3f} (dof {res.dof})"
    pr(
        f"relative RMS error {res.rms_relative if rms is None else rms:.3e}{chi}; SK iterations {res.sk_iterations} "
        f"({'converged' if res.sk_converged else 'NOT converged'}); refinement: {res.nls_message}"
    )
    pr("poles [rotor frequencies]:")
    for k, p in enumerate(m.poles):
        sd = "" if res.pole_std is None else f"  +- ({res.pole_std[k].real:.2e}, {res.pole_std[k].imag:.2e})"
        pr(f"  {p.real:+.6f} {p.imag:+.6f}i{sd}")
    n_out, n_in = m.shape
    for k, name in enumerate(names):
        o, i = divmod(k, n_in) if len(names) == n_out * n_in else (k, 0)
        if improper is not None:
            pr(f"improper term E of {name} (G = s E + D + ...): {improper[o, i].real:+.6e} {improper[o, i].imag:+.6e}i")
        z = m.zeros(o, i) if zeros is None else zeros[f"{o},{i}"]
        pr(f"zeros of {name}: " + (", ".join(f"{x.real:+.5f}{x.imag:+.5f}i" for x in z) or "none"))
    for msg in res.messages:
        pr(f"warning: {msg}")
