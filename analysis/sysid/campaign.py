"""Workflow-level steps of the system-identification stage (called by ``workflow/scripts/sysid_*.py``).

Until measured transfer functions of a full campaign exist, the workflow identifies *model-generated*
frequency responses with synthetic complex Gaussian noise of a stated level (``std = rel |g| + floor``):
the extended Hynes-Greitzer model of :mod:`analysis.model` plays the role of the rig, and its own poles and
zeros are the truth the identified ones are compared with.
"""

from __future__ import annotations

import warnings

import numpy as np

from analysis.sysid.fit import FitWarning, fit_frd
from analysis.rigdata.frd import FRD
from analysis.sysid.select import select_order


def g_poles_residues(lin, p: int, q: int):
    """Poles and residues of the model's complex-harmonic ``g_pq`` (modal form of ``lin.complex_siso``).

    Parameters
    ----------
    lin : analysis.model.LinearModel
        The linearised extended Hynes-Greitzer model at one operating point.
    p, q : int
        Measured harmonic (output) and AGV harmonic (input) of ``g_pq``.

    Returns
    -------
    poles : ndarray, shape (n,), complex
        Eigenvalues of the model, rotor frequencies (positive imaginary part: co-rotating).
    residues : ndarray, shape (n,), complex
        Residue of ``g_pq`` at each pole.
    d : complex
        Feedthrough of ``g_pq``.
    """
    A, b, c, d = lin.complex_siso(p, q)
    w, V = np.linalg.eig(A)
    r = (c @ V) * np.linalg.solve(V, b)
    return w, r, d


def dominant_pole(lin, p: int = 1, q: int = 1) -> complex:
    """The pole of ``g_pq`` with the largest resonance peak ``|r| / |Re p|`` - the first mode seen in g_11.

    Parameters
    ----------
    lin : analysis.model.LinearModel
        The linearised model at one operating point.
    p, q : int
        Measured and AGV harmonic of ``g_pq``.

    Returns
    -------
    complex
        The dominant pole, rotor frequencies.
    """
    w, r, _ = g_poles_residues(lin, p, q)
    return complex(w[np.argmax(np.abs(r) / np.abs(w.real))])


def model_frd(
    lin,
    omega,
    harmonics=(0, 1, 2, 3),
    *,
    noise_rel: float = 0.01,
    noise_floor: float = 1e-4,
    seed: int = 0,
    radius: float = 3.0,
    metadata: dict | None = None,
) -> FRD:
    """Model-generated FRD with synthetic noise; model poles/zeros of every ``g_jj`` in the metadata.

    Parameters
    ----------
    lin : analysis.model.LinearModel
        The linearised model at the operating point (plays the rig).
    omega : ndarray, shape (n_freq,)
        Frequencies, rotor frequencies (signed; positive = co-rotating).
    harmonics : sequence of int
        AGV and measured harmonics (a square transfer matrix).
    noise_rel, noise_floor : float
        ``std = noise_rel |g| + noise_floor max|g|`` (complex std, ``E|noise|^2 = std^2``).
    seed : int
        Seed of the noise.
    radius : float
        Poles and zeros with ``|s| <= radius`` (rotor frequencies) are stored.
    metadata : dict, optional
        Entries copied into the FRD's metadata (the operating point), before the noise description.

    Returns
    -------
    FRD
        ``response`` and ``std`` of shape (n_h, n_h, n_freq) (``n_h = len(harmonics)``); the metadata add
        ``noise``, ``harmonics``, units, ``model_truth`` (poles and zeros of every ``g_jj`` as ``[re, im]``) and
        ``model_dominant_g11_pole`` (None without harmonic 1).
    """
    G = lin.transfer_function(omega, outputs=tuple(harmonics), inputs=tuple(harmonics))
    rng = np.random.default_rng(seed)
    sd = noise_rel * np.abs(G) + noise_floor * np.abs(G).max()
    noise = sd * (rng.standard_normal(G.shape) + 1j * rng.standard_normal(G.shape)) / np.sqrt(2)
    meta = dict(metadata or {})
    meta.update(
        {
            "source": "extended Hynes-Greitzer model (analysis.model) + synthetic complex Gaussian noise",
            "noise": {"rel": noise_rel, "floor_rel_to_max": noise_floor, "seed": seed},
            "harmonics": list(harmonics),
            "std_definition": "complex total standard deviation sqrt(E|G_hat - G|^2)",
            "frequency_unit": "rotor frequencies (signed; + = co-rotating)",
            "input_unit": "rad (AGV deflection harmonics)",
        }
    )
    truth = {}
    for k, j in enumerate(harmonics):
        poles = lin.eigenvalues()
        zeros = lin.zeros(j, j)
        truth[str(j)] = {
            "poles": [[z.real, z.imag] for z in poles if abs(z) <= radius],
            "zeros": [[z.real, z.imag] for z in zeros if abs(z) <= radius],
        }
    meta["model_truth"] = truth
    d = dominant_pole(lin, 1, 1) if 1 in harmonics else None
    meta["model_dominant_g11_pole"] = None if d is None else [d.real, d.imag]
    return FRD(np.asarray(omega, float), G + noise, sd, meta)


def fit_diagonal(frd: FRD, orders=range(1, 11), *, channels=None) -> dict:
    """Order-selected SISO fits of the diagonal ``g_jj``; returns a JSON-friendly summary per channel.

    Each channel uses only its measured (finite) points. With fewer points than the smallest candidate
    order needs, the channel is reported as ``"insufficient data"`` instead of being fitted.

    Parameters
    ----------
    frd : FRD
        Transfer functions, ``response`` (n_out, n_in, n_freq), NaN where not measured; metadata
        ``harmonics`` names the channels (default 0, 1, ...).
    orders : iterable of int
        Candidate orders of :func:`analysis.sysid.select.select_order`.
    channels : sequence of int, optional
        Diagonal positions to fit (default all ``min(n_out, n_in)``).

    Returns
    -------
    dict
        ``{"g_jj": summary}`` with ``status`` (``"ok"``, ``"insufficient data"`` or ``"not fitted: ..."``) and
        ``n_points``; for ``"ok"`` also ``harmonic``, ``real``, ``order``, ``rule``, ``chi2_per_dof``,
        ``rms_relative``, ``poles``, ``pole_std``, ``zeros`` (``[re, im]``, rotor frequencies),
        ``selection_table`` and ``warnings``.
    """
    harm = frd.metadata.get("harmonics", list(range(frd.shape[0])))
    channels = channels if channels is not None else list(range(min(frd.shape)))
    out = {}
    for k in channels:
        w, g, sd = frd.channel(k, k)
        name = f"g_{harm[k]}{harm[k]}"
        # g_00 maps the real harmonic 0 to itself: g(-i w) = conj g(i w), so the negative-frequency points
        # repeat the positive ones; fit it as a real system on w > 0 (no double counting in chi^2)
        real = int(harm[k]) == 0 and w.size > 0 and _conjugate_symmetric(w, g)
        if real:
            keep = w > 0
            w, g, sd = w[keep], g[keep], None if sd is None else sd[keep]
        if w.size < 6:
            out[name] = {"status": "insufficient data", "n_points": int(w.size)}
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FitWarning)
            try:
                sel = select_order(w, g, orders, std=sd, real=real)
            except ValueError as exc:
                out[name] = {"status": f"not fitted: {exc}", "n_points": int(w.size)}
                continue
        res = sel.fit
        out[name] = {
            "status": "ok",
            "harmonic": int(harm[k]),
            "n_points": int(w.size),
            "real": bool(real),
            "order": sel.order,
            "rule": sel.rule,
            "chi2_per_dof": res.chi2_per_dof,
            "rms_relative": res.rms_relative,
            "poles": [[p.real, p.imag] for p in res.model.poles],
            "pole_std": None if res.pole_std is None else [[p.real, p.imag] for p in res.pole_std],
            "zeros": [[z.real, z.imag] for z in res.model.zeros(0, 0)],
            "selection_table": sel.table,
            "warnings": [str(c.message) for c in caught],
        }
    return out


def _conjugate_symmetric(w, g, rtol: float = 1e-6) -> bool:
    """Whether the points at -w are the conjugates of those at +w (a real channel measured at both signs)."""
    pos, neg = w[w > 0], -w[w < 0][::-1]
    if pos.size == 0 or pos.size != neg.size or not np.allclose(pos, neg, rtol=1e-9):
        return False
    gp, gn = g[w > 0], g[w < 0][::-1]
    return bool(np.all(np.abs(gn - np.conj(gp)) <= rtol * np.maximum(np.abs(gp), 1e-300)))


def basis_conditioning(orders, bases=("monomial", "chebyshev", "orthonormal"), seed: int = 7, decades: float = 3.0):
    """Condition numbers of the Levy step and of the worst SK step per basis and order (Fig. D.2, right).

    The test system is a seeded random real system with poles over ``decades`` decades, sampled at 200
    log-spaced frequencies; the SK iteration (Eqs. D.3-D.4) starts from Levy's ``a_0 = 1`` (Eq. D.2) and is not
    refined.

    Parameters
    ----------
    orders : sequence of int
        Model orders (number of poles).
    bases : sequence of str
        Bases of the SK polynomials (:data:`analysis.sysid.settings.BASES`).
    seed : int
        Seed of the test system of order ``n`` is ``seed + n``.
    decades : float
        Decades spanned by the test system's poles (and the frequencies).

    Returns
    -------
    dict
        ``{basis: (orders, levy, worst, iterations)}``: lists over the orders of the condition number of the
        Levy step, the largest condition number of any SK step, and the SK iterations to convergence (-1 if
        SK did not converge).
    """
    from analysis.sysid.synthetic import log_frequencies, random_system

    res = {}
    for b in bases:
        levy, worst, conv = [], [], []
        for n in orders:
            rng = np.random.default_rng(seed + n)
            m = random_system(rng, n, decades=decades, f_min=1e-1, real=True, n_real_poles=n % 2)
            w = log_frequencies(3e-2, 3 * 10 ** (decades - 1), 200)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                f = fit_frd(
                    w,
                    m.frequency_response(w),
                    n,
                    basis=b,
                    real=True,
                    refine=False,
                    start="levy",
                    sk_tol=1e-12,
                    pole_std=False,  # the SK history is all this reads
                )
            conds = [h["condition"] for h in f.sk_history]
            levy.append(conds[0])
            worst.append(max(conds))
            conv.append(f.sk_iterations if f.sk_converged else -1)
        res[b] = (list(orders), levy, worst, conv)
    return res


def plant_points(frd: FRD) -> np.ndarray:
    """Boolean mask (n_freq,) of the frequencies at which an FRD estimates the open-loop plant.

    Open-loop files: every frequency. Closed-loop files: only the frequencies of complete reference sets
    (:func:`analysis.processing.transfer.plant_frequency_mask`).

    Parameters
    ----------
    frd : FRD
        Processing output; its metadata ``controller`` (``"none"``: open loop) and ``reference_sets`` are read.

    Returns
    -------
    ndarray of bool, shape (n_freq,)
        True at the plant frequencies.
    """
    from analysis.processing.transfer import plant_frequency_mask

    return plant_frequency_mask(frd.frequency, frd.metadata)


def fit_common_denominator(frd: FRD, orders, *, input_index: int = 1, mask=None):
    """Order-selected common-denominator fit (Eq. D.9) of every input column measured with ``input_index``.

    The columns used are those whose outputs are all measured at every frequency where column
    ``input_index`` is (within ``mask``); all their channels share the poles, so each mode is identified
    from every transfer function in which it appears, not from g_11 alone.

    Parameters
    ----------
    frd : FRD
        Transfer functions, ``response`` and ``std`` (n_out, n_in, n_freq), NaN where not measured.
    orders : iterable of int
        Candidate orders of :func:`analysis.sysid.select.select_order`.
    input_index : int
        Position of the input column that must be among those fitted (harmonic 1's column).
    mask : ndarray of bool, shape (n_freq,), optional
        Frequencies allowed (:func:`plant_points`); default all.

    Returns
    -------
    dict
        ``status``, ``inputs`` (column indices), ``n_frequencies``, ``order``, ``chi2_per_dof``, ``poles``,
        ``pole_std``, ``selection_table`` - or ``status`` with the reason nothing was fitted.
        Poles in rotor frequencies, as ``[re, im]``.
    """
    G, S = frd.response, frd.std
    n_out, n_in, n_f = G.shape
    mask = np.ones(n_f, bool) if mask is None else np.asarray(mask, bool)
    base = mask & np.isfinite(G[:, input_index, :]).all(axis=0)
    if S is not None:
        base &= (np.isfinite(S[:, input_index, :]) & (S[:, input_index, :] > 0)).all(axis=0)
    cols = [
        j
        for j in range(n_in)
        if (
            np.isfinite(G[:, j, base]).all()
            and (S is None or (np.isfinite(S[:, j, base]).all() and (S[:, j, base] > 0).all()))
        )
    ]
    if input_index not in cols or base.sum() < 4:
        return {"status": "insufficient data", "n_frequencies": int(base.sum()), "inputs": cols}
    g = G[:, cols][..., base]
    sd = None if S is None else S[:, cols][..., base]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FitWarning)
        try:
            sel = select_order(frd.frequency[base], g, orders, std=sd)
        except ValueError as exc:
            return {"status": f"not fitted: {exc}", "n_frequencies": int(base.sum()), "inputs": cols}
    f = sel.fit
    return {
        "status": "ok",
        "inputs": cols,
        "n_frequencies": int(base.sum()),
        "order": sel.order,
        "rule": sel.rule,
        "chi2_per_dof": f.chi2_per_dof,
        "poles": [[p.real, p.imag] for p in f.model.poles],
        "pole_std": None if f.pole_std is None else [[p.real, p.imag] for p in f.pole_std],
        "selection_table": sel.table,
        "warnings": [str(c.message) for c in caught],
    }


def frd_distortion(meta: dict, model_cfg: dict):
    """The distortion of an FRD's operating point: from the metadata's measured distortion
    (:meth:`analysis.model.Distortion.from_run_row`, as processing writes it), else from the ``model.distortions``
    entry it names (hand-made files); None if neither is there.

    Parameters
    ----------
    meta : dict
        The FRD's metadata (``distortion_magnitude`` and the run-sheet distortion columns, or ``distortion``).
    model_cfg : dict
        Section ``model`` of the validated config; its ``distortions`` are read.

    Returns
    -------
    analysis.model.Distortion or None
        The inlet distortion of the operating point.
    """
    from analysis.model import Distortion

    if "distortion_magnitude" in meta:
        return Distortion.from_run_row(meta)
    if meta.get("distortion") in model_cfg["distortions"]:
        return Distortion.from_config(model_cfg["distortions"][meta["distortion"]])
    return None


def fit_campaign_frd(path, orders, model_cfg: dict, compressor_path: str, tolerance: float = 0.02):
    """Fit one measured FRD (processing output) and compare the identified first mode with the model's.

    Two fits: order-selected SISO fits of every diagonal ``g_jj`` (:func:`fit_diagonal`, open-loop
    points), and a common-denominator fit (:func:`fit_common_denominator`) of all input columns measured
    with harmonic 1 (at the plant frequencies of :func:`plant_points`; for closed-loop sets the indirect
    reference-set estimates of the open-loop plant, which is unstable below stall). The identified pole
    nearest the model's first mode (the largest resonance of g_11) is compared for each; the row also says
    whether the fit's own pole uncertainty (two standard errors) is within the tolerance, i.e. whether the
    data resolve the pole that finely at all (heavily damped modes close to another pole may not be).
    The model operating point is taken from the file's metadata (measured distortion, else the ``distortion``
    name of the model config: :func:`frd_distortion`; ``mean_flow``); a set simulated on a rig variant is
    fitted and listed, not compared (its compressor is not the design one).

    Parameters
    ----------
    path : str or Path
        FRD file (docs/frd-format.md) whose channels include harmonic 1.
    orders : iterable of int
        Candidate orders of the fits.
    model_cfg : dict
        Section ``model`` of the validated config (numerical settings and ``distortions``).
    compressor_path : str or Path
        Compressor file of the design model.
    tolerance : float
        Largest ``|identified - model|`` of the first-mode pole, rotor frequencies (the workflow passes
        ``sysid.fit.pole_tolerance``).

    Returns
    -------
    (dict, dict)
        The fit summaries (``metadata``, ``fits`` of :func:`fit_diagonal`, ``common_denominator`` of
        :func:`fit_common_denominator`) and one row of table_sysid_campaign_g11 (operating point, both fits'
        status, order, chi^2/dof, identified and model pole, distance, ``within_tolerance``,
        ``resolved_to_tolerance``).

    Raises
    ------
    ValueError
        Harmonic 1 is not a channel of the file.
    """
    from analysis.rigdata.frd import read_frd

    frd = read_frd(path)
    meta = frd.metadata
    harm = meta.get("harmonics", list(range(frd.shape[0])))
    if 1 not in harm:
        raise ValueError(f"{path}: expected harmonic 1 among the FRD channels {harm}")
    k1 = harm.index(1)
    mask = plant_points(frd)
    sub = FRD(frd.frequency[mask], frd.response[..., mask], None if frd.std is None else frd.std[..., mask], meta)
    fits = fit_diagonal(sub, orders) if mask.any() else {}
    mimo = fit_common_denominator(frd, orders, input_index=k1, mask=mask)
    row = {
        "opset": meta.get("opset", str(path)),
        "distortion": meta.get("distortion"),
        "mean_flow": meta.get("mean_flow"),
        "controller": meta.get("controller", "none"),
        "rig_variant": meta.get("rig_variant", "nominal"),
        "plant_frequencies": int(mask.sum()),
    }
    g11 = fits.get(f"g_{harm[k1]}{harm[k1]}", {"status": "no open-loop plant points"})
    row.update(
        {
            "status": g11.get("status", "no g_11 channel"),
            "n_points": g11.get("n_points"),
            "order": g11.get("order"),
            "chi2_per_dof": g11.get("chi2_per_dof"),
            "cd_status": mimo["status"],
            "cd_inputs": ",".join(f"h{harm[j]}" for j in mimo.get("inputs", [])),
            "cd_order": mimo.get("order"),
            "cd_chi2_per_dof": mimo.get("chi2_per_dof"),
        }
    )
    if row["rig_variant"] != "nominal":
        row["status"] = (
            f"{row['status']}; rig variant {row['rig_variant']}: not compared with the design model (table E.1)"
        )
    elif (distortion := frd_distortion(meta, model_cfg)) is not None:
        from analysis.model import Compressor, ModelSettings

        lin = ModelSettings.from_config(model_cfg).linear(
            Compressor.from_yaml(compressor_path), distortion, float(meta["mean_flow"])
        )
        m1 = dominant_pole(lin, 1, 1)
        row.update({"model_re": m1.real, "model_im": m1.imag})
        for tag, res in (("", g11), ("cd_", mimo)):
            if res.get("status") != "ok":
                continue
            p = np.array([complex(*x) for x in res["poles"]])
            j = int(np.argmin(np.abs(p - m1)))
            row.update(
                {
                    f"{tag}identified_re": p[j].real,
                    f"{tag}identified_im": p[j].imag,
                    f"{tag}distance": float(abs(p[j] - m1)),
                }
            )
            if res.get("pole_std"):
                row[f"{tag}pole_std"] = float(abs(complex(*res["pole_std"][j])))
        tag = "cd_" if "cd_distance" in row else ""
        best = row.get(f"{tag}distance")
        if best is not None:
            row["within_tolerance"] = bool(best <= tolerance)
            # whether the data determine the pole to the tolerance at all (two of its own standard errors)
            sd = row.get(f"{tag}pole_std")
            row["resolved_to_tolerance"] = None if sd is None else bool(2 * sd <= tolerance)
    return {
        "metadata": {k: v for k, v in meta.items() if k not in ("run_points", "reference_sets")},
        "fits": fits,
        "common_denominator": mimo,
    }, row


def paramid_from_frd(frd: FRD, compressor, harmonics=(0, 1, 2, 3), *, confidence: float = 0.95):
    """Parameter identification (App. E) from a measured uniform-flow FRD (processing output).

    The diagonal ``g_nn`` of the listed harmonics are fitted together (Eq. E.2) from the nominal
    parameters of ``compressor`` (the design values) at the file's mean flow; frequencies at which a
    harmonic was not measured are omitted, not filled.

    Parameters
    ----------
    frd : FRD
        Measured transfer functions; metadata ``distortion_magnitude`` must be 0 (uniform flow) and
        ``mean_flow`` gives the operating point.
    compressor : analysis.model.Compressor
        Design compressor (nominal xi_0 and the fixed quantities of the operating point).
    harmonics : sequence of int
        Harmonics ``n`` whose ``g_nn`` are fitted.
    confidence : float
        Confidence level of the reported intervals (``sysid.paramid.confidence``).

    Returns
    -------
    (ParameterEstimate, dict, ndarray, ndarray, ndarray)
        The estimate, xi_0, and the data used: ``omega`` (n_freq,), ``g`` and ``std`` (n_h, n_freq) with NaN
        where a harmonic was not measured.
    """
    from analysis.sysid.paramid import identify_parameters, nominal_parameters

    meta = frd.metadata
    if float(meta.get("distortion_magnitude", np.nan)) != 0.0:
        raise ValueError(
            f"frd: parameter identification uses uniform-flow transfer functions (App. E); this file has "
            f"distortion {meta.get('distortion')!r} of {meta.get('distortion_magnitude')} dynamic heads"
        )
    if "mean_flow" not in meta:
        raise ValueError("frd: metadata 'mean_flow' (the operating point) is missing")
    harm = [int(h) for h in meta.get("harmonics", range(min(frd.shape)))]
    absent = [n for n in harmonics if n not in harm]
    if absent:
        raise ValueError(f"harmonics: {absent} are not channels of the FRD (it has {harm})")
    idx = [harm.index(int(n)) for n in harmonics]
    g = np.stack([frd.response[k, k] for k in idx])
    if frd.std is None:
        raise ValueError("frd: parameter identification needs the STD of every point (Eq. E.2 weights)")
    sd = np.stack([frd.std[k, k] for k in idx])
    g = np.where(np.isfinite(g) & np.isfinite(sd) & (sd > 0), g, np.nan)
    keep = np.isfinite(g).any(axis=0)
    w, g, sd = frd.frequency[keep], g[:, keep], sd[:, keep]
    phi = float(meta["mean_flow"])
    xi0, fixed = nominal_parameters(compressor, phi)
    est = identify_parameters(w, list(harmonics), g, xi0, fixed, std=sd, confidence=confidence, missing="omit")
    return est, xi0, w, g, sd


def paramid_report(est, truth: dict | None, data: dict):
    """Table (rows truth, xi_0, xi, std, CI, z, inside) and JSON summary of a parameter identification.

    ``z`` is ``(xi - truth) / std``; ``truth inside CI`` says whether the truth lies in the reported interval.

    Parameters
    ----------
    est : analysis.sysid.paramid.ParameterEstimate
        The identification.
    truth : dict or None
        ``{name: value}`` of the parameters of the compressor simulated; None: no truth rows.
    data : dict
        Description of the data used (source, operating point, points per harmonic), stored under ``data``.

    Returns
    -------
    df : pandas.DataFrame
        Table E.1 (:meth:`~analysis.sysid.paramid.ParameterEstimate.table`), with the rows ``z`` and
        ``truth inside CI`` when ``truth`` is given.
    summary : dict
        ``xi0``, ``xi``, ``std``, ``ci``, ``confidence``, ``chi2``, ``dof``, ``chi2_per_dof``, ``success``,
        ``message``, ``data``; with ``truth``, also ``truth``, ``z``, ``truth_inside_ci`` and ``truth_joint``
        (:func:`truth_consistency`).
    """
    df = est.table(truth).astype(object)
    out = {
        "xi0": dict(zip(est.names, est.xi0.tolist())),
        "xi": est.as_dict(),
        "std": est.as_dict("std"),
        "ci": dict(zip(est.names, est.ci.tolist())),
        "confidence": est.confidence,
        "chi2": est.chi2,
        "dof": est.dof,
        "chi2_per_dof": est.chi2 / max(est.dof, 1),
        "success": est.success,
        "message": est.message,
        "data": data,
    }
    if truth is not None:
        z = [(est.xi[i] - truth[k]) / est.std[i] for i, k in enumerate(est.names)]
        inside = [bool(lo <= truth[k] <= hi) for k, (lo, hi) in zip(est.names, est.ci)]
        df.loc[len(df)] = ["z = (xi - truth)/std"] + [f"{v:+.2f}" for v in z]
        df.loc[len(df)] = ["truth inside CI"] + [str(b) for b in inside]
        out.update(
            {
                "truth": {k: float(truth[k]) for k in est.names},
                "z": dict(zip(est.names, z)),
                "truth_inside_ci": dict(zip(est.names, inside)),
                "truth_joint": truth_consistency(est, truth),
            }
        )
    return df, out


def truth_consistency(est, truth: dict) -> dict:
    """Joint test of the truth against the estimate: the Mahalanobis distance under the estimate's covariance.

    The per-parameter intervals of Table E.1 ignore that the parameters are estimated together: with nine
    correlated parameters, two truths just outside their 95 % intervals may or may not be a surprise. The joint
    statistic ``d^2 = (xi - truth)^T C^-1 (xi - truth)``, ``C = diag(std) R diag(std)`` (``R`` the estimate's
    correlation), is chi-square distributed with ``n_par`` degrees of freedom when the estimate is unbiased and its
    covariance right (linearised least squares, the data's STD correct); ``p_value`` is its upper tail.

    Parameters
    ----------
    est : analysis.sysid.paramid.ParameterEstimate
        The identification (``xi``, ``std``, ``correlation``, ``names``).
    truth : dict
        ``{name: value}`` for every name of ``est``.

    Returns
    -------
    dict
        ``chi2`` (``d^2``, dimensionless), ``dof`` (``n_par``, or the rank of ``R`` when a direction is not
        identified: the pseudo-inverse, as for ``C`` itself), ``p_value`` (probability of a larger ``d^2`` by
        chance).
    """
    from scipy.special import gammaincc

    d = (est.xi - np.array([truth[k] for k in est.names])) / est.std
    R = np.asarray(est.correlation, float)
    # the covariance is a pseudo-inverse (an unidentifiable direction has none): its rank is the test's dof
    d2 = float(d @ np.linalg.pinv(R, hermitian=True) @ d)
    n = int(np.linalg.matrix_rank(R, hermitian=True))
    return {"chi2": d2, "dof": n, "p_value": float(gammaincc(n / 2.0, d2 / 2.0))}
