"""Workflow steps of the sysid stage (thesis App. D, E): paths in, products out; one function per rule.

Each ``sysid_<name>(job)`` is what rule ``sysid_<name>`` (``workflow/rules/sysid.smk``) runs through the light runner
(``python -m analysis.jobs analysis.sysid.steps:sysid_<name> <spec>``, no Snakemake import in the job): ``job`` is an
:class:`analysis.jobs.Job` with the rule's ``input``, ``output``, ``params``, ``wildcards`` and ``log`` (built
the same way from Python and the tests). The science is in :mod:`analysis.sysid.campaign`
(fits, model FRDs, parameter identification), the figures in :mod:`analysis.sysid.figures`; the simulator's
ground truth is read only through :mod:`analysis.sysid.validation`. Numbers worth a look go to the log.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

from analysis.report.io import save_figure, write_json, write_table
from analysis.rigdata.frd import read_frd, write_frd

# Each step imports the science it runs inside its body: a job pays only for its own imports (the fit jobs need
# neither matplotlib, pandas, scipy.optimize nor the model; together about 4 s of CPU per job on the reference machine).

log = logging.getLogger(__name__)

__all__ = [
    "sysid_bases",
    "sysid_fit",
    "sysid_fit_campaign",
    "sysid_fit_opset",
    "sysid_model_frd",
    "sysid_paramid",
    "sysid_paramid_model",
    "sysid_pole_zero",
    "sysid_pole_zero_campaign",
]


def sysid_bases(job) -> None:
    """Figs. D.1 and D.2 (monomial vs Chebyshev bases) and measured SK conditioning.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_bases`` (``workflow/rules/sysid.smk``).
        ``params.bases`` is the validated ``sysid.bases`` (``orders``, ``seed``, ``decades``, ``max_degree``);
        outputs ``d1``, ``d2`` (figures) and ``data`` (basis_conditioning.csv).
    """
    import pandas as pd

    from analysis.sysid.campaign import basis_conditioning
    from analysis.sysid.figures import fig_D_1, fig_D_2

    cfg = job.params.bases
    cond = basis_conditioning(cfg["orders"], seed=cfg["seed"], decades=cfg["decades"])
    rows = []
    for b, (o, levy, worst, conv) in cond.items():
        for n, lv, wv, c in zip(o, levy, worst, conv):
            rows.append({"basis": b, "order": n, "levy_condition": lv, "worst_sk_condition": wv, "sk_iterations": c})
    df = pd.DataFrame(rows)
    log.info(df.to_string())
    write_table(df, job.output.data, markdown=False)
    save_figure(fig_D_1(cfg["max_degree"]), job.output.d1)
    save_figure(fig_D_2(cfg["max_degree"], {b: v[:3] for b, v in cond.items()}), job.output.d2)


def sysid_fit(job) -> None:
    """Order-selected fits of the diagonal transfer functions g_jj of one FRD file.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_fit`` (``workflow/rules/sysid.smk``).
        ``params.fit`` is ``sysid.fit`` (``orders``: the inclusive range of candidate orders).
    """
    from analysis.sysid.campaign import fit_diagonal

    lo, hi = job.params.fit["orders"]
    frd = read_frd(job.input[0])
    fits = fit_diagonal(frd, range(lo, hi + 1))
    for name, f in fits.items():
        log.info("%s %s %s %s", name, f["status"], f.get("order"), f.get("chi2_per_dof"))
    meta = {k: v for k, v in frd.metadata.items() if k != "model_truth"}
    write_json({"source": str(job.input[0]), "metadata": meta, "fits": fits}, job.output[0])


def sysid_fit_opset(job) -> None:
    """Fit one measured FRD of the campaign (a processing output); its g_11 pole vs the model's.

    One job per operating-point set, so the fits run in parallel and each starts as soon as its FRD exists;
    :func:`sysid_fit_campaign` gathers them.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_fit_opset`` (``workflow/rules/sysid.smk``): input ``frd``
        (the set's FRD file) and ``compressor``; ``params.fit`` is ``sysid.fit`` (``orders``, ``pole_tolerance`` in
        rotor frequencies), ``params.model`` the model section's numerical settings and ``distortions``. The
        output JSON holds ``frd`` (the input path), ``result`` (the fit summaries) and ``row`` (its row of
        table_sysid_campaign_g11) of :func:`analysis.sysid.campaign.fit_campaign_frd`.
    """
    from analysis.sysid.campaign import fit_campaign_frd

    P = job.params
    lo, hi = P.fit["orders"]
    path = job.input.frd
    res, row = fit_campaign_frd(path, range(lo, hi + 1), P.model, job.input.compressor, P.fit["pole_tolerance"])
    log.info("%s", row)
    write_json({"frd": path, "result": res, "row": row}, job.output[0])


#: columns of table_sysid_campaign_g11, in order
_CAMPAIGN_G11_COLUMNS = [
    "opset",
    "distortion",
    "mean_flow",
    "controller",
    "rig_variant",
    "plant_frequencies",
    "model_re",
    "model_im",
    "status",
    "n_points",
    "order",
    "chi2_per_dof",
    "identified_re",
    "identified_im",
    "pole_std",
    "distance",
    "cd_status",
    "cd_inputs",
    "cd_order",
    "cd_chi2_per_dof",
    "cd_identified_re",
    "cd_identified_im",
    "cd_pole_std",
    "cd_distance",
    "within_tolerance",
    "resolved_to_tolerance",
]


def sysid_fit_campaign(job) -> None:
    """Gather the fits of every measured FRD of the campaign (:func:`sysid_fit_opset`): table and JSON.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs and outputs of rule ``sysid_fit_campaign`` (``workflow/rules/sysid.smk``): input ``fits``, the
        per-set outputs of ``sysid_fit_opset`` in the order of their FRD paths; outputs ``csv`` (with ``.md``,
        table_sysid_campaign_g11) and ``json`` (``{frd path: fit summaries}``).
    """
    import pandas as pd

    results, rows = {}, []
    for path in job.input.fits:
        doc = json.loads(Path(path).read_text())
        results[doc["frd"]] = doc["result"]
        rows.append(doc["row"])
    df = pd.DataFrame(rows, columns=_CAMPAIGN_G11_COLUMNS)
    if df.empty:
        df.loc[0] = ["(no measured FRD files)"] + [np.nan] * (len(df.columns) - 1)
    write_table(df, job.output.csv)
    write_json(results, job.output.json)


def sysid_model_frd(job) -> None:
    """Model-generated FRD with synthetic noise at one operating point (stand-in for measurements).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_model_frd`` (``workflow/rules/sysid.smk``).
        ``params.synthetic`` is ``sysid.synthetic`` (``points``, ``frequency_range``, ``n_frequencies``,
        ``harmonics``, ``noise_rel``, ``noise_floor``, ``seed``), ``params.model`` the model section;
        ``wildcards.point`` names the operating point.
    """
    from analysis.model import Compressor, Distortion, ModelSettings
    from analysis.sysid.campaign import model_frd

    cfg, syn = job.params.model, job.params.synthetic
    point = job.wildcards.point
    pt = syn["points"][point]
    settings = ModelSettings.from_config(cfg)
    lin = settings.linear(
        Compressor.from_yaml(job.input.compressor),
        Distortion.from_config(cfg["distortions"][pt["distortion"]]),
        pt["mean_flow"],
    )
    lo, hi = syn["frequency_range"]
    w = np.geomspace(lo, hi, syn["n_frequencies"])
    omega = np.concatenate([-w[::-1], w])
    seed = int(syn["seed"]) + sorted(syn["points"]).index(point)
    frd = model_frd(
        lin,
        omega,
        syn["harmonics"],
        noise_rel=syn["noise_rel"],
        noise_floor=syn["noise_floor"],
        seed=seed,
        metadata={
            "point": point,
            "distortion": pt["distortion"],
            "mean_flow": pt["mean_flow"],
            "n_steady": settings.n_steady,
            "n_perturbation": settings.n_perturbation,
        },
    )
    log.info(f"{point}: dominant g_11 pole {frd.metadata['model_dominant_g11_pole']}")
    write_frd(job.output[0], frd)


def _log_truth_joint(summary: dict) -> None:
    """Log the joint test of the truth (:func:`analysis.sysid.campaign.truth_consistency`), when there is a truth."""
    j = summary.get("truth_joint")
    if j is not None:
        log.info(f"truth, jointly: d^2 = {j['chi2']:.2f} on {j['dof']} dof, p = {j['p_value']:.3f}")


def sysid_paramid(job) -> None:
    """Parameter identification (App. E) from the campaign's uniform-flow FRD - table E.1, Fig. E.1.

    The truth column is the simulator's ground truth (data/truth/<campaign>/<run>/truth.h5, group
    uniform_flow_parameters: the parameters of the compressor actually simulated); it is only compared with, never used by the fit.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_paramid`` (``workflow/rules/sysid.smk``).
        ``params.paramid`` is the validated ``sysid.paramid`` (``harmonics``, ``confidence``).
    """
    from analysis.model import Compressor
    from analysis.sysid.campaign import paramid_from_frd, paramid_report
    from analysis.sysid.figures import fig_E_1
    from analysis.sysid.paramid import uniform_flow_transfer_function
    from analysis.sysid.validation import uniform_flow_truth

    pc = job.params.paramid
    frd = read_frd(job.input.frd)
    comp = Compressor.from_yaml(job.input.compressor)
    H = list(pc["harmonics"])
    est, xi0, omega, g, sd = paramid_from_frd(frd, comp, H, confidence=pc["confidence"])
    truth = uniform_flow_truth(job.input.truth)
    if truth is None:
        log.info("truth: no truth files, or the runs disagree or carry no uniform_flow_parameters; no truth column")
    meta = frd.metadata
    df, summary = paramid_report(
        est,
        truth,
        {
            "source": f"campaign FRD {job.input.frd}",
            "opset": meta.get("opset"),
            "rig_variant": meta.get("rig_variant"),
            "mean_flow": meta.get("mean_flow"),
            "n_points": {f"g_{n}{n}": int((g[k] == g[k]).sum()) for k, n in enumerate(H)},
        },
    )
    log.info(df.to_string())
    log.info(f"chi2/dof = {summary['chi2_per_dof']:.3f}")
    _log_truth_joint(summary)
    write_table(df, job.output.csv)
    write_json(summary, job.output.data)
    phi = float(meta["mean_flow"])
    fig = fig_E_1(
        omega,
        H,
        g,
        sd,
        lambda ww: uniform_flow_transfer_function(ww, H, xi0, est.fixed),
        lambda ww: uniform_flow_transfer_function(ww, H, est.as_dict(), est.fixed),
        title=f"Fig. E.1 — uniform flow, φ = {phi:.3f}: measured (campaign {meta.get('opset')}), "
        "nominal ξ0 (dashed), identified ξ (solid)",
    )
    save_figure(fig, job.output.png)


def sysid_paramid_model(job, variant_compressor) -> None:
    """Parameter identification (App. E) on model-generated uniform-flow data (table/Fig. E.1 _model).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_paramid_model`` (``workflow/rules/sysid.smk``).
        ``params.paramid`` is the validated ``sysid.paramid`` (``mean_flow``, ``harmonics``,
        ``frequency_range``, ``n_frequencies``, ``noise_rel``, ``seed``, ``confidence``, ``rig_variant``),
        ``params.variant`` the rig variant's entry of ``simulation.rig_variants``.
    variant_compressor : callable
        ``variant_compressor(compressor, variants, name)`` -> the "true" compressor of a rig variant
        (:func:`analysis.rig.variants.variant_compressor`; passed in: sysid does not import the simulator).
    """
    from analysis.model import Compressor, Distortion, ModelSettings
    from analysis.sysid.campaign import paramid_report
    from analysis.sysid.figures import fig_E_1
    from analysis.sysid.paramid import identify_parameters, nominal_parameters, uniform_flow_transfer_function

    cfg, pc = job.params.model, job.params.paramid
    comp0 = Compressor.from_yaml(job.input.compressor)
    phi = pc["mean_flow"]
    comp_true = variant_compressor(comp0, job.params.variant, pc["rig_variant"])
    # the synthetic rig: the full XHG model (analysis.model) of the "true" compressor, uniform flow
    lin = ModelSettings.from_config(cfg).linear(comp_true, Distortion.uniform(), phi)
    H = list(pc["harmonics"])
    lo, hi = pc["frequency_range"]
    w = np.geomspace(lo, hi, pc["n_frequencies"])
    omega = np.concatenate([-w[::-1], w])
    G = lin.transfer_function(omega, outputs=tuple(H), inputs=tuple(H))
    g0 = np.array([G[k, k] for k in range(len(H))])
    rng = np.random.default_rng(pc["seed"])
    sd = pc["noise_rel"] * np.abs(g0)
    g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)

    xi0, fixed = nominal_parameters(comp0, phi)
    truth, _ = nominal_parameters(comp_true, phi)
    est = identify_parameters(omega, H, g, xi0, fixed, std=sd, confidence=pc["confidence"])
    df, summary = paramid_report(
        est,
        truth,
        {
            "source": f"analysis.model XHG, uniform flow, rig variant {pc['rig_variant']}",
            "noise_rel": pc["noise_rel"],
            "seed": pc["seed"],
            "mean_flow": phi,
        },
    )
    log.info(df.to_string())
    _log_truth_joint(summary)
    write_table(df, job.output.csv)
    write_json(summary, job.output.data)
    fig = fig_E_1(
        omega,
        H,
        g,
        sd,
        lambda ww: uniform_flow_transfer_function(ww, H, xi0, fixed),
        lambda ww: uniform_flow_transfer_function(ww, H, est.as_dict(), fixed),
        title=f"Fig. E.1 (model-generated data) — uniform flow, φ = {phi:.3f}: full XHG model of the 'true' compressor "
        f"{pc['rig_variant']} with {100 * pc['noise_rel']:g} % noise, nominal ξ0 (dashed), identified ξ (solid)",
    )
    save_figure(fig, job.output.png)


def sysid_pole_zero(job) -> None:
    """Fig. 4.22 (identified vs model pole-zero maps of g_jj) and the g_11 pole table.

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_pole_zero`` (``workflow/rules/sysid.smk``).
        ``params.figure`` is the validated ``sysid.figure_4_22`` (``point``, ``radius`` in rotor
        frequencies), ``params.fit`` is ``sysid.fit`` (``pole_tolerance``).
    """
    import pandas as pd

    from analysis.sysid.figures import fig_pole_zero

    P = job.params
    tol = P.fit["pole_tolerance"]
    c = lambda a: np.array([x[0] + 1j * x[1] for x in a], dtype=complex)  # noqa: E731
    rows, read = [], {}  # read: the FRD metadata and fits of each point (the figure's point is drawn from them)
    for point, frd_path, fit_path in zip(P.points, job.input.frds, job.input.fits):
        meta = read_frd(frd_path).metadata
        fits = json.loads(Path(fit_path).read_text())["fits"]
        read[point] = (meta, fits)
        g11 = fits.get("g_11", {})
        if g11.get("status") != "ok" or meta.get("model_dominant_g11_pole") is None:
            rows.append({"point": point, "mean_flow": meta.get("mean_flow"), "status": g11.get("status", "missing")})
            continue
        m1 = complex(*meta["model_dominant_g11_pole"])
        p = c(g11["poles"])
        j = int(np.argmin(np.abs(p - m1)))
        sd = g11["pole_std"][j] if g11.get("pole_std") else [np.nan, np.nan]
        rows.append(
            {
                "point": point,
                "mean_flow": meta.get("mean_flow"),
                "status": "ok",
                "order": g11["order"],
                "chi2_per_dof": g11["chi2_per_dof"],
                "model_re": m1.real,
                "model_im": m1.imag,
                "identified_re": p[j].real,
                "identified_im": p[j].imag,
                "std_re": sd[0],
                "std_im": sd[1],
                "distance": abs(p[j] - m1),
                "within_tolerance": bool(abs(p[j] - m1) <= tol),
            }
        )
    df = pd.DataFrame(rows)
    log.info(df.to_string())
    write_table(df, job.output.csv)

    meta, fits = read[P.figure["point"]]
    panels = []
    for j in meta["harmonics"]:
        truth = meta["model_truth"][str(j)]
        f = fits.get(f"g_{j}{j}", {})
        ok = f.get("status") == "ok"
        panels.append(
            {
                "title": f"g_{j}{j}: identified order {f.get('order', '-')}, χ²/dof "
                f"{f.get('chi2_per_dof', float('nan')):.2f}",
                "model_poles": c(truth["poles"]),
                "model_zeros": c(truth["zeros"]),
                "fit_poles": c(f["poles"]) if ok else [],
                "fit_zeros": c(f["zeros"]) if ok else [],
            }
        )
    noise = meta["noise"]
    title = (
        f"Fig. 4.22 (model-generated data) — pole-zero maps of g_jj, φ = {meta['mean_flow']:.3f}, {meta['distortion']}; "
        f"grey: XHG model, red: identified from model-generated data with {100 * noise['rel']:g} % noise"
    )
    save_figure(fig_pole_zero(panels, radius=P.figure["radius"], title=title), job.output.png)


def sysid_pole_zero_campaign(job) -> None:
    """Fig. 4.22 from the campaign - identified pole-zero maps of the measured g_jj beside the model's.

    The operating-point set is the processing stage's main open-loop set nearest phi = 0.5 (the thesis's
    Fig. 4.18-4.22 point); its diagonal fits come from sysid_fit_campaign (data/sysid/campaign_fits.json).

    Parameters
    ----------
    job : analysis.jobs.Job
        The inputs, outputs and params of rule ``sysid_pole_zero_campaign`` (``workflow/rules/sysid.smk``).
        ``params.figure`` is the validated ``sysid.figure_4_22`` (``radius``), ``params.opset`` the
        operating-point set shown, ``params.model`` the model section.
    """
    from analysis.model import Compressor, ModelSettings
    from analysis.sysid.campaign import frd_distortion
    from analysis.sysid.figures import fig_pole_zero

    P = job.params
    radius = P.figure["radius"]
    c = lambda a: np.array([x[0] + 1j * x[1] for x in a], dtype=complex)  # noqa: E731
    results = json.loads(Path(job.input.fits).read_text())
    match = [r for r in results.values() if r["metadata"].get("opset") == P.opset]
    if not match:
        raise ValueError(
            f"{job.input.fits}: no fit of the operating-point set {P.opset!r}; "
            f"fitted sets: {sorted(r['metadata'].get('opset') for r in results.values())}"
        )
    res = match[0]
    meta = res["metadata"]
    distortion = frd_distortion(meta, P.model)
    if distortion is None:
        raise ValueError(
            f"{job.input.fits}: operating-point set {P.opset!r} names no distortion the model config "
            f"knows (metadata distortion {meta.get('distortion')!r})"
        )
    lin = ModelSettings.from_config(P.model).linear(
        Compressor.from_yaml(job.input.compressor), distortion, float(meta["mean_flow"])
    )
    poles = lin.eigenvalues()
    panels = []
    for j in meta.get("harmonics", [0, 1, 2, 3]):
        f = res["fits"].get(f"g_{j}{j}", {})
        ok = f.get("status") == "ok"
        label = (
            f"identified order {f['order']}, χ²/dof {f['chi2_per_dof']:.2f}, {f['n_points']} points"
            if ok
            else f"not identified: {f.get('status', 'no data')} ({f.get('n_points', 0)} points)"
        )
        zeros = lin.zeros(j, j)
        panels.append(
            {
                "title": f"g_{j}{j}: {label}",
                "model_poles": poles[np.abs(poles) <= radius],
                "model_zeros": zeros[np.abs(zeros) <= radius],
                "fit_poles": c(f["poles"]) if ok else [],
                "fit_zeros": c(f["zeros"]) if ok else [],
            }
        )
        log.info(panels[-1]["title"])
    title = (
        f"Fig. 4.22 — pole-zero maps of g_jj, φ = {float(meta['mean_flow']):.3f}, {meta['distortion']} "
        f"({meta.get('flow_label', '')}); grey: XHG model, red: identified from the campaign's measured g_jj"
    )
    save_figure(fig_pole_zero(panels, radius=radius, title=title), job.output.png)
