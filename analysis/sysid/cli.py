"""``stallscope fit``: fit a rational model to a CSV or NPZ (FRD format) of frequency-response data.

Examples::

    stallscope fit data/processed/thesis/frd/d19_stall+17.0pct_none.npz --channel 1 1 --order 6
    stallscope fit g.csv --orders 1-12 --json model.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


def _orders(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-", 1)
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "fit",
        help="fit a common-denominator rational model to frequency-response data (thesis App. D)",
        description="Fit G(s) = B(s)/a(s) (Eq. D.9) to an FRD file (.npz, docs/frd-format.md) or a CSV "
        "(frequency, re, im[, std] or re_<o>_<i>, im_<o>_<i>[, std_<o>_<i>]). Prints poles, zeros, residues "
        "and fit diagnostics; --json writes them to a file ('-' for stdout).",
    )
    p.add_argument("path", help="FRD .npz or .csv file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--order", type=int, help="model order (number of poles)")
    g.add_argument("--orders", type=_orders, help="candidate orders for selection, e.g. 1-12 (default 1-12)")
    p.add_argument("--channel", type=int, nargs=2, metavar=("OUT", "IN"), action="append",
                   help="fit only this channel (repeatable: channels fitted jointly with a common denominator); "
                        "default: all channels, points where any channel is unmeasured (NaN) are dropped")
    p.add_argument("--real", action="store_true", help="ordinary real system (conjugate symmetric), omega >= 0")
    p.add_argument("--strictly-proper", action="store_true", help="no feedthrough D")
    p.add_argument("--criterion", choices=("linear", "log"), default="linear")
    p.add_argument("--basis", choices=("orthonormal", "chebyshev", "monomial"), default="orthonormal")
    p.add_argument("--no-refine", action="store_true", help="skip the nonlinear least-squares refinement")
    p.add_argument("--stable", action="store_true", help="enforce stability (reflect right-half-plane poles)")
    p.add_argument("--no-std", action="store_true", help="ignore the file's std (unit weights)")
    p.add_argument("--json", metavar="FILE", help="write the model and diagnostics as JSON ('-' = stdout)")
    p.set_defaults(func=run)


def _select(frd, channels):
    if channels:
        outs = sorted({o for o, _ in channels})
        ins = sorted({i for _, i in channels})
        if len(channels) == 1:
            o, i = channels[0]
            f, g, sd = frd.channel(o, i)
            return f, g[None, None], None if sd is None else sd[None, None], [(o, i)]
        for o, i in channels:
            frd.channel(o, i)  # validates the index
        resp = np.stack([frd.response[o, i] for o, i in channels])[:, None, :]
        std = None if frd.std is None else np.stack([frd.std[o, i] for o, i in channels])[:, None, :]
        names = list(channels)
    else:
        resp, std = frd.response, frd.std
        names = [(o, i) for o in range(resp.shape[0]) for i in range(resp.shape[1])]
        outs = ins = None
    ok = np.all(np.isfinite(resp), axis=(0, 1))
    if not np.any(ok):
        raise ValueError("channel: expected at least one frequency where every selected channel is measured, got none; "
                         "select channels with --channel")
    return frd.frequency[ok], resp[..., ok], None if std is None else std[..., ok], names


def run(args) -> int:
    from analysis.sysid import fit_frd, select_order
    from analysis.rigdata.frd import read_frd

    if args.json and args.json != "-" and Path(args.json).is_dir():  # before the fit, not after it
        raise ValueError(f"--json {args.json}: expected a file to write the JSON to, found a directory")
    frd = read_frd(args.path)
    w, g, sd, names = _select(frd, args.channel)
    if args.no_std:
        sd = None
    kw = dict(real=args.real, proper=not args.strictly_proper, criterion=args.criterion, basis=args.basis,
              refine=not args.no_refine, enforce_stability=args.stable)
    if args.order is not None:
        res = fit_frd(w, g, args.order, std=sd, **kw)
        selection = None
    else:
        sel = select_order(w, g, args.orders or range(1, 13), std=sd, **kw)
        res, selection = sel.fit, {"order": sel.order, "rule": sel.rule, "table": sel.table}
    out = res.summary()
    out["channels"] = [list(c) for c in names]
    out["source"] = str(args.path)
    out["n_points"] = int(w.size)
    if selection:
        out["order_selection"] = selection
    if args.json:
        text = json.dumps(out, indent=2, default=float)
        if args.json == "-":
            print(text)
            return 0
        from analysis.report.io import write_json

        write_json(out, args.json)
    _print(res, names, selection, w.size)
    return 0


def _print(res, names, selection, n_points, file=None):
    m = res.model
    file = file or sys.stdout
    pr = lambda *a: print(*a, file=file)  # noqa: E731
    pr(f"order {res.order}, {n_points} frequencies, channels {names}")
    if selection:
        pr(f"order selection: {selection['rule']}")
    chi = "" if res.chi2_per_dof is None else f", chi2/dof = {res.chi2_per_dof:.3f} (dof {res.dof})"
    pr(f"relative RMS error {res.rms_relative:.3e}{chi}; SK iterations {res.sk_iterations} "
       f"({'converged' if res.sk_converged else 'NOT converged'}); refinement: {res.nls_message}")
    pr("poles [rotor frequencies]:")
    for k, p in enumerate(m.poles):
        sd = "" if res.pole_std is None else f"  +- ({res.pole_std[k].real:.2e}, {res.pole_std[k].imag:.2e})"
        pr(f"  {p.real:+.6f} {p.imag:+.6f}i{sd}")
    n_out, n_in = m.shape
    for k, name in enumerate(names):
        o, i = divmod(k, n_in) if len(names) == n_out * n_in else (k, 0)
        z = m.zeros(o, i)
        pr(f"zeros of {name}: " + (", ".join(f"{x.real:+.5f}{x.imag:+.5f}i" for x in z) or "none"))
    for msg in res.messages:
        pr(f"warning: {msg}")
