"""Hot-wire calibration (thesis §2.3, §2.4.1, Fig. 2.5): screen-rotation alignment and King's law.

Alignment. The distortion screen fixes a steady velocity pattern that rotates with it: with the screen at
angle ``a`` the velocity at annulus angle ``theta`` is ``V(theta - a)``. A total-static Pitot probe at
``theta_p`` (5 deg from a hot-wire) measured ``V(theta_p - a)``; a hot-wire at ``theta_w`` with the screen at
``a'`` sees the same velocity when ``theta_w - a' = theta_p - a`` (mod 360). The thesis's procedure — Pitot
scan, rotate 5 deg, hot-wire record, rotate 17.5 deg, Pitot scan, rotate 5 deg, hot-wire record; four times at
90 deg intervals; three flow coefficients — is the set of screen angles for which this holds for every wire
twice per four steps: 2 x 4 x 3 = 24 points per wire. :func:`align_screen_rotation` rebuilds the pairing
from the logged angles rather than assuming the step sequence.

King's law ``E^2 = A + B U^n`` is fitted per wire: first linear in (A, B) with n = 1/2, then all three
parameters by nonlinear least squares on the relative velocity error, started from the linear fit.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np

from analysis.processing import ProcessingError

log = logging.getLogger(__name__)

__all__ = [
    "PitotReading",
    "HotwireReading",
    "align_screen_rotation",
    "KingFit",
    "fit_kings_law",
    "kings_velocity",
    "calibrate_wires",
    "slope_relative_variance",
    "thesis_calibration_schedule",
]


@dataclass(frozen=True)
class PitotReading:
    """One Pitot-probe velocity: flow point, screen angle (deg), probe angle (deg), velocity (m/s)."""

    flow_point: int
    screen_deg: float
    probe_deg: float
    velocity: float


@dataclass(frozen=True)
class HotwireReading:
    """One hot-wire mean voltage: flow point, screen angle (deg), wire index, wire angle (deg), voltage (V)."""

    flow_point: int
    screen_deg: float
    wire: int
    wire_deg: float
    voltage: float


def _angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0


def align_screen_rotation(
    pitot: list[PitotReading], hotwire: list[HotwireReading], *, tol_deg: float = 0.25
) -> list[tuple[HotwireReading, PitotReading]]:
    """Pair hot-wire voltages with the Pitot velocity measured at the same point of the screen's pattern.

    A pair matches when the flow points agree and ``(theta_w - a_w) - (theta_p - a_p)`` is within ``tol_deg``
    (mod 360), i.e. both sensors sat at the same angle relative to the screen.

    Parameters
    ----------
    pitot : list of PitotReading
        Pitot velocities (m/s) with their flow point, screen and probe angles (deg).
    hotwire : list of HotwireReading
        Hot-wire mean voltages (V) with their flow point, screen and wire angles (deg).
    tol_deg : float
        Largest angle difference, deg, between the two sensors' positions relative to the screen.

    Returns
    -------
    pairs : list of (HotwireReading, PitotReading)
        One pair per matched hot-wire reading; when several Pitot readings saw the same point of the
        pattern their mean velocity is used.
    """
    if not pitot or not hotwire:
        raise ProcessingError(f"calibration needs Pitot and hot-wire readings; got {len(pitot)} and {len(hotwire)}")
    p_rel = np.array([p.probe_deg - p.screen_deg for p in pitot])
    p_flow = np.array([p.flow_point for p in pitot])
    p_vel = np.array([p.velocity for p in pitot])
    pairs = []
    for h in hotwire:
        rel = h.wire_deg - h.screen_deg
        ok = (p_flow == h.flow_point) & (np.abs(_angle_diff(p_rel, rel)) <= tol_deg)
        idx = np.flatnonzero(ok)
        if idx.size:
            # the same point of the pattern may have been scanned by several probes/screen positions
            j = idx[0]
            pairs.append(
                (h, PitotReading(h.flow_point, pitot[j].screen_deg, pitot[j].probe_deg, float(p_vel[idx].mean())))
            )
    return pairs


def thesis_calibration_schedule(
    first_wire_deg: float = 0.0, probe_offset_deg: float = 5.0, start_screen_deg: float = 0.0
) -> list[tuple[str, float]]:
    """The §2.4.1 step sequence for one flow coefficient: list of (kind, screen angle deg).

    kind is ``"pitot"`` or ``"hotwire"``. Rotations are in the direction that carries the pattern from a
    probe to the next wire behind it (screen angle decreasing by 5 deg, then 17.5 deg, then 5 deg), repeated at
    four screen positions 90 deg apart.

    Parameters
    ----------
    first_wire_deg : float
        Angle of the first hot-wire, deg (not used by the sequence: the steps are relative to the screen).
    probe_offset_deg : float
        Angle from the Pitot probe to the hot-wire behind it, deg (the first rotation of each pair).
    start_screen_deg : float
        Screen angle of the first Pitot scan, deg.

    Returns
    -------
    list of (str, float)
        16 steps: ``("pitot" | "hotwire", screen angle in deg)`` in acquisition order.
    """
    steps = []
    for k in range(4):
        a = start_screen_deg + 90.0 * k
        steps += [
            ("pitot", a),
            ("hotwire", a - probe_offset_deg),
            ("pitot", a - 22.5),
            ("hotwire", a - 22.5 - probe_offset_deg),
        ]
    return steps


@dataclass
class KingFit:
    """King's law ``E^2 = A + B U^n`` of one wire and its quality over the calibration points.

    Attributes
    ----------
    A : V^2
    B : V^2 (m/s)^-n
    n : exponent (dimensionless)
    u_min, u_max : calibrated velocity range, m/s
    max_error, rms_error : relative velocity error over the points (fraction)
    n_points : int
    linear_start : (A, B) of the n = 1/2 linear fit
    ok : bool
        False if the fit failed, has too few points or exceeds the error limit.
    reason : str
    cov : list of lists (3, 3) or None
        Covariance of (A, B, n) from the nonlinear fit, ``s^2 (J^T J)^-1`` with ``s^2`` the residual
        variance of the relative velocity errors over ``n_points - 3`` degrees of freedom (None: not
        computed, e.g. a calibration written before it existed). Propagated into the transfer-function
        STDs as the King's-law slope error (:func:`slope_relative_variance`).
    """

    wire: int
    A: float
    B: float
    n: float
    u_min: float
    u_max: float
    max_error: float
    rms_error: float
    n_points: int
    linear_A: float
    linear_B: float
    ok: bool = True
    reason: str = ""
    cov: list | None = None

    def to_dict(self) -> dict:
        """The fit as a plain dict (the fields above; ``cov`` a nested list), as written to the calibration JSON.

        Returns
        -------
        dict
        """
        return asdict(self)


def kings_velocity(E: np.ndarray, A: float, B: float, n: float) -> np.ndarray:
    """Invert King's law: ``U = ((E^2 - A) / B)^(1/n)``; NaN where ``E^2 <= A`` (below the law's zero).

    Parameters
    ----------
    E : array, any shape
        Bridge voltages, V.
    A : float
        V^2.
    B : float
        V^2 (m/s)^-n.
    n : float
        Exponent (dimensionless).

    Returns
    -------
    array, shape of ``E``
        Velocities, m/s.
    """
    e2 = np.square(np.asarray(E, float))
    arg = (e2 - A) / B
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(arg > 0, np.power(np.where(arg > 0, arg, 1.0), 1.0 / n), np.nan)


def _rejected_fit(
    wire: int,
    n_points: int,
    reason: str,
    u_range: tuple[float, float] = (np.nan, np.nan),
    linear: tuple[float, float] = (np.nan, np.nan),
) -> KingFit:
    """A :class:`KingFit` marked ``ok = False``: no (A, B, n), infinite errors, ``reason`` saying why."""
    return KingFit(wire, np.nan, np.nan, np.nan, *u_range, np.inf, np.inf, n_points, *linear, False, reason)


def _nonlinear_kings_fit(E: np.ndarray, U: np.ndarray, A0: float, B0: float, n_bounds: tuple[float, float]):
    """Least squares of the relative velocity error over (A, B, n), started from the linear n = 1/2 fit.

    Returns
    -------
    sol : scipy.optimize.OptimizeResult
        ``sol.x`` = (A, B, n); ``sol.jac`` the Jacobian of the relative errors, shape (n_points, 3).
    resid : callable
        ``resid((A, B, n))`` = relative velocity errors ``(U(E) - U) / U``, shape (n_points,).
    """

    from scipy.optimize import least_squares

    def resid(p):
        A, B, n = p
        return (kings_velocity(E, A, B, n) - U) / U

    # start A slightly below min E^2 keeps the inversion defined
    p0 = np.array([min(A0, 0.999 * np.min(E**2)), B0, 0.5])
    sol = least_squares(
        lambda p: np.nan_to_num(resid(p), nan=10.0),
        p0,
        bounds=([-np.inf, 1e-12, n_bounds[0]], [np.min(E**2) * (1 - 1e-9), np.inf, n_bounds[1]]),
        x_scale="jac",
    )
    return sol, resid


def _parameter_covariance(err: np.ndarray, jac: np.ndarray) -> list | None:
    """``s^2 (J^T J)^-1`` of (A, B, n) with ``s^2`` the residual variance over ``n_points - 3`` degrees of freedom.

    None without degrees of freedom, with a non-finite Jacobian or a singular ``J^T J``.
    """
    dof = err.size - 3
    if dof > 0 and np.all(np.isfinite(jac)):
        s2 = float(np.sum(err**2)) / dof
        try:
            return (s2 * np.linalg.inv(jac.T @ jac)).tolist()
        except np.linalg.LinAlgError:
            return None
    return None


def fit_kings_law(
    E: np.ndarray,
    U: np.ndarray,
    *,
    wire: int = -1,
    max_rel_error: float = 0.05,
    n_bounds: tuple[float, float] = (0.2, 1.0),
) -> KingFit:
    """Fit ``E^2 = A + B U^n``: linear n = 1/2 start, then nonlinear least squares in relative velocity error.

    Parameters
    ----------
    E : array, shape (n_points,)
        Mean bridge voltages, V.
    U : array, shape (n_points,)
        Reference (Pitot) velocities, m/s. Points with a non-finite E or U, or U <= 0, are left out.
    wire : int
        Wire index stored in the fit (-1: not given).
    max_rel_error : float
        A fit whose maximum relative velocity error (fraction) exceeds this is marked ``ok = False``.
    n_bounds : (float, float)
        Lower and upper bound of the exponent n (dimensionless) in the nonlinear fit.

    Returns
    -------
    KingFit
        A, B, n with the velocity range, relative errors and covariance; ``ok = False`` with ``reason`` for
        fewer than 4 valid points, a dead wire (no voltage spread), a non-positive linear slope or a fit above
        ``max_rel_error``.
    """
    E = np.asarray(E, float)
    U = np.asarray(U, float)
    good = np.isfinite(E) & np.isfinite(U) & (U > 0)
    E, U = E[good], U[good]
    if E.size < 4:
        return _rejected_fit(wire, int(E.size), f"{E.size} valid calibration points, need >= 4")
    u_range = (float(U.min()), float(U.max()))
    if np.ptp(E) < 1e-3 * max(np.abs(E).max(), 1e-12):
        reason = f"voltage does not vary with velocity (spread {np.ptp(E):.3g} V): dead wire"
        return _rejected_fit(wire, int(E.size), reason, u_range)
    M = np.column_stack([np.ones_like(U), np.sqrt(U)])
    (A0, B0), *_ = np.linalg.lstsq(M, E**2, rcond=None)
    linear = (float(A0), float(B0))
    if not B0 > 0:
        reason = f"linear King fit has non-positive slope B = {B0:.3g}: dead or reversed wire"
        return _rejected_fit(wire, int(E.size), reason, u_range, linear)
    try:
        sol, resid = _nonlinear_kings_fit(E, U, A0, B0, n_bounds)
        A, B, n = sol.x
    except ValueError as exc:  # pragma: no cover - defensive
        return _rejected_fit(wire, int(E.size), f"nonlinear King fit failed: {exc}", u_range, linear)
    err = resid((A, B, n))
    max_e = float(np.nanmax(np.abs(err)))
    rms_e = float(np.sqrt(np.nanmean(err**2)))
    ok = bool(np.isfinite(max_e) and max_e <= max_rel_error)
    reason = "" if ok else f"max velocity error {100 * max_e:.2f} % exceeds {100 * max_rel_error:.1f} %"
    cov = _parameter_covariance(err, sol.jac)
    return KingFit(wire, float(A), float(B), float(n), *u_range, max_e, rms_e, int(E.size), *linear, ok, reason, cov)


def slope_relative_variance(fit: KingFit, E: float) -> float:
    """Relative variance of the King's-law sensitivity ``dU/dE`` at voltage ``E`` from the fit covariance.

    ``U = ((E^2 - A) / B)^(1/n)``, ``dU/dE = (2 E / (n B)) X^(1/n - 1)`` with ``X = (E^2 - A) / B``; the
    gradient of ``ln(dU/dE)`` over (A, B, n) is ``[-(1/n - 1)/(E^2 - A), -1/(n B), -1/n - ln(X)/n^2]``.
    A velocity perturbation measured through the wire is off by this relative error (the mean velocity's
    error does not enter a transfer function). 0 without a covariance, NaN outside the law's domain.

    Parameters
    ----------
    fit : KingFit
    E : float
        Operating (temperature-normalised) bridge voltage, V.

    Returns
    -------
    float
        ``var(dU/dE) / (dU/dE)^2`` (dimensionless).
    """
    if fit.cov is None or not fit.ok:
        return 0.0
    A, B, n = fit.A, fit.B, fit.n
    X = (E * E - A) / B
    if not (X > 0):
        return float("nan")
    grad = np.array([-(1.0 / n - 1.0) / (E * E - A), -1.0 / (n * B), -1.0 / n - np.log(X) / n**2])
    C = np.asarray(fit.cov, float)
    return float(max(grad @ C @ grad, 0.0))


def calibrate_wires(
    pairs: list[tuple[HotwireReading, PitotReading]], n_wires: int, *, max_rel_error: float = 0.05
) -> list[KingFit]:
    """King's-law fit per wire from aligned (hot-wire, Pitot) pairs; wires without points are marked bad.

    Parameters
    ----------
    pairs : list of (HotwireReading, PitotReading)
        From :func:`align_screen_rotation`.
    n_wires : int
        Number of hot-wires (indices 0..n_wires-1).
    max_rel_error : float
        Limit of the maximum relative velocity error of a usable fit (fraction).

    Returns
    -------
    list of KingFit
        One per wire, in wire order; an excluded wire is logged as a warning.
    """
    fits = []
    for w in range(n_wires):
        E = np.array([h.voltage for h, p in pairs if h.wire == w])
        U = np.array([p.velocity for h, p in pairs if h.wire == w])
        fit = fit_kings_law(E, U, wire=w, max_rel_error=max_rel_error)
        if not fit.ok:
            log.warning("hot-wire %d excluded: %s", w + 1, fit.reason)
        fits.append(fit)
    return fits


@dataclass
class AppliedCalibration:
    """Velocities of one record from the King's-law fits, with the range check.

    Attributes
    ----------
    velocity : array, shape (n_samples, n_wires), m/s (NaN for excluded wires and bad samples)
    valid : bool array, shape (n_wires,) — wires used downstream
    out_of_range : array, shape (n_wires,) — fraction of finite samples outside the calibrated range
    flags : list of str
    """

    velocity: np.ndarray
    valid: np.ndarray
    out_of_range: np.ndarray
    flags: list


def apply_calibration(
    voltage: np.ndarray,
    fits: list[KingFit],
    *,
    exclude: list[int] | tuple = (),
    max_out_of_range: float = 0.2,
    range_margin: float = 0.0,
) -> AppliedCalibration:
    """Convert bridge voltages to velocities with each wire's King's law and flag the calibrated range.

    Parameters
    ----------
    voltage : array, shape (n_samples, n_wires), V
    fits : list of KingFit, one per wire
    exclude : wire indices excluded before calibration (dead wires found at ingest)
    max_out_of_range : float
        A wire with a larger fraction of samples outside ``[u_min, u_max]`` is excluded (its
        velocities would be extrapolations); smaller fractions are flagged and kept.
    range_margin : float
        Relative tolerance on the calibrated range before a sample counts as outside.

    Returns
    -------
    AppliedCalibration
    """
    v = np.asarray(voltage, float)
    n_w = v.shape[1]
    if len(fits) != n_w:
        raise ProcessingError(f"{len(fits)} King's-law fits for {n_w} wires; expected one per wire")
    U = np.full_like(v, np.nan)
    valid = np.ones(n_w, bool)
    oor = np.zeros(n_w)
    flags = []
    for w, fit in enumerate(fits):
        if w in exclude:
            valid[w] = False
            continue
        if not fit.ok:
            valid[w] = False
            flags.append(f"hot-wire {w + 1}: calibration rejected ({fit.reason}); excluded")
            continue
        U[:, w] = kings_velocity(v[:, w], fit.A, fit.B, fit.n)
        fin = np.isfinite(U[:, w])
        if fin.sum() == 0:
            valid[w] = False
            flags.append(f"hot-wire {w + 1}: no valid velocity after calibration; excluded")
            continue
        lo, hi = fit.u_min * (1 - range_margin), fit.u_max * (1 + range_margin)
        out = fin & ((U[:, w] < lo) | (U[:, w] > hi))
        oor[w] = out.sum() / fin.sum()
        if oor[w] > 0:
            umin, umax = np.nanmin(U[:, w]), np.nanmax(U[:, w])
            msg = (
                f"hot-wire {w + 1}: {100 * oor[w]:.2f} % of samples outside the calibrated range "
                f"{fit.u_min:.1f}-{fit.u_max:.1f} m/s (found {umin:.1f}-{umax:.1f} m/s)"
            )
            if oor[w] > max_out_of_range:
                valid[w] = False
                U[:, w] = np.nan
                flags.append(msg + "; excluded (extrapolation)")
            else:
                flags.append(msg + "; kept, flagged")
    return AppliedCalibration(U, valid, oor, flags)
