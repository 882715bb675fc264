"""``stallscope control ...``: the model's closed loop from the command line (style of ``stallscope model``).

Controllers, layouts and the loop come from the ``control:`` section of the config (``--config``); the plant is
the config's model (``model:`` section) with a square distortion given on the command line.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from analysis.cli import add_json_option, emit
from analysis.model.cli import _cplx  # complex numbers as [re, im], as the model CLI

__all__ = ["add_parser"]


def add_parser(subparsers) -> None:
    """Add ``stallscope control`` and its commands ``stall-point``, ``eigenvalues`` and ``root-locus``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``stallscope`` parser's subcommands (:mod:`analysis.cli`).
    """
    p = subparsers.add_parser(
        "control",
        help="model closed loop: stall point with a controller, eigenvalues, root locus",
        description="Active control with the extended Hynes-Greitzer model (thesis Chapter 5).",
    )
    sub = p.add_subparsers(dest="control_command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("plant and loop")
    g.add_argument(
        "--config",
        default="config/config.yaml",
        help="config with model: and control: sections; its paths resolve against its folder "
        "(default: %(default)s, relative to the working directory)",
    )
    g.add_argument(
        "--controller",
        default="DF",
        help="Table 5.1 controller (HF, HFC, DF), an extra controller of the config, LQG, or none",
    )
    g.add_argument("--layout", default="upstream_16", help="sensor/actuator layout of control.layouts")
    g.add_argument("--gain", type=float, default=1.0, help="gain factor on a constant-gain controller (default 1)")
    g.add_argument("--offset", type=float, default=0.0, help="sensor/actuator offset theta_o, deg (Eq. 5.7)")
    g.add_argument("--distortion", type=float, default=0.0, help="square distortion, inlet dynamic heads (0 = uniform)")
    g.add_argument("--extent", type=float, default=120.0, help="distortion extent, degrees (default 120)")
    g.add_argument("--center", type=float, default=180.0, help="centre of the distorted sector, degrees (default 180)")
    add_json_option(g, "the result")

    sp = sub.add_parser(
        "stall-point",
        parents=[common],
        help="closed-loop stall point",
        description="Highest mean flow at which the least-stable closed-loop eigenvalue is neutral.",
    )
    sp.add_argument(
        "--flow-range",
        type=float,
        nargs=2,
        default=None,
        metavar=("LOW", "HIGH"),
        help="mean-flow bracket of the search (default: control.search.flow_range of the config)",
    )
    sp.set_defaults(func=_cmd_stall)
    ev = sub.add_parser("eigenvalues", parents=[common], help="closed-loop eigenvalues at a mean flow")
    ev.add_argument("--phi", type=float, required=True, help="mean flow coefficient")
    ev.add_argument("--radius", type=float, default=2.0, help="only |lambda| <= RADIUS (default 2)")
    ev.set_defaults(func=_cmd_eig)
    rl = sub.add_parser("root-locus", parents=[common], help="closed-loop eigenvalues for gains 0 -> GAIN")
    rl.add_argument("--phi", type=float, required=True, help="mean flow coefficient")
    rl.add_argument("--steps", type=int, default=51, help="number of gain factors (default 51)")
    rl.add_argument("--radius", type=float, default=2.0, help="only |lambda| <= RADIUS (default 2)")
    rl.set_defaults(func=_cmd_locus)


def _setup(args):
    from analysis.cli import config_base, resolve_config_paths
    from analysis.config import load_yaml, validate_config
    from analysis.control.products import ControlSetup
    from analysis.model import Distortion

    path = Path(args.config)
    cfg = load_yaml(path, what="config file")
    for key in ("model", "control"):
        if key not in cfg:
            raise ValueError(f"{path}: key '{key}': expected the {key} section, found none")
    cfg = validate_config(cfg, source=path)  # the schemas' defaults filled in, as the workflow's validate does
    cfg = resolve_config_paths(cfg, config_base(path))  # paths of the config against its folder, not the cwd
    setup = ControlSetup.from_config(cfg["control"], cfg["model"])
    dist = Distortion.square(args.distortion, args.extent, args.center)
    if args.controller == "LQG":
        from analysis.control.lqg import design_lqg, rig_lqg_settings

        lq = rig_lqg_settings(setup.rig)
        key = min(lq.targets, key=lambda k: abs(setup.distortions[k].magnitude - args.distortion))
        ctrl = design_lqg(
            setup.settings, setup.compressor, dist, setup.structure(args.layout), lq, float(lq.targets[key])
        ).controller
    else:
        ctrl = setup.controller(args.controller)
        if ctrl is not None and args.gain != 1.0:
            ctrl = ctrl.scaled(args.gain)
    return setup, dist, ctrl


def _describe(args, setup):
    return {
        "controller": args.controller,
        "layout": args.layout,
        "gain": args.gain,
        "offset_deg": args.offset,
        "distortion": {"magnitude": args.distortion, "extent_deg": args.extent, "center_deg": args.center},
        "sample_period": setup.loop.sample_period,
        "delay_samples": setup.loop.delay_samples,
    }


def _plant(setup, dist, args, phi):
    from analysis.control.loop import rotate_plant

    lin = setup.settings.linear(setup.compressor, dist, phi)
    return rotate_plant(lin, args.offset) if args.offset else lin


def _cmd_stall(args):
    from analysis.control.stall import closed_loop_stall_point

    setup, dist, ctrl = _setup(args)
    s = setup.cfg["search"]  # defaults: control.schema.yaml
    rng = tuple(args.flow_range) if args.flow_range else tuple(s["flow_range"])
    sp = closed_loop_stall_point(
        setup.settings,
        setup.compressor,
        dist,
        setup.structure(args.layout),
        ctrl,
        theta_o_deg=args.offset,
        flow_range=rng,
        step=float(s["step"]),
        xtol=float(s["xtol"]),
    )
    obj = {
        **_describe(args, setup),
        "stall_flow_coefficient": sp.mean_flow,
        "neutral_eigenvalue": _cplx(sp.eigenvalue),
        "evaluations": sp.evaluations,
    }
    text = (
        f"closed-loop stall point ({args.controller}, {args.layout}): phi_stall = {sp.mean_flow:.5f}\n"
        f"neutral eigenvalue {sp.eigenvalue.real:+.4f} {sp.eigenvalue.imag:+.4f}i ({sp.evaluations} loops)"
    )
    return emit(args, obj, text)


def _cmd_eig(args):
    from analysis.control.loop import discrete_loop

    setup, dist, ctrl = _setup(args)
    cl = discrete_loop(_plant(setup, dist, args, args.phi), setup.structure(args.layout), ctrl)
    lam = cl.eigenvalues[np.abs(cl.eigenvalues) <= args.radius]
    obj = {
        **_describe(args, setup),
        "mean_flow": args.phi,
        "growth_rate": cl.growth_rate,
        "eigenvalues": [_cplx(z) for z in lam],
    }
    lines = [f"growth rate {cl.growth_rate:+.5f} (rotor frequencies)", "   real      imag"]
    lines += [f"{z.real:+8.4f} {z.imag:+8.4f}" for z in lam]
    return emit(args, obj, "\n".join(lines))


def _cmd_locus(args):
    from analysis.control.loop import DiscreteController, root_locus

    setup, dist, ctrl = _setup(args)
    if ctrl is None or isinstance(ctrl, DiscreteController):
        raise ValueError(f"root-locus needs a constant-gain controller; got '{args.controller}'")
    if args.steps < 2:
        raise ValueError(f"--steps must be >= 2; got {args.steps}")
    gains = np.linspace(0.0, 1.0, args.steps)
    lam = root_locus(_plant(setup, dist, args, args.phi), setup.structure(args.layout), ctrl, gains)
    rows = [[_cplx(z) for z in row[np.abs(row) <= args.radius]] for row in lam]
    obj = {
        **_describe(args, setup),
        "mean_flow": args.phi,
        "gain_factors": gains.tolist(),
        "layout_note": "eigenvalues[k] = [[re, im], ...] at gain_factors[k] x the controller's gains",
        "eigenvalues": rows,
    }
    lines = [f"gain {g:5.2f}: growth {row.real.max():+.4f}" for g, row in zip(gains, lam)]
    return emit(args, obj, "\n".join(lines))
