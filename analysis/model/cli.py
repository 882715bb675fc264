"""``stallscope model ...``: the compressor model from the command line (JSON keys in docs/cli.md)."""

from __future__ import annotations

import argparse

import numpy as np

from analysis.cli import add_json_option, emit

__all__ = ["add_parser"]


def add_parser(subparsers) -> None:
    """Register ``stallscope model`` and its commands ``stall-point``, ``modes``, ``tf`` and ``steady``.

    Each command takes the compressor and distortion options (``--compressor``, ``--distortion`` in inlet dynamic
    heads, ``--extent`` and ``--center`` in deg, ``--model``, ``--n-steady``, ``--n-perturbation``) and
    ``--json [FILE]``, and sets ``func`` to its handler.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What :func:`analysis.cli.build_parser` got from ``add_subparsers``; the ``model`` parser is added to it.
    """
    p = subparsers.add_parser(
        "model",
        help="extended Hynes-Greitzer model: stall point, modes, transfer functions",
        description="Extended Hynes-Greitzer compressor model (thesis Chapter 3).",
    )
    sub = p.add_subparsers(dest="model_command", required=True)

    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("compressor and distortion")
    g.add_argument("--compressor", default=None, help="compressor YAML (default: MIT three-stage, Table 3.2)")
    g.add_argument(
        "--distortion",
        type=float,
        default=0.0,
        help="square distortion magnitude in inlet dynamic heads (Eq. 2.1); 0 or absent = uniform flow",
    )
    g.add_argument("--extent", type=float, default=120.0, help="distortion extent, degrees in (0, 360] (default 120)")
    g.add_argument("--center", type=float, default=180.0, help="centre of the distorted sector, degrees (default 180)")
    g.add_argument("--model", choices=("xhg", "basic"), default="xhg", help="extended (default) or basic model")
    g.add_argument("--n-steady", type=int, default=32, help="harmonics of the steady flow (default 32)")
    g.add_argument("--n-perturbation", type=int, default=16, help="harmonics of the perturbations (default 16)")
    add_json_option(g, "the result (keys in docs/cli.md)")

    sp = sub.add_parser(
        "stall-point",
        parents=[common],
        help="mean flow at neutral stability",
        description="Find the stall point: the highest mean flow coefficient at which the "
        "least-stable non-trivial mode is neutrally stable.",
    )
    sp.add_argument(
        "--flow-range",
        type=float,
        nargs=2,
        default=(0.36, 0.60),
        metavar=("LOW", "HIGH"),
        help="mean-flow bracket searched for the neutral point (default 0.36 0.60)",
    )
    sp.set_defaults(func=_cmd_stall_point)

    md = sub.add_parser(
        "modes",
        parents=[common],
        help="eigenvalues and mode table at an operating point",
        description="Eigenvalues (rotor frequencies) and modes numbered by harmonic content (§3.6).",
    )
    _add_operating_point(md)
    md.add_argument("--radius", type=float, default=3.0, help="only modes with |lambda| <= RADIUS (default 3)")
    md.set_defaults(func=_cmd_modes)

    tf = sub.add_parser(
        "tf",
        parents=[common],
        help="complex transfer-function matrix on a frequency grid",
        description="Complex-harmonic transfer functions g_pq from AGV harmonic q to flow "
        "harmonic p at x_m (Eq. 4.15), at positive and negative frequencies.",
    )
    _add_operating_point(tf)
    tf.add_argument(
        "--freq",
        default="0.05:3:60",
        help="frequencies in rotor frequencies: START:STOP:N (linear) or a comma list (default 0.05:3:60)",
    )
    tf.add_argument("--negative", action="store_true", help="also evaluate at the negative frequencies")
    tf.add_argument("--harmonics", default="0,1,2,3", help="harmonics p, q (comma list, default 0,1,2,3)")
    tf.set_defaults(func=_cmd_tf)

    st = sub.add_parser(
        "steady",
        parents=[common],
        help="steady flow profile at an operating point",
        description="Steady flow coefficient around the annulus at the compressor face and x_m.",
    )
    _add_operating_point(st)
    st.add_argument("--points", type=int, default=72, help="angles around the annulus (default 72)")
    st.set_defaults(func=_cmd_steady)


def _add_operating_point(parser):
    parser.add_argument("--phi", type=float, required=True, help="mean flow coefficient phi_s0 (> 0)")


# ---------------------------------------------------------------------------- helpers
def _setup(args):
    from analysis.model import Compressor, Distortion

    comp = Compressor.from_yaml(args.compressor) if args.compressor else Compressor.mit_three_stage()
    # magnitude 0 gives uniform flow (the extent is still validated)
    return comp, Distortion.square(args.distortion, args.extent, args.center)


def _linear(args):
    from analysis.model import linearize, solve_steady_state

    comp, dist = _setup(args)
    op = solve_steady_state(comp, dist, args.phi, model=args.model, n_steady=args.n_steady)
    return linearize(op, args.n_perturbation)


def _cplx(z):
    return [float(np.real(z)), float(np.imag(z))]


def _mode_rows(modes):
    return [
        {
            "number": m.number,
            "eigenvalue": _cplx(m.eigenvalue),
            "growth_rate": m.growth_rate,
            "frequency": m.frequency,
            "dominant_harmonic": m.dominant_harmonic,
            "content": {"p": float(m.content[0]), **{str(k): float(v) for k, v in enumerate(m.content[1:8])}},
        }
        for m in modes
    ]


def _describe(args, comp, dist):
    return {
        "compressor": comp.name,
        "distortion": {
            "magnitude": args.distortion,
            "extent_deg": args.extent,
            "center_deg": args.center,
            "uniform": dist.is_uniform,
        },
        "model": args.model,
        "n_steady": args.n_steady,
        "n_perturbation": args.n_perturbation,
    }


# ---------------------------------------------------------------------------- commands
def _cmd_stall_point(args):
    from analysis.model import stall_point

    comp, dist = _setup(args)
    sp = stall_point(
        comp,
        dist,
        model=args.model,
        n_steady=args.n_steady,
        n_perturbation=args.n_perturbation,
        flow_range=tuple(args.flow_range),
    )
    modes = sp.linear_model.modes(radius=1.5)
    obj = {
        **_describe(args, comp, dist),
        "stall_flow_coefficient": sp.mean_flow,
        "neutral_eigenvalue": _cplx(sp.eigenvalue),
        "neutral_mode_number": sp.mode.number,
        "throttle_constant": sp.steady.throttle_constant,
        "modes": _mode_rows(modes),
    }
    lines = [
        f"stall point ({args.model}, {dist.label}): phi_stall = {sp.mean_flow:.5f}",
        f"neutral mode {sp.mode.number}: lambda = {sp.eigenvalue.real:+.4f} {sp.eigenvalue.imag:+.4f}i",
        f"throttle constant k_t = {sp.steady.throttle_constant:.4f}",
    ]
    return emit(args, obj, "\n".join(lines))


def _cmd_modes(args):
    comp, dist = _setup(args)
    lin = _linear(args)
    modes = lin.modes(radius=args.radius)
    obj = {**_describe(args, comp, dist), "mean_flow": args.phi, "n_states": lin.n_states, "modes": _mode_rows(modes)}
    lines = [f"{'mode':>4} {'growth':>9} {'freq':>8} {'dominant':>8}  content p,0,1,2,3"]
    for m in modes:
        c = ",".join(f"{v:.2f}" for v in m.content[:5])
        lines.append(f"{m.number:>4} {m.growth_rate:>9.4f} {m.frequency:>8.4f} {m.dominant_harmonic:>8}  {c}")
    return emit(args, obj, "\n".join(lines))


def _parse_freq(spec: str) -> np.ndarray:
    try:
        if ":" in spec:
            a, b, n = spec.split(":")
            f = np.linspace(float(a), float(b), int(n))
        else:
            f = np.array([float(v) for v in spec.split(",")])
    except ValueError:
        raise ValueError(f"--freq must be START:STOP:N or a comma list of numbers; got {spec!r}") from None
    if f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(f"--freq gave no finite frequencies: {spec!r}")
    return f


def _cmd_tf(args):
    comp, dist = _setup(args)
    freq = _parse_freq(args.freq)
    if args.negative:
        freq = np.concatenate([-freq[::-1], freq])
    try:
        harmonics = [int(v) for v in args.harmonics.split(",")]
    except ValueError:
        raise ValueError(f"--harmonics must be a comma list of integers; got {args.harmonics!r}") from None
    lin = _linear(args)
    G = lin.transfer_function(freq, outputs=harmonics, inputs=harmonics)
    obj = {
        **_describe(args, comp, dist),
        "mean_flow": args.phi,
        "harmonics": harmonics,
        "frequency": freq.tolist(),
        "layout": "response[p][q][k] = [re, im] of g_pq at frequency[k]",
        "response": [[[_cplx(z) for z in G[a, b]] for b in range(len(harmonics))] for a in range(len(harmonics))],
    }
    # magnitude and phase of the diagonal g_pp (the JSON has every g_pq); an exact zero shows as -inf dB
    lines = ["  freq " + "".join(f" {f'|g{p}{p}| dB':>9} {f'arg g{p}{p}':>9}" for p in harmonics)]
    with np.errstate(divide="ignore"):
        for k, w in enumerate(freq):
            lines.append(
                f"{w:6.3f} "
                + "".join(
                    f" {20 * np.log10(abs(G[i, i, k])):9.2f} {np.degrees(np.angle(G[i, i, k])):9.2f}"
                    for i in range(len(harmonics))
                )
            )
    lines.append("(frequency in rotor frequencies; phase in degrees)")
    return emit(args, obj, "\n".join(lines))


def _cmd_steady(args):
    from analysis import fourier
    from analysis.model import solve_steady_state

    comp, dist = _setup(args)
    op = solve_steady_state(comp, dist, args.phi, model=args.model, n_steady=args.n_steady)
    th = fourier.grid(args.points)
    face, meas = op.flow_at(th), op.flow_at(th, comp.x_m)
    obj = {
        **_describe(args, comp, dist),
        "mean_flow": args.phi,
        "throttle_constant": op.throttle_constant,
        "plenum_pressure": op.plenum_pressure,
        "pressure_rise_area": op.pressure_rise("area"),
        "theta_deg": np.rad2deg(th).tolist(),
        "phi_face": face.tolist(),
        "phi_xm": meas.tolist(),
    }
    lines = [
        f"k_t = {op.throttle_constant:.4f}, p_s5 = {op.plenum_pressure:.4f}, pressure rise {op.pressure_rise():.4f}",
        "theta_deg  phi(x=0)  phi(x_m)",
    ]
    lines += [f"{np.rad2deg(a):8.2f} {b:9.5f} {c:9.5f}" for a, b, c in zip(th, face, meas)]
    return emit(args, obj, "\n".join(lines))
