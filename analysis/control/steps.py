"""Workflow steps of the control stage (thesis Chapter 5): paths in, products out; one function per rule.

Each ``control_<name>(job)`` is what rule ``control_<name>`` (``workflow/rules/control.smk``) runs through the light
runner (``python -m analysis.jobs analysis.control.steps:control_<name> <spec>``, no Snakemake import in the job):
``job`` is an :class:`analysis.jobs.Job` with the rule's ``input``, ``output``, ``params`` and ``log`` (built the
same way from Python and the tests). Every step builds the model's closed loop with
:meth:`~analysis.control.products.ControlSetup.from_config` from ``job.params.control`` (the ``control:`` keys of
``ControlSetup`` and the rule's own section, validated: defaults from ``control.schema.yaml``) and
``job.params.model`` (the model's numerical settings); writers from :mod:`analysis.report.io` (atomic). Progress
and the numbers worth a look go to the rule's log: the runner sends ``sys.stderr`` there, which the library
functions print their lines to (``log=sys.stderr``), and the logger ``analysis.control.steps``.
"""

from __future__ import annotations

import json
import logging
import sys
import time

import numpy as np
import pandas as pd

from analysis.config import load_yaml
from analysis.control.nonlinear import critical_amplitude
from analysis.control.products import (
    SETUP_KEYS,
    ControlSetup,
    fig_5_2,
    fig_5_5,
    lqg_controllers,
    offset_sweep,
    read_rig_runs,
    root_locus_data,
    table_5_1,
    table_5_2,
)
from analysis.control.saturation import saturated_stall_point
from analysis.jobs import run_parts
from analysis.model.figures import read_stall_points
from analysis.model.memo import memoised
from analysis.report.io import save_figure, write_json, write_table

log = logging.getLogger(__name__)

__all__ = [
    "control_products",
    "control_lqg_products",
    "control_critical_amplitude",
    "control_offset_sweep",
    "control_root_locus",
    "control_table_5_1",
    "control_table_5_2",
    "control_vane_limit",
]


def _setup(job) -> ControlSetup:
    """The closed loop of the job's ``params.control`` and ``params.model`` sections."""
    return ControlSetup.from_config(job.params.control, job.params.model)


# LQG designs of this process by plant and loop settings (_design_key), then distortion: Table 5.2 and Fig. 5.2 run
# in one job (rule control_table_5_2) and use the same design for the same distortion, designed once (issue 11)
_LQG_DESIGNS: dict = {}


def _design_key(job) -> str:
    """What an LQG design depends on: the ``control:`` keys of ``ControlSetup`` and the model's numerics (JSON)."""
    control = {k: v for k, v in job.params.control.items() if k in SETUP_KEYS}
    return json.dumps([control, job.params.model], sort_keys=True, default=str)


def _lqg_designs(job, setup: ControlSetup, distortions=None) -> tuple[dict, dict]:
    """:func:`lqg_controllers` of ``setup`` for ``distortions`` (None = all targets), each design made once per
    process for the same settings (:data:`_LQG_DESIGNS`); the same return value as ``lqg_controllers``."""
    if not setup.rig["control"].get("lqg"):
        return {}, {}
    from analysis.control.lqg import rig_lqg_settings

    designs = _LQG_DESIGNS.setdefault(_design_key(job), {})
    names = [d for d in rig_lqg_settings(setup.rig).targets if distortions is None or d in distortions]
    missing = [d for d in names if d not in designs]
    if missing:
        extra, summaries = lqg_controllers(setup, distortions=missing, log=sys.stderr)
        designs.update({d: (extra["LQG"][d], summaries[d]) for d in missing})
    return {"LQG": {d: designs[d][0] for d in names}}, {d: designs[d][1] for d in names}


def control_products(job) -> None:
    """Table 5.1, Fig. 5.5 and the two studies of section 5.4.1 in one job
    (:func:`analysis.jobs.run_parts`).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_products`` (``workflow/rules/control.smk``): ``params.model`` and ``params.parts`` with parts
        ``table_5_1``, ``root_locus``, ``critical_amplitude``, ``vane_limit`` (each run by
        ``control_<part>``, its ``control`` section the part's); the model's exact repeats solved once
        (:func:`analysis.model.memo.memoised`).
    """
    with memoised():
        run_parts(job, _PARTS)


def control_lqg_products(job) -> None:
    """Table 5.2 and Fig. 5.2 in one job (:func:`analysis.jobs.run_parts`): the products that use the rig's
    LQG designs, each design made once (:func:`_lqg_designs`).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_table_5_2`` (``workflow/rules/control.smk``): ``params.model`` and ``params.parts`` with parts
        ``table_5_2`` and ``offset_sweep`` (run by :func:`control_table_5_2`, :func:`control_offset_sweep`); the
        model's exact repeats solved once (:func:`analysis.model.memo.memoised`).
    """
    with memoised():
        run_parts(job, _LQG_PARTS)


def control_table_5_1(job) -> None:
    """Table 5.1, gains |k_pq| and spatial phases β_pq (deg) of the constant-gain controllers (+ errata variants).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_table_5_1``: ``params.control`` (``rig``: the rig file whose ``controllers`` and
        ``gain_scale`` give Table 5.1; ``extra_controllers``), ``params.model``; writes ``output.csv`` and the
        Markdown table beside it (``output.md``).
    """
    table = table_5_1(_setup(job).controllers)
    log.info("Table 5.1:\n%s", table.to_string())
    write_table(table, job.output.csv)


def control_table_5_2(job) -> None:
    """Table 5.2, closed-loop stall points of the model beside the thesis's measured ones and the rig's.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_table_5_2``: ``params.control`` (``table_5_2``: ``reference``, ``distortions``, ``rows``;
        the rig's LQG designs), ``params.model``; reads ``input.stall_points`` (the model's open-loop stall point
        φ per distortion), ``input.thesis_reference`` (the thesis's values, comparison columns only) and
        ``input.rig_stall`` (the processing stage's detected stall point per stall run). Writes ``output.csv``
        (and ``output.md``) and ``output.data`` (JSON: ``open_loop`` {distortion: φ}, ``rows`` of the table,
        ``lqg`` design summaries, ``seconds`` of the step).
    """
    t0 = time.perf_counter()
    setup = _setup(job)
    open_loop = {k: v["mean_flow"] for k, v in read_stall_points(job.input.stall_points).items()}
    reference = load_yaml(job.input.thesis_reference)
    extra, designs = _lqg_designs(job, setup)
    rig_runs = read_rig_runs(job.input.rig_stall)  # per stall run, the processing stage
    table = table_5_2(setup, open_loop, reference, extra_controllers=extra, log=sys.stderr, rig_runs=rig_runs)
    write_table(table, job.output.csv)
    write_json(
        {
            "open_loop": open_loop,
            "rows": table.to_dict(orient="records"),
            "lqg": designs,
            "seconds": time.perf_counter() - t0,
        },
        job.output.data,
    )


def control_root_locus(job) -> None:
    """Fig. 5.5, root loci of HF and DF for gains 0 → 100 % (the model's closed loop, just below its stall point).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_root_locus``: ``params.control`` (``root_locus``: ``distortion``, ``offset_pct`` (% of the
        open-loop stall point φ_stall), ``controllers``, ``layout``, ``n_gains``, ``window``), ``params.model``;
        reads ``input.stall_points``. Writes ``output.png`` and ``output.svg`` (the figure) and ``output.data``
        (CSV: the closed-loop eigenvalues per controller and gain fraction, in units of ω_r).
    """
    setup = _setup(job)
    fc = setup.cfg["root_locus"]
    point = read_stall_points(job.input.stall_points)[fc["distortion"]]
    phi = point["mean_flow"] * (1.0 + fc["offset_pct"] / 100.0)
    data = root_locus_data(setup, phi, fc["distortion"], fc["controllers"], fc["layout"], fc["n_gains"], fc["window"])
    title = (
        f"Fig. 5.5 — Root loci, gains 0 → 100 % ({fc['n_gains']} steps), {point['label']}, "
        f"$\\phi$ = {phi:.4f} ($\\phi_{{stall}}$ {fc['offset_pct']:+g} %)\n"
        f"XHG closed loop: servos, anti-alias filters, {setup.loop.delay_samples} sample delay at "
        f"T = {setup.loop.sample_period:.3f} r/u_w; x = HF, * = DF at 100 %, o = open loop (mode numbers)"
    )
    save_figure(fig_5_5(data, title), job.output.png)
    write_table(data, job.output.data, markdown=False)
    end = data[data["gain"] == 1.0].sort_values("real", ascending=False)
    log.info("least stable closed-loop eigenvalues at 100 %% gain:\n%s", end.groupby("controller").head(6).to_string())


def _sweep_controllers(setup: ControlSetup, names, extra: dict, distortion: str) -> dict:
    """The controllers of the offset sweep by name: the LQG design for ``distortion`` (``extra``) or a constant-gain
    controller of ``setup``; a name that is neither is left out (logged)."""
    ctrls = {}
    for c in names:
        if c in extra:
            ctrls[c] = extra[c][distortion]
        elif c in setup.controllers:
            ctrls[c] = setup.controllers[c]
        else:
            log.info("controller %s: not available, left out", c)
    return ctrls


def control_offset_sweep(job) -> None:
    """Fig. 5.2, closed-loop stall point against the sensor/actuator offset θ_o (rotated plant, Eqs. 5.7-5.8).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_offset_sweep``: ``params.control`` (``offset_sweep``: ``distortion``, ``controllers``,
        ``layout``, ``offsets_deg`` (deg, first and last), ``n_points``), ``params.model``; reads
        ``input.stall_points``. Writes ``output.png`` and ``output.svg`` (the figure) and ``output.data`` (CSV:
        the closed-loop stall point φ per controller and offset).
    """
    setup = _setup(job)
    fc = setup.cfg["offset_sweep"]
    points = read_stall_points(job.input.stall_points)
    open_loop = {k: v["mean_flow"] for k, v in points.items()}
    name = fc["distortion"]
    extra, _ = _lqg_designs(job, setup, distortions=[name])
    ctrls = _sweep_controllers(setup, fc["controllers"], extra, name)
    offsets = np.linspace(fc["offsets_deg"][0], fc["offsets_deg"][1], fc["n_points"])
    data = offset_sweep(setup, name, ctrls, offsets, fc["layout"], log=sys.stderr)
    title = (
        f"Fig. 5.2 — Closed-loop stall point vs sensor/actuator offset, {points[name]['label']} "
        f"(model, rotated plant Eq. 5.7)\ncontrollers designed/tuned at $\\theta_o$ = 0; dashed: open-loop stall point"
    )
    save_figure(fig_5_2(data, open_loop[name], title), job.output.png)
    write_table(data, job.output.data, markdown=False)


def control_critical_amplitude(job) -> None:
    """Section 5.4.1 (a), critical initial amplitude of the homogeneous model with the quadratic term of Eq. 5.10.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_critical_amplitude``: ``params.control`` (``critical_amplitude``: ``distortion``,
        ``offset_pct`` (% above the open-loop stall point), ``characteristics`` (``psi``/``psi_i``: whose
        curvature), ``rtol``, ``t_end`` (rotor time units)), ``params.model``; reads ``input.stall_points`` and
        ``input.thesis_reference`` (``critical_amplitude_5_4_1``, the comparison column). Writes ``output.csv``
        (and ``output.md``): per characteristic the critical peak face flow perturbation δφ, its first harmonic,
        the final bisection bracket and the least stable eigenvalue (ω_r).
    """
    setup = _setup(job)
    fc = setup.cfg["critical_amplitude"]
    point = read_stall_points(job.input.stall_points)[fc["distortion"]]
    reference = load_yaml(job.input.thesis_reference)
    phi = point["mean_flow"] * (1.0 + fc["offset_pct"] / 100.0)
    lin = setup.settings.linear(setup.compressor, setup.distortion(fc["distortion"]), phi)
    rows = []
    for ch in fc["characteristics"]:
        r = critical_amplitude(lin, characteristic=ch, rtol=float(fc["rtol"]), t_end=float(fc["t_end"]))
        log.info("%s", r)
        rows.append(
            {
                "distortion": point["label"],
                "mean_flow": r.mean_flow,
                "phi_stall": point["mean_flow"],
                "curvature_of": ch,
                "critical_peak_dphi": r.amplitude,
                "critical_first_harmonic": r.first_harmonic,
                "bracket_low": r.bracket[0],
                "bracket_high": r.bracket[1],
                "least_stable_eigenvalue": f"{r.eigenvalue.real:+.4f}{r.eigenvalue.imag:+.4f}i",
                "thesis": reference["critical_amplitude_5_4_1"],
                "method": r.method,
            }
        )
    write_table(pd.DataFrame(rows), job.output.csv)


def control_vane_limit(job) -> None:
    """Section 5.4.1 (b), closed-loop stall point with the AGV deflections γ limited (saturated loop).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``control_vane_limit``: ``params.control`` (``vane_limit``: ``distortions``, ``controllers``,
        ``layout``, ``limits_deg`` (deg), ``initial_amplitudes`` (peak face flow perturbation δφ),
        ``n_samples``), ``params.model``; reads ``input.stall_points``. Writes ``output.csv`` (and ``output.md``):
        per distortion, controller, limit and initial amplitude the saturated stall point φ beside the linear
        closed-loop and open-loop ones.
    """
    setup = _setup(job)
    fc = setup.cfg["vane_limit"]
    points = read_stall_points(job.input.stall_points)
    rows = []
    for dname in fc["distortions"]:
        open_loop = points[dname]["mean_flow"]
        for cname in fc["controllers"]:
            ctrl = setup.controller(cname)
            st = setup.structure(fc["layout"])
            linear = setup.stall(dname, ctrl).mean_flow
            solver = setup.settings.solver(setup.compressor, setup.distortion(dname))
            for lim in fc["limits_deg"]:
                for amp in fc["initial_amplitudes"]:
                    phi = saturated_stall_point(
                        solver, st, ctrl, np.deg2rad(lim), amp, linear, open_loop, n_samples=int(fc["n_samples"])
                    )
                    rows.append(
                        {
                            "distortion": dname,
                            "controller": cname,
                            "limit_deg": lim,
                            "initial_peak_dphi": amp,
                            "saturated_stall": phi,
                            "linear_closed_loop_stall": linear,
                            "open_loop_stall": open_loop,
                            "shift_from_linear": phi - linear,
                        }
                    )
                    log.info("%s", rows[-1])
    write_table(pd.DataFrame(rows), job.output.csv)


_PARTS = {
    "table_5_1": control_table_5_1,
    "root_locus": control_root_locus,
    "critical_amplitude": control_critical_amplitude,
    "vane_limit": control_vane_limit,
}
_LQG_PARTS = {"table_5_2": control_table_5_2, "offset_sweep": control_offset_sweep}
