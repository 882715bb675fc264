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
from analysis.sysid.frd import FRD
from analysis.sysid.select import select_order


def g_poles_residues(lin, p: int, q: int):
    """Poles and residues of the model's complex-harmonic ``g_pq`` (modal form of ``lin.complex_siso``)."""
    A, b, c, d = lin.complex_siso(p, q)
    w, V = np.linalg.eig(A)
    r = (c @ V) * np.linalg.solve(V, b)
    return w, r, d


def dominant_pole(lin, p: int = 1, q: int = 1) -> complex:
    """The pole of ``g_pq`` with the largest resonance peak ``|r| / |Re p|`` - the first mode seen in g_11."""
    w, r, _ = g_poles_residues(lin, p, q)
    return complex(w[np.argmax(np.abs(r) / np.abs(w.real))])


def model_frd(lin, omega, harmonics=(0, 1, 2, 3), *, noise_rel: float = 0.01, noise_floor: float = 1e-4,
              seed: int = 0, radius: float = 3.0, metadata: dict | None = None) -> FRD:
    """Model-generated FRD with synthetic noise; model poles/zeros of every ``g_jj`` in the metadata.

    Parameters
    ----------
    lin : analysis.model.LinearModel
    omega : ndarray, shape (n_freq,)
        Rotor frequencies.
    harmonics : sequence of int
        AGV and measured harmonics (a square transfer matrix).
    noise_rel, noise_floor : float
        ``std = noise_rel |g| + noise_floor max|g|`` (complex std, ``E|noise|^2 = std^2``).
    seed : int
        Seed of the noise.
    radius : float
        Poles and zeros with ``|s| <= radius`` are stored.
    """
    G = lin.transfer_function(omega, outputs=tuple(harmonics), inputs=tuple(harmonics))
    rng = np.random.default_rng(seed)
    sd = noise_rel * np.abs(G) + noise_floor * np.abs(G).max()
    noise = sd * (rng.standard_normal(G.shape) + 1j * rng.standard_normal(G.shape)) / np.sqrt(2)
    meta = dict(metadata or {})
    meta.update({
        "source": "extended Hynes-Greitzer model (analysis.model) + synthetic complex Gaussian noise",
        "noise": {"rel": noise_rel, "floor_rel_to_max": noise_floor, "seed": seed},
        "harmonics": list(harmonics),
        "std_definition": "complex total standard deviation sqrt(E|G_hat - G|^2)",
        "frequency_unit": "rotor frequencies (signed; + = co-rotating)",
        "input_unit": "rad (AGV deflection harmonics)",
    })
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
    """
    harm = frd.metadata.get("harmonics", list(range(frd.shape[0])))
    channels = channels if channels is not None else list(range(min(frd.shape)))
    out = {}
    for k in channels:
        w, g, sd = frd.channel(k, k)
        name = f"g_{harm[k]}{harm[k]}"
        if w.size < 6:
            out[name] = {"status": "insufficient data", "n_points": int(w.size)}
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FitWarning)
            try:
                sel = select_order(w, g, orders, std=sd)
            except ValueError as exc:
                out[name] = {"status": f"not fitted: {exc}", "n_points": int(w.size)}
                continue
        res = sel.fit
        out[name] = {
            "status": "ok",
            "harmonic": int(harm[k]),
            "n_points": int(w.size),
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


def basis_conditioning(orders, bases=("monomial", "chebyshev", "orthonormal"), seed: int = 7, decades: float = 3.0):
    """Condition numbers of the Levy step and of the worst SK step per basis and order (Fig. D.2, right).

    The test system is a seeded random real system with poles over ``decades`` decades, sampled at 200
    log-spaced frequencies; the SK iteration starts from Levy's ``a_0 = 1`` and is not refined.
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
                f = fit_frd(w, m.frequency_response(w), n, basis=b, real=True, refine=False, start="levy",
                            sk_tol=1e-12)
            conds = [h["condition"] for h in f.sk_history]
            levy.append(conds[0])
            worst.append(max(conds))
            conv.append(f.sk_iterations if f.sk_converged else -1)
        res[b] = (list(orders), levy, worst, conv)
    return res


def fit_campaign_frd(path, orders, model_cfg: dict, compressor_path: str, tolerance: float = 0.02):
    """Fit one measured FRD (processing output) and compare the g_11 dominant pole with the model's.

    The model operating point is taken from the file's metadata (``distortion`` name of the model config,
    ``mean_flow``); open-loop files only (a closed-loop FRD has the controller's poles too).

    Returns
    -------
    (dict, dict)
        The per-channel fit summary and one table row.
    """
    from analysis.sysid.frd import read_frd

    frd = read_frd(path)
    meta = frd.metadata
    fits = fit_diagonal(frd, orders)
    harm = meta.get("harmonics", list(range(frd.shape[0])))
    row = {"opset": meta.get("opset", str(path)), "distortion": meta.get("distortion"),
           "mean_flow": meta.get("mean_flow"), "controller": meta.get("controller", "none")}
    g11 = fits.get(f"g_{harm[1]}{harm[1]}" if len(harm) > 1 else "g_11", {})
    row.update({"status": g11.get("status", "no g_11 channel"), "n_points": g11.get("n_points"),
                "order": g11.get("order"), "chi2_per_dof": g11.get("chi2_per_dof")})
    if g11.get("status") == "ok" and row["controller"] in ("none", None) and meta.get("distortion") in model_cfg.get("distortions", {}):
        from analysis.model import Compressor, Distortion
        from analysis.model.sweeps import ModelSettings

        lin = ModelSettings.from_config(model_cfg).linear(
            Compressor.from_yaml(compressor_path), Distortion.from_config(model_cfg["distortions"][meta["distortion"]]),
            float(meta["mean_flow"]))
        m1 = dominant_pole(lin, 1, 1)
        p = np.array([complex(*x) for x in g11["poles"]])
        j = int(np.argmin(np.abs(p - m1)))
        row.update({"model_re": m1.real, "model_im": m1.imag, "identified_re": p[j].real, "identified_im": p[j].imag,
                    "distance": float(abs(p[j] - m1)), "within_tolerance": bool(abs(p[j] - m1) <= tolerance)})
    return {"metadata": {k: v for k, v in meta.items() if k != "run_points"}, "fits": fits}, row
