"""Ground-truth recovery of the processing stage (simulated campaigns only).

This module, the tests and nothing else read ``data/truth``: the analysis never does. It compares
* King's-law velocities with the simulator's true law over the calibrated range (1 % RMS target);
* the first-mode frequency from the harmonic-1 PSD with the model's first mode (0.02 omega_r target);
* the phase speed of harmonic 1 before stall with the model's first-mode frequency (0.03 omega_r target);
* every transfer-function point with |G| above -40 dB with the truth (95 % within 2.5 reported STDs);
* for a closed-loop run, the direct spectral u -> y estimate and the indirect (reference) estimate.

Transfer-function truth: the model driven by the actual 12-vane pattern, i.e. ``G_real(i w) M_v`` applied to
the vane wave, divided by the input harmonic of the piecewise-constant pattern — what an ideal analysis of
this rig measures. The continuum ``g_pq`` of the truth tree is also reported; they differ by the coupling of
the vane pattern's aliased harmonics (11, 13, ...) through the distortion (a few per cent, §4.4).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

from analysis.report.render import precompile

log = logging.getLogger(__name__)

__all__ = [
    "effective_truth_tf",
    "effective_truth_mimo",
    "closed_loop_mimo_recovery",
    "kings_recovery",
    "tf_recovery",
    "write_recovery_report",
    "render_recovery_page",
]


def _truth(truth_dir, run_id):
    from analysis.rigdata.truth import read_truth

    return read_truth(Path(truth_dir) / run_id / "truth.h5")


# the datasets of a truth file the transfer-function truth reads (effective_truth_tf / _mimo, the continuum g_pq)
TF_TRUTH = ("model/A", "model/Bz", "model/C", "model/Dz", "instruments/vane_coefficient_matrix", "excitation/g_pq")


def _truth_datasets(truth_dir, run_id, names=TF_TRUTH) -> dict:
    """Some numeric datasets of a run's truth file, nested as :func:`analysis.rigdata.truth.read_truth` returns them.

    A few of a truth file's ~35 datasets, with the values ``read_truth`` gives (``dataset[()]``: an array, a numpy
    scalar for a scalar dataset): what a per-run comparison needs, at a fraction of reading the whole tree. Read
    through h5py's low-level interface (one dataset open and one read into an array of its type and shape), a third
    of the high-level ``File`` / ``Group`` lookups' cost for the ~600 runs of a campaign; a non-numeric dataset is
    read the high-level way. Every top-level group is present (empty unless named), so ``"controller" in tr``
    answers as for the whole tree; a named dataset the file lacks is left out.
    """
    import h5py

    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_fclose_degree(h5py.h5f.CLOSE_STRONG)  # closing the file closes its datasets (as h5py.File does)
    fid = h5py.h5f.open(str(Path(truth_dir) / run_id / "truth.h5").encode(), h5py.h5f.ACC_RDONLY, fapl=fapl)
    try:
        tr: dict = {k.decode(): {} for k in h5py.h5g.open(fid, b"/")}
        for name in names:
            group, key = name.split("/")
            try:
                ds = h5py.h5d.open(fid, name.encode())
            except KeyError:  # not in this file (e.g. no excitation of a noise run)
                continue
            if ds.dtype.kind not in "biufc":
                tr[group][key] = h5py.Dataset(ds)[()]
                continue
            x = np.empty(ds.shape, ds.dtype)
            if x.size:
                ds.read(h5py.h5s.ALL, h5py.h5s.ALL, x)
            tr[group][key] = x[()] if x.ndim == 0 else x
    finally:
        fid.close()
    return tr


def effective_truth_tf(tr: dict, signed_omega, q: int, direction: str, vane_angles_deg, n_out: int = 4) -> np.ndarray:
    """Truth g_pq (p = 0..n_out-1) for a travelling vane wave of harmonic q at one or more signed frequencies.

    ``signed_omega`` in rotor frequencies (negative = counter-rotating). Several frequencies are solved as one
    stack (the same LAPACK solve per frequency: the same numbers as one call per frequency).

    Parameters
    ----------
    tr : dict
        The run's truth tree (:func:`analysis.rigdata.truth.read_truth`): ``model`` (``A``, ``Bz``, ``C``, ``Dz`` of
        the simulated plant) and ``instruments.vane_coefficient_matrix`` (12 vanes -> input coefficients).
    signed_omega : float or array, shape (n_freq,)
        Frequency, rotor frequencies (sign = direction of the wave, Eq. 3.75).
    q : int
        Input harmonic of the vane wave.
    direction : str
        ``"co"`` or ``"counter"`` (not used: the sign of ``signed_omega`` carries it).
    vane_angles_deg : array, shape (12,)
        Vane angles, deg.
    n_out : int
        Output harmonics 0..n_out-1.

    Returns
    -------
    complex ndarray, shape (n_out,) or (n_freq, n_out)
        ``g_pq`` for p = 0..n_out-1: output harmonic p over the input harmonic q of the vane pattern (per
        frequency for an array ``signed_omega``).
    """
    from analysis import fourier

    A, Bz = np.asarray(tr["model"]["A"]), np.asarray(tr["model"]["Bz"])
    C, Dz = np.asarray(tr["model"]["C"]), np.asarray(tr["model"]["Dz"])
    Mv = np.asarray(tr["instruments"]["vane_coefficient_matrix"])
    th = np.deg2rad(np.asarray(vane_angles_deg, float))
    # vane wave cos(q theta - w t) (w signed; w < 0 counter-rotating): its e^{i w t} component per vane
    v = fourier.synthesis_matrix(q, th) @ fourier.wave_phasor(q, q)
    c = Mv @ v  # real-layout complex amplitudes of the input coefficients
    w = np.asarray(signed_omega, float)
    x = np.linalg.solve((1j * w)[..., None, None] * np.eye(A.shape[0]) - A, Bz @ c)  # (n_freq,) n_states
    y = (C @ x if w.ndim == 0 else (C @ x[..., None])[..., 0]) + Dz @ c
    yh = fourier.to_complex_harmonics(y[..., : fourier.n_coefficients(n_out - 1)])
    uh = fourier.to_complex_harmonics(c[: fourier.n_coefficients(n_out - 1)])
    return yh / uh[q]


def effective_truth_mimo(tr: dict, signed_omega: float, vane_angles_deg, n_out: int = 4) -> np.ndarray:
    """Truth of the augmented matrix ``G_aug(i w)`` (n_out, 2 n_out - 1), inputs ``[u0, u1..u3, conj u1..u3]``.

    As :func:`effective_truth_tf`, driven by the 12-vane pattern of every input channel: harmonic 0, each
    harmonic's wave with ``u_q ~ e^{i w t}`` (the ``g_pq`` column) and the opposite wave (``u_q ~ e^{-i w t}``,
    whose conjugate ``conj u_q`` is at ``+w``: the ``g_pq*`` column, Eq. C.5).

    Parameters
    ----------
    tr : dict
        The run's truth tree (:func:`analysis.rigdata.truth.read_truth`): ``model`` (``A``, ``Bz``, ``C``, ``Dz`` of
        the simulated plant) and ``instruments.vane_coefficient_matrix`` (12 vanes -> input coefficients).
    signed_omega : float
        Frequency, rotor frequencies.
    vane_angles_deg : array, shape (12,)
        Vane angles, deg.
    n_out : int
        Harmonics 0..n_out-1 of inputs and outputs.

    Returns
    -------
    complex ndarray, shape (n_out, 2 n_out - 1)
        ``G_aug(i w)``, outputs by augmented inputs.
    """
    from analysis import fourier

    A, Bz = np.asarray(tr["model"]["A"]), np.asarray(tr["model"]["Bz"])
    C, Dz = np.asarray(tr["model"]["C"]), np.asarray(tr["model"]["Dz"])
    Mv = np.asarray(tr["instruments"]["vane_coefficient_matrix"])
    th = np.deg2rad(np.asarray(vane_angles_deg, float))
    S = fourier.synthesis_matrix(n_out - 1, th)  # (n_vanes, 2 n_out - 1)
    pats = (
        [S @ fourier.wave_phasor(n_out - 1, 0)]
        + [S @ fourier.wave_phasor(n_out - 1, q) for q in range(1, n_out)]
        + [S @ fourier.wave_phasor(n_out - 1, q, -1) for q in range(1, n_out)]
    )
    nc = fourier.n_coefficients(n_out - 1)
    Ys, Zs = [], []
    for v in pats:
        c = Mv @ v
        x = np.linalg.solve(1j * signed_omega * np.eye(A.shape[0]) - A, Bz @ c)
        y = C @ x + Dz @ c
        Ys.append(fourier.to_complex_harmonics(y[:nc]))
        uh = fourier.to_complex_harmonics(c[:nc])
        uc = np.conj(fourier.to_complex_harmonics(np.conj(c[:nc])))
        Zs.append(np.concatenate([uh, uc[1:]]))
    return np.stack(Ys, axis=1) @ np.linalg.inv(np.stack(Zs, axis=1))


def closed_loop_mimo_recovery(
    frd_paths, truth_dir, interim_dir, *, threshold_db: float = -40.0, k_std: float = 2.5
) -> list[dict]:
    """Closed-loop reference sets: MIMO indirect ``G2 G1^-1`` and direct H1 vs truth, side by side.

    For every reference set (FRD metadata ``reference_sets``, one entry per signed frequency) and every entry
    of the augmented matrix with |truth| above ``threshold_db``: relative error and |error| / reported STD of
    both estimates; ``g_11`` separately.

    Parameters
    ----------
    frd_paths : list of path
        FRD files (NPZ) of closed-loop operating points.
    truth_dir : path
        The simulated campaign's truth folder (``<run>/truth.h5``).
    interim_dir : path
        Interim files (``<run>.h5``: the vane angles).
    threshold_db : float
        Entries with |truth| below this (dB) are left out.
    k_std : float
        Reported-STD multiple counted as "within".

    Returns
    -------
    list of dict
        One per reference set: opset, frequency (rotor frequencies), run ids, ``cond_G1``, fractions within
        ``k_std``, median relative errors of both estimates, ``g11`` and every strong ``entries``.
    """
    from analysis.processing.ingest import read_vane_angles
    from analysis.rigdata.frd import read_frd

    out = []
    for path in frd_paths:
        frd = read_frd(path)
        for rs in frd.metadata.get("reference_sets", []):
            rid = rs["run_ids"][0]
            tr = _truth_datasets(truth_dir, rid)
            vanes = read_vane_angles(Path(interim_dir) / f"{rid}.h5")
            w = float(rs["frequency"])
            T = effective_truth_mimo(tr, w, vanes)
            G = np.array([[complex(*z) for z in row] for row in rs["G_augmented"]])
            S = np.asarray(rs["G_augmented_std"], float)
            Gd = np.array([[complex(*z) for z in row] for row in rs["G_direct_augmented"]])
            Sd = np.asarray(rs["G_direct_augmented_std"], float)
            strong = 20 * np.log10(np.abs(T)) > threshold_db
            ei, ed = np.abs(G - T), np.abs(Gd - T)
            zi, zd = ei / S, ed / Sd
            ri, rd = ei / np.abs(T), ed / np.abs(T)
            entries = [
                {
                    "p": int(p),
                    "j": int(j),
                    "truth": [T[p, j].real, T[p, j].imag],
                    "truth_db": float(20 * np.log10(abs(T[p, j]))),
                    "indirect": [G[p, j].real, G[p, j].imag],
                    "indirect_std": float(S[p, j]),
                    "z_indirect": float(zi[p, j]),
                    "rel_error_indirect": float(ri[p, j]),
                    "direct": [Gd[p, j].real, Gd[p, j].imag],
                    "direct_std": float(Sd[p, j]),
                    "z_direct": float(zd[p, j]),
                    "rel_error_direct": float(rd[p, j]),
                }
                for p, j in zip(*np.nonzero(strong))
            ]
            n = int(strong.sum())
            out.append(
                {
                    "opset": Path(path).stem,
                    "frequency": w,
                    "run_ids": rs["run_ids"],
                    "cond_G1": rs["cond_G1"],
                    "n_strong": n,
                    "threshold_db": threshold_db,
                    "k_std": k_std,
                    "indirect_fraction_within": float(np.mean(zi[strong] <= k_std)) if n else float("nan"),
                    "direct_fraction_within": float(np.mean(zd[strong] <= k_std)) if n else float("nan"),
                    "indirect_median_rel_error": float(np.median(ri[strong])) if n else float("nan"),
                    "direct_median_rel_error": float(np.median(rd[strong])) if n else float("nan"),
                    "indirect_max_z": float(np.max(zi[strong])) if n else float("nan"),
                    "direct_median_z": float(np.median(zd[strong])) if n else float("nan"),
                    "g11": {
                        "truth": [T[1, 1].real, T[1, 1].imag],
                        "indirect": [G[1, 1].real, G[1, 1].imag],
                        "indirect_std": float(S[1, 1]),
                        "rel_error_indirect": float(ri[1, 1]),
                        "z_indirect": float(zi[1, 1]),
                        "direct": [Gd[1, 1].real, Gd[1, 1].imag],
                        "direct_std": float(Sd[1, 1]),
                        "rel_error_direct": float(rd[1, 1]),
                        "z_direct": float(zd[1, 1]),
                    },
                    "entries": entries,
                }
            )
    return out


def kings_recovery(calibration_json, truth_dir, run_id: str, n_points: int = 200) -> dict:
    """Velocity error of each wire's fitted King's law vs the true law over the calibrated range.

    Both laws are evaluated at the reference temperature (the fitted law acts on temperature-normalised
    voltages): for true velocities on a grid spanning ``[u_min, u_max]`` the true voltage is inverted with
    the fit. ``wire`` in the result is the wire's index (0..15); the page shows it numbered from 1, as the flags.

    Parameters
    ----------
    calibration_json : path
        The calibration (:func:`analysis.processing.pipeline.save_calibration`).
    truth_dir : path
        The truth folder.
    run_id : str
        A run whose truth holds the true ``kings_law`` (A, B, n per wire).
    n_points : int
        Velocities on the grid.

    Returns
    -------
    dict
        ``wires``: per wire ``wire``, ``ok`` and either ``reason`` or ``rms_pct`` / ``max_pct`` (velocity error,
        %) and ``n_fit`` / ``n_true``; ``rms_pct_max`` the worst RMS error, %.
    """
    from analysis.processing.calibration import kings_velocity
    from analysis.processing.pipeline import load_calibration

    tr = _truth(truth_dir, run_id)
    k = tr["kings_law"]
    out = []
    for f in load_calibration(calibration_json):
        if not f.ok:
            out.append({"wire": f.wire, "ok": False, "reason": f.reason})
            continue
        U = np.linspace(f.u_min, f.u_max, n_points)
        E = np.sqrt(k["A"][f.wire] + k["B"][f.wire] * U ** k["n"][f.wire])
        err = kings_velocity(E, f.A, f.B, f.n) / U - 1
        out.append(
            {
                "wire": f.wire,
                "ok": True,
                "rms_pct": float(100 * np.sqrt(np.mean(err**2))),
                "max_pct": float(100 * np.max(np.abs(err))),
                "n_fit": f.n,
                "n_true": float(k["n"][f.wire]),
            }
        )
    return {"wires": out, "rms_pct_max": max((w["rms_pct"] for w in out if w["ok"]), default=float("nan"))}


def tf_recovery(
    frd_paths,
    truth_dir,
    interim_dir,
    *,
    threshold_db: float = -40.0,
    k_std: float = 2.5,
    frequency_bands: tuple = (0.5, 1.0, 2.0),
) -> dict:
    """Compare every measured point of every FRD with its truth (the run's own truth tree).

    Parameters
    ----------
    frd_paths : list of path
        FRD files (NPZ) with ``run_points`` metadata.
    truth_dir : path
        The truth folder.
    interim_dir : path
        Interim files (the vane angles).
    threshold_db : float
        Points with |truth| below this (dB) are not counted.
    k_std : float
        Reported-STD multiple counted as "within".
    frequency_bands : sequence of float
        Edges of the bands of ``|frequency|`` (omega_r) of ``std_calibration_by_band``, increasing.

    Returns
    -------
    dict
        ``points`` (measured, std, truth, truth_db, z = |error| / std, separable, degraded per point),
        ``n_strong``, ``n_within``, ``fraction_within`` (separable, not degraded points above the threshold),
        ``threshold_db``, ``k_std``, ``n_flagged_not_separable``, ``n_flagged_within``; ``std_calibration`` of
        those points, ``std_calibration_by_opset`` and ``std_calibration_by_band`` (:func:`std_calibration`; a
        band ``"lo-hi"`` in omega_r of ``|frequency|``, the last one open).
    """
    from analysis.processing.ingest import read_vane_angles
    from analysis.rigdata.frd import read_frd

    points = []
    for path in frd_paths:
        frd = read_frd(path)
        if frd.frequency.size == 0:
            continue
        for rp in frd.metadata.get("run_points", []):
            rid = rp["run_id"]
            tr = _truth_datasets(truth_dir, rid)
            vanes = read_vane_angles(Path(interim_dir) / f"{rid}.h5")
            q = int(rp["harmonic"])
            sign = -1.0 if rp["direction"] == "counter" else 1.0
            w = sign * rp["frequency"]
            kf = int(np.argmin(np.abs(frd.frequency - w)))
            g_eff = effective_truth_tf(tr, w, q, rp["direction"], vanes)
            g_cont = np.asarray(tr["excitation"]["g_pq"])[:, q] if "excitation" in tr else np.full(4, np.nan)
            for p in range(frd.response.shape[0]):
                m, s = frd.response[p, q, kf], frd.std[p, q, kf]
                points.append(
                    {
                        "opset": Path(path).stem,
                        "run_id": rid,
                        "p": p,
                        "q": q,
                        "frequency": float(frd.frequency[kf]),
                        "measured": [m.real, m.imag],
                        "std": float(s),
                        "truth": [g_eff[p].real, g_eff[p].imag],
                        "truth_continuum": [g_cont[p].real, g_cont[p].imag],
                        "truth_db": float(20 * np.log10(abs(g_eff[p]))),
                        "z": float(abs(m - g_eff[p]) / s) if s > 0 else float("inf"),
                        "closed_loop": frd.metadata.get("controller", "none") != "none",
                        "separable": bool(frd.separable[p, q, kf]) if frd.separable is not None else True,
                        "degraded": bool(rp.get("degraded", False)),
                    }
                )
    strong = [pt for pt in points if pt["truth_db"] > threshold_db and pt["separable"] and not pt["degraded"]]
    within = [pt for pt in strong if pt["z"] <= k_std]
    flagged = [pt for pt in points if pt["truth_db"] > threshold_db and not (pt["separable"] and not pt["degraded"])]
    return {
        "points": points,
        "n_strong": len(strong),
        "n_within": len(within),
        "fraction_within": (len(within) / len(strong)) if strong else float("nan"),
        "threshold_db": threshold_db,
        "k_std": k_std,
        "n_flagged_not_separable": len(flagged),
        "n_flagged_within": sum(pt["z"] <= k_std for pt in flagged),
        "std_calibration": std_calibration([pt["z"] for pt in strong], k_std),
        "std_calibration_by_opset": {
            o: std_calibration([pt["z"] for pt in strong if pt["opset"] == o], k_std)
            for o in sorted({pt["opset"] for pt in strong})
        },
        "std_calibration_by_band": _calibration_by_band(strong, k_std, frequency_bands),
    }


def _calibration_by_band(points: list, k_std: float, edges) -> dict:
    """:func:`std_calibration` of the points in each band of ``|frequency|`` (omega_r) between ``edges``."""
    lows, highs = [0.0, *edges], [*edges, np.inf]
    return {
        (f"{lo:g}-{hi:g}" if np.isfinite(hi) else f">{lo:g}"): std_calibration(
            [pt["z"] for pt in points if lo <= abs(pt["frequency"]) < hi], k_std
        )
        for lo, hi in zip(lows, highs)
    }


def std_calibration(z, k_std: float) -> dict:
    """How well the reported STDs of the transfer-function points describe their errors against the truth.

    The STD of a complex estimate is ``std^2 = E|g_meas - g|^2`` (Eq. C.13). For complex Gaussian errors with that
    STD, ``z^2 = |g_meas - g|^2 / std^2`` is exponentially distributed with mean 1, and a fraction ``exp(-k^2)`` of
    the points lies beyond ``k`` STDs. A mean above 1 says the STDs are optimistic; a tail above ``exp(-k^2)`` with a
    mean near 1 says the errors are heavier-tailed than Gaussian (e.g. a bias at a few points).

    Parameters
    ----------
    z : array_like, shape (n_points,)
        ``|g_meas - g| / std`` of each point, dimensionless.
    k_std : float
        The STD multiple of the tail.

    Returns
    -------
    dict
        ``n``; ``mean_z2`` (1 for right STDs); ``fraction_beyond`` (the points with ``z > k_std``) and
        ``fraction_beyond_gaussian`` (``exp(-k_std^2)``). NaN means with no point.
    """
    z = np.asarray(z, float)
    return {
        "n": int(z.size),
        "mean_z2": float(np.mean(z**2)) if z.size else float("nan"),
        "fraction_beyond": float(np.mean(z > k_std)) if z.size else float("nan"),
        "fraction_beyond_gaussian": float(np.exp(-(k_std**2))),
    }


def closed_loop_direct_vs_indirect(
    processed_path, truth_dir, interim_dir, *, anti_alias: dict, nperseg: int = 512, exclude: float = 0.05
) -> dict | None:
    """Direct and indirect estimates of g11 on one closed-loop run with a logged reference, against truth.

    * direct: ``H1 = S_uy / S_uu`` (Welch, u = AGV harmonic 1, y = flow harmonic 1) over 0.1-2 omega_r away
      from the reference frequency, where the loop's own noise drives u: biased towards the controller's
      inverse (App. C.2);
    * indirect: correlation with the reference at its frequency, ``G2 / G1`` (Eqs. C.21-C.26); with a single
      reference only harmonic 1 is solved, so loop-driven power in the other input channels stays in the
      estimate (reported as the measured unsolved-input fractions).

    Parameters
    ----------
    processed_path : path
        The processed closed-loop run (HDF5).
    truth_dir : path
        The truth folder.
    interim_dir : path
        Interim files (the vane angles).
    anti_alias : dict
        The hot-wires' anti-alias filter (config ``processing.transfer.anti_alias``: ``order``, ``cutoff_hz``),
        divided out of both estimates.
    nperseg : int
        Welch segment length of the direct estimate, samples.
    exclude : float
        Half-width around the reference frequency left out of the direct estimate, rotor frequencies.

    Returns
    -------
    dict or None
        Frequencies (rotor frequencies), direct estimate and truth of g11, their median relative error and,
        at the reference frequency, the indirect and direct estimates with the unsolved-input fractions;
        None for an unusable run or one without a reference or AGV log.
    """
    from analysis.processing.ingest import read_vane_angles
    from analysis.processing.pipeline import _longest_finite_stretch, correlate_forced_run, read_processed
    from analysis.processing.transfer import augmented_channel_name, frf_direct
    from analysis.rigdata.description import bessel_response

    p = read_processed(processed_path)
    if p.unusable or p.reference is None or p.agv is None:
        return None
    tr = _truth_datasets(truth_dir, p.run_id)
    vanes = read_vane_angles(Path(interim_dir) / f"{p.run_id}.h5")
    ok = np.all(np.isfinite(p.harmonics_xm), axis=1) & np.all(np.isfinite(p.agv), axis=1)
    a, b = _longest_finite_stretch(ok)
    u, y = p.agv[a:b, 1], p.harmonics_xm[a:b, 1]
    f, Gd = frf_direct(u, y, p.fs, nperseg)
    w = f / p.f_rotor_hz
    w_ref = (
        -float(p.run["excitation_frequency"])
        if p.run.get("excitation_direction") == "counter"
        else float(p.run["excitation_frequency"])
    )
    sel = (np.abs(w) > 0.1) & (np.abs(w) < 2.0) & (np.abs(w - w_ref) > exclude)
    truth = effective_truth_tf(tr, w[sel], 1, "signed", vanes)[:, 1]  # every frequency in one stacked solve
    Gd_c = Gd[sel] / bessel_response(f[sel], anti_alias["order"], anti_alias["cutoff_hz"])
    ed = np.abs(Gd_c - truth) / np.abs(truth)
    rc, _ = correlate_forced_run(p, anti_alias=anti_alias)
    out = {
        "run_id": p.run_id,
        "reference_frequency": w_ref,
        "median_rel_error_direct": float(np.median(ed)),
        "frequency": w[sel].tolist(),
        "direct": [[z.real, z.imag] for z in Gd_c],
        "truth": [[z.real, z.imag] for z in truth],
    }
    if rc is not None:
        sign = -1 if w_ref < 0 else 1
        U = rc.u_minus if w_ref < 0 else rc.u_plus
        V = rc.u_plus if w_ref < 0 else rc.u_minus
        Y = rc.y_minus if w_ref < 0 else rc.y_plus
        g_ind = Y[1] / U[1]
        g_true = effective_truth_tf(tr, w_ref, 1, p.run.get("excitation_direction", "counter"), vanes)[1]
        k = int(np.argmin(np.abs(w - w_ref)))
        g_dir_ref = complex(Gd[k] / np.atleast_1d(bessel_response(f[k]))[0])
        out.update(
            {
                "indirect_at_reference": [g_ind.real, g_ind.imag],
                "direct_at_reference": [g_dir_ref.real, g_dir_ref.imag],
                "truth_at_reference": [g_true.real, g_true.imag],
                "rel_error_indirect": float(abs(g_ind - g_true) / abs(g_true)),
                "rel_error_direct_at_reference": float(abs(g_dir_ref - g_true) / abs(g_true)),
                # named as in the transfer flags (augmented channels 0, 2, 3 and the conjugate of 1, Eq. C.5)
                "unsolved_input_fractions": {
                    augmented_channel_name(j, sign): float(abs(z) / abs(U[1]))
                    for j, z in ((0, U[0]), (2, U[2]), (3, U[3]), (4, V[1]))
                },
            }
        )
    return out


def write_recovery_report(inputs, truth_dir, interim_dir, out_html, out_json, proc: dict) -> dict:
    """Ground-truth section of the campaign report (HTML + JSON).

    Parameters
    ----------
    inputs : namespace
        ``calibration`` (JSON), ``frds`` (FRD files), ``spectra`` (spectrum NPZ files), ``processed`` (HDF5).
    truth_dir : path
        The simulated campaign's truth folder.
    interim_dir : path
        Interim files.
    out_html, out_json : path
        The page and ``recovery.json``.
    proc : dict
        Config ``processing`` (validated): reads ``stall`` (``limit``, and the settings of
        :func:`analysis.processing.stall.prestall_analysis`) and ``transfer.anti_alias``.

    Returns
    -------
    dict
        The results written to ``out_json``: ``kings_law``, ``first_mode``, ``transfer_functions``,
        ``closed_loop``, ``closed_loop_mimo``, ``stall``.
    """
    from analysis.processing.pipeline import read_processed_header
    from analysis.report.io import write_json

    res: dict = {}
    cal_runs = json.loads(Path(inputs.calibration).read_text()).get("runs", [])
    dyn = [Path(p).stem for p in inputs.processed]
    ref_run = dyn[0] if dyn else (cal_runs[0] if cal_runs else None)
    if ref_run:
        res["kings_law"] = kings_recovery(inputs.calibration, truth_dir, ref_run)
    res["first_mode"] = _first_mode_recovery(inputs.spectra, truth_dir)
    res["transfer_functions"] = tf_recovery(inputs.frds, truth_dir, interim_dir)
    headers = [(pp, read_processed_header(pp)) for pp in inputs.processed]  # attributes: which runs to read whole
    res["closed_loop"] = _closed_loop_runs(headers, truth_dir, interim_dir, proc["transfer"]["anti_alias"])
    res["closed_loop_mimo"] = closed_loop_mimo_recovery(inputs.frds, truth_dir, interim_dir)
    res["stall"] = _stall_recovery(headers, truth_dir, proc["stall"])
    write_json(res, out_json)
    render_recovery_page(res, out_html)
    return res


def _first_mode_recovery(spectra, truth_dir) -> list[dict]:
    """First-mode frequency of each open-loop run's harmonic-1 PSD vs the model's (``recovery.json`` ``first_mode``)."""
    from analysis.processing.spectra import first_mode_from_psd
    from analysis.processing.stages import load_spectrum

    modes = []
    for sp in spectra:
        s = load_spectrum(sp)
        if s.meta.get("unusable") or s.frequency.size == 0:
            continue
        tr = _truth_datasets(truth_dir, s.meta["run_id"], ("model/first_mode_frequency",))
        if "model" not in tr or "controller" in tr:  # closed loop moves the mode: the open-loop truth does not apply
            continue
        fm = first_mode_from_psd(s)
        model_fm = float(tr["model"]["first_mode_frequency"])
        if not np.isfinite(fm):  # no resolvable peak (far from stall): reported, not compared
            modes.append(
                {
                    "run_id": s.meta["run_id"],
                    "psd_first_mode": None,
                    "model_first_mode": model_fm,
                    "error": None,
                    "note": "no first-mode peak above 1.5 x the noise floor",
                }
            )
            continue
        modes.append(
            {"run_id": s.meta["run_id"], "psd_first_mode": fm, "model_first_mode": model_fm, "error": fm - model_fm}
        )
    return modes


def _closed_loop_runs(headers, truth_dir, interim_dir, anti_alias: dict) -> list[dict]:
    """Single-run SISO check of g_11 on closed-loop runs referenced on harmonic 1 (``recovery.json`` ``closed_loop``).

    ``headers``: ``(path, read_processed_header(path))`` of every processed run; the reference sets' MIMO view is
    :func:`closed_loop_mimo_recovery`. An unusable closed-loop run is listed with its reason.
    """
    cl = []
    for pp, h in headers:
        run = h["run"]
        if (
            run.get("controller", "none") != "none"
            and h["has_reference"]
            and not h["unusable"]
            and run.get("kind") == "forced"
            and int(run.get("excitation_harmonic", -1)) == 1
        ):
            r = closed_loop_direct_vs_indirect(pp, truth_dir, interim_dir, anti_alias=anti_alias)
            if r:
                cl.append(r)
        elif run.get("controller", "none") != "none" and h["unusable"]:
            cl.append({"run_id": h["run_id"], "unusable": h["unusable"]})
    return cl


STALL_TRUTH = (
    "stall/stall_time",
    "stall/mean_flow_setpoint_at_stall",
    "stall/model_stall_point",
    "stall/model_stall_eigenvalue",
)


def _stall_recovery(headers, truth_dir, stall: dict) -> list[dict]:
    """Stall runs: phase speed of harmonic 1 before stall vs the model's first mode, stalling flow vs truth.

    ``headers`` as :func:`_closed_loop_runs`; ``stall``: config ``processing.stall`` (``limit`` and the settings
    of :func:`analysis.processing.stall.prestall_analysis`).
    """
    from analysis.processing.pipeline import read_processed
    from analysis.processing.stages import stall_index
    from analysis.processing.stall import prestall_analysis

    stalls = []
    for pp, h in headers:
        if h["run"].get("kind") != "stall" or h["unusable"]:
            continue
        p = read_processed(pp)
        tr = _truth_datasets(truth_dir, p.run_id, STALL_TRUTH)
        k = stall_index(p, float(stall["limit"]))
        entry = {
            "run_id": p.run_id,
            "truth_stall_time_s": float(tr["stall"]["stall_time"]),
            "truth_setpoint_at_stall": float(tr["stall"]["mean_flow_setpoint_at_stall"]),
            "model_stall_point": float(tr["stall"]["model_stall_point"]),
        }
        if k is not None:
            _, _, _, speeds = prestall_analysis(p, k, stall)
            e = (
                np.asarray(tr["stall"]["model_stall_eigenvalue"]).item()
                if np.ndim(tr["stall"]["model_stall_eigenvalue"]) == 0
                else tr["stall"]["model_stall_eigenvalue"]
            )
            entry.update(
                {
                    "stall_time_s": k / p.fs,
                    "phase_speed_h1": speeds.get(1),
                    "model_first_mode_at_stall": float(np.imag(e)),
                    "phase_speed_error": (speeds.get(1) - float(np.imag(e))) if 1 in speeds else None,
                }
            )
        stalls.append(entry)
    return stalls


def _c(pair) -> complex:
    return complex(*pair) if pair is not None else complex("nan")


def _page_png(
    fig, *, left: float, right: float, bottom: float, top: float, wspace: float = 0.3, hspace: float = 0.2
) -> str:
    """The figure as a PNG data URI (96 dpi), drawn once at fixed margins (inches) for the recovery page.

    One drawing instead of the three of a tight layout saved with a tight bounding box (each a text layout of every
    tick label): ``left`` / ``right`` / ``bottom`` / ``top`` are the margins in inches, ``wspace`` / ``hspace`` the
    gaps between panels as fractions of a panel's width / height.
    """
    import io

    from analysis.report.plots import memoise_passes
    from analysis.report.render import png_data_uri

    w, h = fig.get_size_inches()
    fig.subplots_adjust(
        left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h, wspace=wspace, hspace=hspace
    )
    memoise_passes(fig)  # the draw places labels and titles from the tick labels: located and laid out once
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=96)
    return png_data_uri(buf.getvalue())


def _kings_figure(res: dict) -> str | None:
    """King's-law velocity error vs truth per wire (RMS bars, max marks); None without wires."""
    from analysis.report.plots import new_figure

    k = res.get("kings_law")
    if k and k.get("wires"):
        ok = [w for w in k["wires"] if w["ok"]]
        fig, ax = new_figure(figsize=(7, 2.6))
        ax.bar([w["wire"] + 1 for w in ok], [w["rms_pct"] for w in ok], color="tab:blue", label="RMS")
        ax.plot([w["wire"] + 1 for w in ok], [w["max_pct"] for w in ok], "k_", ms=12, label="max")
        ax.axhline(1.0, color="tab:red", ls="--", lw=1, label="1 % target (RMS)")
        ax.set_xlabel("hot-wire (numbered from 1, as in the flags)")
        ax.set_ylabel("velocity error vs truth [%]")
        ax.set_xticks(range(1, len(k["wires"]) + 1))
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        return _page_png(fig, left=0.65, right=0.1, bottom=0.5, top=0.1)
    return None


def _tf_points_figure(res: dict) -> str | None:
    """Transfer-function points above the truth threshold: |g| and phase vs truth, error / STD histogram."""
    import matplotlib.ticker

    from analysis.report.plots import new_figure

    t = res.get("transfer_functions", {})
    pts = [pt for pt in t.get("points", []) if pt["truth_db"] > t.get("threshold_db", -40.0)]
    if pts:
        fig, (a1, a2, a3) = new_figure(1, 3, figsize=(11, 3.4))
        for sel, color, label in (
            (lambda pt: pt["separable"] and not pt["degraded"], "tab:blue", "separable"),
            (lambda pt: not (pt["separable"] and not pt["degraded"]), "tab:orange", "flagged"),
        ):
            sub = [pt for pt in pts if sel(pt)]
            if not sub:
                continue
            tr = np.array([_c(pt["truth"]) for pt in sub])
            me = np.array([_c(pt["measured"]) for pt in sub])
            sd = np.array([pt["std"] for pt in sub])
            a1.errorbar(np.abs(tr), np.abs(me), yerr=2.5 * sd, fmt="o", ms=3, color=color, label=label, elinewidth=0.6)
            a2.plot(np.rad2deg(np.angle(tr)), np.rad2deg(np.angle(me)), "o", ms=3, color=color, label=label)
            a3.hist(
                np.clip([pt["z"] for pt in sub], 0, 10),
                bins=np.linspace(0, 10, 41),
                color=color,
                alpha=0.6,
                label=label,
            )
        lim = [min(a1.get_xlim()[0], a1.get_ylim()[0]), max(a1.get_xlim()[1], a1.get_ylim()[1])]
        a1.plot(lim, lim, "k-", lw=0.6)
        a1.set_xscale("log")
        a1.set_yscale("log")
        a1.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a1.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a1.set_xlabel("|g| truth")
        a1.set_ylabel("|g| measured (±2.5 STD)")
        a2.plot([-180, 180], [-180, 180], "k-", lw=0.6)
        a2.set_xlabel("phase truth [deg]")
        a2.set_ylabel("phase measured [deg]")
        a3.axvline(t.get("k_std", 2.5), color="tab:red", ls="--", lw=1)
        a3.set_xlabel("|error| / reported STD (clipped at 10)")
        a3.set_ylabel("points")
        for ax in (a1, a2, a3):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"transfer-function points with |g| truth > {t.get('threshold_db', -40):g} dB", fontsize=9)
        return _page_png(fig, left=0.7, right=0.1, bottom=0.5, top=0.35, wspace=0.32)
    return None


#: panels per row of the recovery page's per-run and per-set figures (a campaign has up to ~20 closed-loop runs)
PANEL_COLUMNS = 4


def _panel_grid(n: int, panel_h: float):
    """A 12-inch-wide figure of ``n`` panels, :data:`PANEL_COLUMNS` a row, ``panel_h`` inches of height a row
    (plus the gaps); the unused cells of the last row hidden. Returns the figure and its first ``n`` axes."""
    from analysis.report.plots import new_figure

    ncols = min(n, PANEL_COLUMNS)
    nrows = -(-n // ncols)
    fig, axes = new_figure(nrows, ncols, figsize=(12, panel_h * nrows + 0.5 * (nrows - 1) + 0.8), squeeze=False)
    cells = list(axes.ravel())
    for ax in cells[n:]:
        ax.set_visible(False)
    return fig, cells[:n]


def _label_grid(axes: list, xlabel: str, ylabel: str) -> None:
    """Axis labels on the grid's outer panels only (y on the first column, x on each column's lowest panel) and
    one legend, on the first panel."""
    n = len(axes)
    ncols = min(n, PANEL_COLUMNS)
    for k, ax in enumerate(axes):
        if k % ncols == 0:
            ax.set_ylabel(ylabel)
        if k + ncols >= n:
            ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)


def _closed_loop_figure(res: dict) -> str | None:
    """Closed-loop runs: |g11| truth vs the direct estimate (and the indirect one at the reference), one panel a
    run, four a row."""
    from analysis.report.plots import panel_title

    cl = [c for c in res.get("closed_loop", []) if "frequency" in c]
    if cl:
        fig, axes = _panel_grid(len(cl), 2.2)
        for ax, c in zip(axes, cl):
            w = np.asarray(c["frequency"])
            order = np.argsort(w)
            ax.plot(
                w[order],
                20 * np.log10(np.abs([_c(z) for z in np.asarray(c["truth"])[order]])),
                "k-",
                lw=1.2,
                label="truth g11",
            )
            ax.plot(
                w[order],
                20 * np.log10(np.abs([_c(z) for z in np.asarray(c["direct"])[order]])),
                "-",
                color="tab:orange",
                lw=0.8,
                label="direct S_uy/S_uu",
            )
            if "indirect_at_reference" in c:
                ax.plot(
                    [c["reference_frequency"]],
                    [20 * np.log10(abs(_c(c["indirect_at_reference"])))],
                    "o",
                    color="tab:blue",
                    label="indirect (reference)",
                )
            panel_title(ax, c["run_id"], fontsize=7)
        _label_grid(axes, "ω [ω_r]", "|g11| [dB]")
        return _page_png(fig, left=0.7, right=0.2, bottom=0.5, top=0.3, wspace=0.25, hspace=0.45)
    return None


def _mimo_figure(res: dict) -> str | None:
    """Closed-loop MIMO sets: |G| indirect (G2 G1^-1) and direct (H1) vs truth, one panel per set, four a row."""
    from analysis.report.plots import panel_title

    mimo = res.get("closed_loop_mimo", [])
    if mimo and any(m["entries"] for m in mimo):
        fig, axes = _panel_grid(len(mimo), 2.6)
        for ax, m in zip(axes, mimo):
            tr = np.abs([_c(e["truth"]) for e in m["entries"]])
            ax.errorbar(
                tr,
                np.abs([_c(e["indirect"]) for e in m["entries"]]),
                yerr=[2.5 * e["indirect_std"] for e in m["entries"]],
                fmt="o",
                ms=3,
                color="tab:blue",
                label="indirect G2 G1⁻¹",
                elinewidth=0.6,
            )
            ax.plot(
                tr, np.abs([_c(e["direct"]) for e in m["entries"]]), "x", ms=4, color="tab:orange", label="direct H1"
            )
            lim = [tr.min() / 2, tr.max() * 2]
            ax.plot(lim, lim, "k-", lw=0.6)
            ax.set_xscale("log")
            ax.set_yscale("log")
            panel_title(ax, f"{m['opset']} at {m['frequency']:+.3f} ω_r", fontsize=7)
        _label_grid(axes, "|G| truth", "|G| estimate")
        return _page_png(fig, left=0.7, right=0.2, bottom=0.5, top=0.3, wspace=0.3, hspace=0.45)
    return None


def _recovery_figures(res: dict) -> dict:
    """Truth-vs-estimate figures of the recovery page (PNG data URIs): King's law, TF points, closed loop."""
    figs = {}
    for key, draw in (
        ("kings", _kings_figure),
        ("tf", _tf_points_figure),
        ("closed_loop", _closed_loop_figure),
        ("mimo", _mimo_figure),
    ):
        uri = draw(res)
        if uri is not None:
            figs[key] = uri
    return figs


def render_recovery_page(res: dict, out_html) -> Path:
    """Write the recovery page from the results of :func:`write_recovery_report` (the ``recovery.json`` content).

    Exactly-zero truths (a transfer-function entry that is zero to rounding, |g| below 1e-12 of the largest entry
    of the same run and input) are shown as ``0 (exact)`` instead of a dB value.

    Parameters
    ----------
    res : dict
        The results of :func:`write_recovery_report`; missing sections are shown as empty.
    out_html : path
        The page (one self-contained HTML file).

    Returns
    -------
    Path
        ``out_html``.
    """
    from analysis.report.render import fmt, fmt_db, render_page

    out_html = Path(out_html)
    t = res.get(
        "transfer_functions",
        {
            "points": [],
            "n_strong": 0,
            "n_within": 0,
            "fraction_within": float("nan"),
            "threshold_db": -40.0,
            "k_std": 2.5,
            "n_flagged_not_separable": 0,
            "n_flagged_within": 0,
        },
    )
    largest: dict = {}
    for pt in t["points"]:
        key = (pt["run_id"], pt["q"])
        largest[key] = max(largest.get(key, 0.0), abs(_c(pt["truth"])))
    points = [
        {
            "run": pt["run_id"],
            "p": pt["p"],
            "q": pt["q"],
            "ω [ω_r]": fmt(pt["frequency"], 4, signed=True),
            "|g| truth [dB]": fmt_db(abs(_c(pt["truth"])), largest[(pt["run_id"], pt["q"])]),
            "|g| measured [dB]": fmt_db(abs(_c(pt["measured"]))),
            "|error| / STD": fmt(pt["z"], 3),
            "separable": "yes" if pt["separable"] else "no",
            "degraded fit": "yes" if pt.get("degraded") else "no",
        }
        for pt in t["points"]
    ]
    index = "../index.html" if out_html.parent.name == "processing" else None
    return render_page(
        "recovery.html", out_html, res=res, tf=t, points=points, figures=_recovery_figures(res), index=index, fmt=fmt
    )


# the page's template compiled at import: the warm job server imports this module once, so the recovery job forked
# from it finds it compiled (~65 ms)
precompile("recovery.html")
