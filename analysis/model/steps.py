"""Workflow steps of the model stage (thesis Chapter 3): paths in, products out; one function per rule.

Each ``model_<name>(job)`` is what rule ``model_<name>`` (``workflow/rules/model.smk``) runs through the light runner
(``python -m analysis.jobs analysis.model.steps:model_<name> <spec>``, no Snakemake import in the job): ``job`` is an
:class:`analysis.jobs.Job` with the rule's ``input``, ``output``, ``params``, ``wildcards`` and ``log`` (built
the same way from Python and the tests). The model at a point is built by
:class:`~analysis.model.settings.ModelSettings` from the ``model:`` config section; figures come from
:mod:`analysis.model.figures`, writers from :mod:`analysis.report.io` (atomic). Progress and the numbers
worth a look go to the log (logger ``analysis.model.steps``).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd


from analysis.config import load_yaml
from analysis.jobs import run_parts
from analysis.model.choices import interpretation_choices
from analysis.model.compressor import Compressor
from analysis.model.convergence import harmonic_convergence
from analysis.model.distortion import Distortion
from analysis.model.memo import memoised
from analysis.model.figures import (
    characteristics_data,
    characteristics_plot,
    eigenvalue_map_data,
    eigenvalue_map_plot,
    extent_sweep_plot,
    mode_shapes_data,
    mode_shapes_plot,
    pole_zero_data,
    pole_zero_plot,
    read_stall_points,
    slope_data,
    slope_plot,
    speed_line_plot,
    stall_point_record,
    table_3_2,
    table_4_1,
    thesis_comparison,
    travelling_wave_data,
    travelling_wave_plot,
    zero_sweep_plot,
)
from analysis.model.settings import ModelSettings
from analysis.model.sweeps import (
    distortions_from_config,
    extent_sweep,
    flow_sweep,
    peak_pressure_loss,
    sign_changes,
    speed_line,
)
from analysis.report.io import save_figure, write_json, write_table

log = logging.getLogger(__name__)

__all__ = [
    "model_products",
    "model_characteristics",
    "model_choices",
    "model_convergence",
    "model_eigenvalue_map",
    "model_extent_sweep",
    "model_mode_shapes",
    "model_pole_zero",
    "model_speed_lines",
    "model_stall_points",
    "model_table_3_2",
    "model_table_4_1",
    "model_thesis_comparison",
    "model_travelling_wave",
    "model_zero_sweep",
]


def model_products(job) -> None:
    """All figures and tables of the model stage in one job (:func:`analysis.jobs.run_parts`): Figs. 3.2-3.8, 4.7-4.11, 5.1,
    Tables 3.2, 4.1, the interpretation choices and the harmonic convergence.

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``model_products`` (``workflow/rules/model.smk``): ``params.model`` and ``params.parts`` with parts
        ``characteristics``, ``eigenvalue_map``, ``mode_shapes``, ``extent_sweep``, ``zero_sweep``,
        ``travelling_wave``, ``pole_zero``, ``speed_lines``, ``table_3_2``, ``table_4_1``, ``choices``,
        ``convergence`` (each run by ``model_<part>``). The parts solve the same operating points and stall points
        more than once (the stall point of a distortion: speed lines, choices, convergence; the figures at a
        stall point): each exact repeat is solved once (:func:`analysis.model.memo.memoised`).
    """
    with memoised():
        run_parts(job, {**_FIGURE_STEPS, **_TABLE_STEPS})


def model_characteristics(job) -> None:
    """Fig. 3.2, the compressor characteristics psi, psi_i and d psi / d gamma.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_characteristics`` (``workflow/rules/model.smk``).
    """
    fc = job.params.figure
    compressor = Compressor.from_yaml(job.input.compressor)
    data = characteristics_data(compressor, fc["flow_range"], fc["n_points"])
    save_figure(characteristics_plot(data, compressor.measured_range), job.output.png)


def model_choices(job) -> None:
    """How the thesis's open interpretation choices move Table 4.1 and the §4.2.1 eigenvalues.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_choices`` (``workflow/rules/model.smk``).
    """
    cfg = job.params.model
    settings = ModelSettings.from_config(cfg)
    base = {
        "n_steady": settings.n_steady,
        "n_perturbation": settings.n_perturbation,
        "max_harmonic": settings.max_harmonic,
    }
    table = interpretation_choices(
        Compressor.from_yaml(job.input.compressor), distortions_from_config(cfg["distortions"]), base=base
    )
    write_table(table, job.output.csv, floatfmt=".4f")


def model_convergence(job) -> None:
    """Eigenvalues and stall point versus harmonic counts (thesis §3.3.3).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_convergence`` (``workflow/rules/model.smk``).
    """
    cfg = job.params.model
    conv = job.params.convergence
    dist = distortions_from_config(cfg["distortions"])[conv["distortion"]]
    table = harmonic_convergence(
        Compressor.from_yaml(job.input.compressor), dist, conv["mean_flow"], ladder=[tuple(x) for x in conv["ladder"]]
    )
    write_table(table, job.output.csv, floatfmt=".6g")


def model_eigenvalue_map(job) -> None:
    """Figs. 3.3 and 4.9, eigenvalues of the marginally stable system with mode numbers.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_eigenvalue_map`` (``workflow/rules/model.smk``).
    """
    cfg, fc = job.params.model, job.params.figure
    name = fc["distortion"]
    point = read_stall_points(job.input.stall_points)[name]
    compressor = Compressor.from_yaml(job.input.compressor)
    lin = ModelSettings.from_config(cfg).linear(
        compressor, Distortion.from_config(cfg["distortions"][name]), point["mean_flow"]
    )
    data = eigenvalue_map_data(lin, fc["radius"])
    for fig_id, number in (("fig_3_3", "3.3"), ("fig_4_9", "4.9")):
        title = (
            f"Fig. {number} — Eigenvalues of the marginally stable system, {point['label']}\n"
            f"($\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}; only $|\\lambda|$ < {fc['radius']:g} $\\omega_r$ shown)"
        )
        save_figure(
            eigenvalue_map_plot(data, fc["radius"], title=title, max_number=fc["max_mode_number"]),
            getattr(job.output, fig_id),
        )


def model_extent_sweep(job) -> None:
    """Fig. 3.7, most unstable pole and dominant zero of g11 versus distortion extent.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_extent_sweep`` (``workflow/rules/model.smk``).
    """
    cfg, fc = job.params.model, job.params.figure
    dist = cfg["distortions"][fc["distortion"]]
    compressor = Compressor.from_yaml(job.input.compressor)
    sweep = extent_sweep(
        compressor,
        dist["magnitude"],
        fc["mean_flow"],
        np.linspace(*fc["extents_deg"], fc["n_points"]),
        center_deg=dist["center_deg"],
        settings=ModelSettings.from_config(cfg),
    )
    x_max, re_max = sweep.maximum("pole")
    log.info(
        f"pole crosses at {sweep.crossings('pole')} deg, max Re = {re_max:.4f} at {x_max:.1f} deg; "
        f"zero crosses at {sweep.crossings('zero')} deg"
    )
    title = (
        f"Fig. 3.7 — Effect of distortion extent on the most unstable pole and dominant zero\n"
        f"$\\tilde\\phi_{{s0}}$ = {fc['mean_flow']:g}, {dist['magnitude']:g} dynamic head distortion"
    )
    save_figure(extent_sweep_plot(sweep, title=title), job.output.png)
    write_table(sweep.to_frame(), job.output.data, markdown=False)
    write_json(
        {
            "mean_flow": fc["mean_flow"],
            "magnitude_dynamic_heads": dist["magnitude"],
            "pole_crossings_deg": sweep.crossings("pole"),
            "zero_crossings_deg": sweep.crossings("zero"),
            "pole_max_deg": x_max,
            "pole_max_real": re_max,
        },
        job.output.summary,
    )


def model_mode_shapes(job) -> None:
    """Figs. 3.4-3.6, mode shapes and harmonic contributions at neutral stability, one figure per distortion.

    The figures are drawn in one job (they share the imports and matplotlib's first-drawing set-up); each is the
    model at its distortion's stall point (:func:`_mode_shape_figure`).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_mode_shapes`` (``workflow/rules/model.smk``): outputs
        ``<fig>`` (PNG, SVG beside) and ``<fig>_content`` (CSV) for each ``<fig>`` of ``params.distortions``.
    """
    cfg = job.params.model
    points = read_stall_points(job.input.stall_points)
    compressor = Compressor.from_yaml(job.input.compressor)
    settings = ModelSettings.from_config(cfg)
    for fig_id, name in job.params.distortions.items():
        distortion = Distortion.from_config(cfg["distortions"][name])
        lin = settings.linear(compressor, distortion, points[name]["mean_flow"])
        _mode_shape_figure(job, fig_id, points[name], distortion, lin)


def _mode_shape_figure(job, fig_id: str, point: dict, distortion: Distortion, lin) -> None:
    """One of Figs. 3.4-3.6 (PNG, SVG) and its harmonic-content CSV, from the state space at the stall point."""
    number = fig_id.removeprefix("fig_").replace("_", ".")
    shapes, content = mode_shapes_data(lin, job.params.modes, n_harmonics_shown=job.params.harmonics)
    title = (
        f"Fig. {number} — Mode shapes at the compressor face (left; solid real, dashed imaginary part) and "
        f"harmonic contribution (right)\n{point['label']}, neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}"
    )
    save_figure(mode_shapes_plot(shapes, content, distortion, title=title), getattr(job.output, fig_id))
    write_table(content, getattr(job.output, f"{fig_id}_content"), markdown=False)


def model_pole_zero(job) -> None:
    """Fig. 5.1, poles and transmission zeros at phi_stall - 1 %.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_pole_zero`` (``workflow/rules/model.smk``).
    """
    cfg, fc, offset = job.params.model, job.params.figure, job.params.offset
    name = fc["distortion"]
    point = read_stall_points(job.input.stall_points)[name]
    mean_flow = point["mean_flow"] * (1.0 + offset)
    settings = ModelSettings.from_config(cfg)
    lin = settings.linear(
        Compressor.from_yaml(job.input.compressor), Distortion.from_config(cfg["distortions"][name]), mean_flow
    )
    data = pole_zero_data(lin, fc["harmonics"], fc["plot_radius"])
    poles = data[data["kind"] == "pole"]
    inside = int(np.sum((np.hypot(poles["real"], poles["imag"]) < min(fc["radii"])) & (poles["imag"] >= 0)))
    log.info(f"phi = {mean_flow:.5f}: {inside} modes (Im >= 0) inside {min(fc['radii']):g} omega_r")
    harm = ", ".join(str(h) for h in fc["harmonics"])
    title = (
        f"Fig. 5.1 — Poles and transmission zeros at $\\phi_{{stall}}$ {100 * offset:+g} % "
        f"($\\tilde\\phi_{{s0}}$ = {mean_flow:.4f}), {point['label']}\n"
        f"AGV harmonics {harm} → measured harmonics {harm}; {settings.n_steady}/{settings.n_perturbation} harmonics; "
        f"{inside} modes inside {min(fc['radii']):g} $\\omega_r$"
    )
    save_figure(pole_zero_plot(data, fc["radii"], title=title), job.output.png)
    write_table(data.assign(mean_flow=mean_flow), job.output.data, markdown=False)


def model_speed_lines(job) -> None:
    """Figs. 4.7 and 4.8 (model speed lines) and the loss of peak pressure rise (§4.1.2).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_speed_lines`` (``workflow/rules/model.smk``).
    """
    cfg, fc = job.params.model, job.params.figure
    settings = ModelSettings.from_config(cfg)
    compressor = Compressor.from_yaml(job.input.compressor)
    flows = np.linspace(*fc["mean_flow_range"], fc["n_points"])
    reference = fc["reference"]
    names = [reference] + [n for n in fc["figures"].values() if n != reference]
    lines = {
        n: speed_line(compressor, Distortion.from_config(cfg["distortions"][n]), flows, settings=settings)
        for n in names
    }
    loss = peak_pressure_loss(lines, reference)
    log.info(loss.to_string())
    for fig_id, name in fc["figures"].items():
        row = loss[loss["distortion"] == name].iloc[0]
        number = fig_id.removeprefix("fig_").replace("_", ".")
        title = (
            f"Fig. {number} — Compressor performance line, {lines[name].label} (XHG model)\n"
            f"peak pressure rise loss {row['loss_area_pct']:.1f} % (area-avg.) / {row['loss_mass_pct']:.1f} % "
            f"(mass-avg.), stalling flow +{row['stall_increase_pct']:.1f} %"
        )
        save_figure(
            speed_line_plot({reference: lines[reference], name: lines[name]}, title=title), getattr(job.output, fig_id)
        )
    write_table(loss, job.output.loss)
    frame = pd.concat([ln.to_frame().assign(distortion=n) for n, ln in lines.items()], ignore_index=True)
    write_table(frame, job.output.data, markdown=False)


def model_stall_points(job) -> None:
    """Stall points (neutral stability) of every configured distortion -> JSON (Table 4.1).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_stall_points`` (``workflow/rules/model.smk``).
    """
    cfg = job.params.model
    settings = ModelSettings.from_config(cfg)
    compressor = Compressor.from_yaml(job.input.compressor)
    records = {}
    for name, distortion in distortions_from_config(cfg["distortions"]).items():
        t0 = time.perf_counter()
        sp = settings.stall_point(compressor, distortion)
        records[name] = stall_point_record(sp, distortion, seconds=time.perf_counter() - t0, radius=3.0)
        log.info(
            f"{name}: phi_stall = {sp.mean_flow:.5f}, lambda = {sp.eigenvalue:.4f}, "
            f"{sp.evaluations} operating points, {records[name]['seconds']:.3f} s"
        )
    write_json(
        {"compressor": compressor.name, "settings": dataclasses.asdict(settings), "stall_points": records},
        job.output[0],
    )


def model_table_3_2(job) -> None:
    """Table 3.2, the compressor model parameters (from the Compressor object).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_table_3_2`` (``workflow/rules/model.smk``).
    """
    compressor = Compressor.from_yaml(job.input.compressor)
    write_table(table_3_2(compressor), job.output.csv, floatfmt=".6g")


def model_table_4_1(job) -> None:
    """Table 4.1, open-loop stalling flow coefficients (model; experiment = thesis values).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_table_4_1`` (``workflow/rules/model.smk``).
    """
    points = read_stall_points(job.input.stall_points)
    reference = load_yaml(job.input.thesis_reference, what="thesis reference file")
    df = table_4_1(
        {k: p["mean_flow"] for k, p in points.items()},
        {k: p["label"] for k, p in points.items()},
        reference["table_4_1_experiment_stall"],
        reference=job.params.reference,
    )
    write_table(df, job.output.csv)


def model_thesis_comparison(job) -> None:
    """Thesis versus stallscope (Table 4.1 XHG, lambda_0..3 of §4.2.1, and other model numbers).

    Thesis numbers come from config/thesis_reference.yaml (reference data, never used in a computation).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_thesis_comparison`` (``workflow/rules/model.smk``).
    """
    ref = load_yaml(job.input.thesis_reference, what="thesis reference file")
    points = read_stall_points(job.input.stall_points)
    neutral = job.params.neutral
    rows = []
    xhg = ref["table_4_1_xhg_stall"]
    for name, value in xhg.items():
        rows.append((f"Table 4.1 XHG phi_stall, {points[name]['label']}", value, points[name]["mean_flow"]))
    for name, value in ref.get("stall_increase_pct_4_1_2", {}).items():
        rows.append(
            (
                f"Table 4.1 XHG stall increase vs uniform [%], {points[name]['label']}",
                value,
                100 * (points[name]["mean_flow"] / points["uniform"]["mean_flow"] - 1),
            )
        )
    modes = {m["number"]: m["eigenvalue"] for m in points[neutral]["modes"] if m["number"] >= 0}
    for key, (re, im) in ref["eigenvalues_4_2_1"].items():
        n = int(key.removeprefix("lambda"))
        rows.append((f"§4.2.1 lambda_{n} real part [omega_r]", re, modes[n].real))
        rows.append((f"§4.2.1 lambda_{n} imaginary part [omega_r]", im, modes[n].imag))
    zeros = pd.read_csv(job.input.zero_sweep)
    crossings = [(n, v, "§3.7") for n, v in ref.get("nonminimum_phase_crossing", {}).items()]
    crossings += [(n, v, "Table 6.1") for n, v in ref.get("nonminimum_phase_crossing_table_6_1", {}).items()]
    for name, value, source in crossings:
        z = zeros[zeros["distortion"] == name].sort_values("mean_flow")
        cross = sign_changes(z["mean_flow"], z["zero_real"])
        rows.append(
            (
                f"{source} dominant zero non-minimum phase below phi, {points[name]['label']}",
                value,
                cross[-1] if cross.size else float("nan"),
            )
        )
    ext = json.loads(Path(job.input.extent_sweep).read_text())
    cross = ext["pole_crossings_deg"]
    fig37 = ref.get("fig_3_7_extent_deg", {})
    if len(cross) >= 2 and fig37:
        rows += [
            ("§3.7 Fig 3.7 pole unstable from extent [deg]", fig37["unstable_from"], cross[0]),
            ("§3.7 Fig 3.7 pole unstable up to extent [deg]", fig37["unstable_to"], cross[-1]),
            ("§3.7 Fig 3.7 most unstable extent [deg]", fig37["most_unstable"], ext["pole_max_deg"]),
        ]
    loss = pd.read_csv(job.input.peak_loss).set_index("distortion")
    for name, value in ref.get("peak_pressure_loss_xhg_pct", {}).items():
        for avg in ("area", "mass"):
            rows.append(
                (
                    f"§4.1.2 XHG peak pressure rise loss [%], {avg}-averaged p_t1, {points[name]['label']}",
                    value,
                    loss.loc[name, f"loss_{avg}_pct"],
                )
            )
    if "modes_within_2_omega_r_5_1" in ref:
        pz = pd.read_csv(job.input.pole_zero)
        poles = pz[(pz["kind"] == "pole") & (pz["imag"] >= 0)]
        rows.append(
            (
                "§5.2.1 Fig 5.1 modes inside the 2 omega_r circle",
                ref["modes_within_2_omega_r_5_1"],
                int(((poles["real"] ** 2 + poles["imag"] ** 2) < 4.0).sum()),
            )
        )
    df = thesis_comparison(rows)
    log.info(df.to_string())
    write_table(df, job.output.csv)


def model_travelling_wave(job) -> None:
    """Figs. 4.10 and 4.11, first-mode travelling wave and the slope around the annulus.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_travelling_wave`` (``workflow/rules/model.smk``).
    """
    cfg, fc = job.params.model, job.params.figure
    name = fc["distortion"]
    point = read_stall_points(job.input.stall_points)[name]
    distortion = Distortion.from_config(cfg["distortions"][name])
    compressor = Compressor.from_yaml(job.input.compressor)
    lin = ModelSettings.from_config(cfg).linear(compressor, distortion, point["mean_flow"])
    wave = travelling_wave_data(lin, fc["mode"], fc["n_snapshots"], station=fc["station"])
    where = "hot-wire station $x_m$" if fc["station"] == "measurement" else "compressor face"
    title = (
        f"Fig. 4.10 — Velocity perturbations and envelope around the annulus, mode {fc['mode']}, {point['label']}\n"
        f"(neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f}, flow at the {where}, Eq. 4.7)"
    )
    save_figure(travelling_wave_plot(wave, distortion, title=title), job.output.fig_4_10)
    title = (
        f"Fig. 4.11 — Slope $\\partial\\psi/\\partial\\phi$ around the annulus at $\\phi_s(\\theta)$ "
        f"(compressor face), {point['label']}\n(neutral stability $\\tilde\\phi_{{s0}}$ = {point['mean_flow']:.4f})"
    )
    save_figure(slope_plot(slope_data(lin.steady), distortion, envelope=wave, title=title), job.output.fig_4_11)


def model_zero_sweep(job) -> None:
    """Fig. 3.8, real part of the dominant zero of g11 versus mean flow for several distortions.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``model_zero_sweep`` (``workflow/rules/model.smk``).
    """
    cfg, fc = job.params.model, job.params.figure
    settings = ModelSettings.from_config(cfg)
    compressor = Compressor.from_yaml(job.input.compressor)
    points = read_stall_points(job.input.stall_points)
    flows = np.linspace(*fc["mean_flow_range"], fc["n_points"])
    sweeps = {
        name: flow_sweep(compressor, Distortion.from_config(cfg["distortions"][name]), flows, settings=settings)
        for name in job.params.distortions
    }
    for name, sw in sweeps.items():
        log.info(f"{name}: dominant zero crosses the imaginary axis at phi = {sw.crossings('zero')}")
    title = (
        "Fig. 3.8 — Real part of the dominant zero of $g_{11}$ versus $\\tilde\\phi_{s0}$\n"
        "(120° distortions; zero seeded in the band "
        f"{settings.zero_band[0]:g}–{settings.zero_band[1]:g} $\\omega_r$ and tracked)"
    )
    save_figure(
        zero_sweep_plot(sweeps, {k: points[k]["mean_flow"] for k in sweeps if k in points}, title=title), job.output.png
    )
    frame = pd.concat([sw.to_frame().assign(distortion=name) for name, sw in sweeps.items()], ignore_index=True)
    write_table(frame, job.output.data, markdown=False)


_FIGURE_STEPS = {
    "characteristics": model_characteristics,
    "eigenvalue_map": model_eigenvalue_map,
    "mode_shapes": model_mode_shapes,
    "extent_sweep": model_extent_sweep,
    "zero_sweep": model_zero_sweep,
    "travelling_wave": model_travelling_wave,
    "pole_zero": model_pole_zero,
    "speed_lines": model_speed_lines,
}
_TABLE_STEPS = {
    "table_3_2": model_table_3_2,
    "table_4_1": model_table_4_1,
    "choices": model_choices,
    "convergence": model_convergence,
}
