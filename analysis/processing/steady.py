"""Steady state (thesis §4.1, §2.4.2): profiles at x_m, speed lines, stalling flow coefficients.

Pressures are nondimensionalised by ``rho u_w^2`` with the ambient density (incompressible model) and the
run's wheel speed. The steady pattern rotates with the screen: a tap at ``theta`` with the screen turned
by ``a`` (relative to the run's base position) samples the pattern at ``theta - a``; scans at many screen
angles therefore give the profile around the annulus at the fixed sensor stations (Figs 4.1-4.3).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from analysis.processing import ProcessingError

log = logging.getLogger(__name__)

__all__ = ["Profiles", "profiles_from_scans", "tangential_velocity", "speed_line_point", "stall_flow_from_run"]

R_AIR = 287.05


@dataclass
class Profiles:
    """Steady profiles around the annulus (angles relative to the base screen position, deg, sorted)."""

    theta_static: np.ndarray
    static: np.ndarray  # upstream casing static pressure at x_m, rho u_w^2
    theta_pitot: np.ndarray
    total: np.ndarray  # Pitot total pressure, rho u_w^2
    pitot_static: np.ndarray
    flow: np.ndarray  # flow coefficient from the Pitot probes
    theta_exit: np.ndarray
    exit_static: np.ndarray  # downstream casing static p_s4
    far_static: float  # static pressure far upstream (screen Pitot static), rho u_w^2
    screen_total: np.ndarray  # total pressure behind the screen at the screen probes
    theta_screen: np.ndarray


def _q(scan: dict, wheel_speed: float) -> float:
    rho = scan["ambient_pressure_Pa"] / (R_AIR * scan["ambient_temperature_K"])
    return rho * wheel_speed**2


def _channel_values(scan: dict, prefix: str) -> np.ndarray:
    """Pressures (Pa) of the scan's channels named ``prefix*``, in the order of the channel names.

    The rows of ``prefix`` sorted by name as ``DataFrame.sort_values("channel")`` sorts them (the same argsort of
    the names), without pandas' string methods (a tenth of the time; six calls per scan).
    """
    t = scan["table"]
    names = t["channel"].to_numpy()
    rows = np.flatnonzero([str(n).startswith(prefix) for n in names])
    return t["pressure_Pa"].to_numpy(float)[rows[names[rows].argsort(kind="quicksort")]]


def profiles_from_scans(scans: list[dict], rig: dict, wheel_speed: float, base_screen_deg: float = 0.0) -> Profiles:
    """Assemble the profiles of Figs 4.1-4.3 from Scanivalve scans taken with the screen rotated.

    Parameters
    ----------
    scans : list of dict (interim scans: table with channel, pressure_Pa; screen and ambient conditions)
    rig : dict from :func:`analysis.processing.stages.rig_settings`
        Reads ``upstream_tap_angles_deg``, ``pitot_angles_deg``, ``downstream_tap_angles_deg`` (deg).
    wheel_speed : float, m/s
    base_screen_deg : float
        Screen angle, deg, at which the profiles are reported (each scan is rotated back by its screen angle
        minus this).

    Returns
    -------
    Profiles
        Static pressures upstream and downstream, Pitot total and static pressures (over ``rho u_w^2``) and the
        flow coefficient from them, each with its angles (deg, sorted), the far-upstream static pressure and the
        screen totals.
    """
    if not scans:
        raise ProcessingError("no Scanivalve scans to build steady profiles from")
    th_s, ps, th_p, pt, pst, th_e, pe, far, th_sc, sct = [], [], [], [], [], [], [], [], [], []
    for s in scans:
        q = _q(s, wheel_speed)
        rot = float(s["screen_angle_deg"]) - base_screen_deg
        up = _channel_values(s, "upstream_static_") / q
        th_s += list((rig["upstream_tap_angles_deg"][: up.size] - rot) % 360)
        ps += list(up)
        tot = _channel_values(s, "pitot_total_") / q
        sta = _channel_values(s, "pitot_static_") / q
        th_p += list((rig["pitot_angles_deg"][: tot.size] - rot) % 360)
        pt += list(tot)
        pst += list(sta)
        dn = _channel_values(s, "downstream_static_") / q
        th_e += list((rig["downstream_tap_angles_deg"][: dn.size] - rot) % 360)
        pe += list(dn)
        far += list(_channel_values(s, "screen_static_") / q)
        sc = _channel_values(s, "screen_total_") / q
        th_sc += list((np.array([0.0, 180.0])[: sc.size] - rot) % 360)
        sct += list(sc)

    def srt(th, *vals):
        o = np.argsort(th)
        return (np.asarray(th)[o],) + tuple(np.asarray(v)[o] for v in vals)

    th_s, ps = srt(th_s, ps)
    th_p, pt, pst = srt(th_p, pt, pst)
    th_e, pe = srt(th_e, pe)
    th_sc, sct = srt(th_sc, sct)
    flow = np.sqrt(2 * np.clip(pt - pst, 0, None))
    return Profiles(th_s, ps, th_p, pt, pst, flow, th_e, pe, float(np.mean(far)) if far else np.nan, sct, th_sc)


def tangential_velocity(theta_deg: np.ndarray, flow_xm: np.ndarray, flow_far: np.ndarray, n_max: int = 8) -> np.ndarray:
    """Tangential velocity at x_m from the irrotational part of the axial velocity (§4.1.1, Fig. 4.6).

    The irrotational (potential) part is taken as ``u = phi(x_m) - phi_far``; a potential harmonic
    ``u_n e^{i n theta}`` upstream has tangential velocity ``i u_n e^{i n theta}``, i.e. in real form
    ``v = sum_n s_n cos(n theta) - c_n sin(n theta)`` (theta and v positive with the rotor).

    Parameters
    ----------
    theta_deg, flow_xm, flow_far : arrays, shape (n,), profiles on the same angles
        Angles in deg; flow coefficients at x_m and far upstream (dimensionless).
    n_max : int
        Highest harmonic fitted (lowered to what the distinct angles resolve).

    Returns
    -------
    v : array, shape (n,), tangential flow coefficient
    """
    from analysis import fourier

    th = np.deg2rad(np.asarray(theta_deg, float))
    u = np.asarray(flow_xm, float) - np.asarray(flow_far, float)
    n_distinct = np.unique(np.round(np.mod(np.asarray(theta_deg, float), 360.0), 6)).size
    n_max = int(min(n_max, (n_distinct - 1) // 2))  # harmonics resolvable by the distinct angles (no aliasing)
    M = fourier.synthesis_matrix(n_max, th)
    coef, *_ = np.linalg.lstsq(M, u, rcond=None)
    # the potential's tangential velocity in the same layout: (c_n, s_n) -> (s_n, -c_n), no mean
    tangential = np.zeros_like(coef)
    tangential[1::2], tangential[2::2] = coef[2::2], -coef[1::2]
    return M @ tangential


def speed_line_point(scan: dict, wheel_speed: float, discharge_constant: float = 1.0) -> dict:
    """Mean flow (orifice) and pressure rise of one steady scan (Figs 4.7, 4.8).

    ``phi = C_o sqrt(2 dp_orifice / (rho u_w^2))``; total-to-static pressure rise ``psi = mean(p_s4) - mean(p_t)``
    with the area average of the 8 upstream Pitot totals (the averaging choice is an open question of the
    thesis; see docs/ARCHITECTURE.md).

    Parameters
    ----------
    scan : dict
        An interim Scanivalve scan: ``table`` (``channel``, ``pressure_Pa``; an ``orifice_dp`` channel, the
        ``downstream_static_*`` and ``pitot_total_*`` channels) and the ambient conditions.
    wheel_speed : float
        u_w, m/s.
    discharge_constant : float
        Orifice discharge constant C_o (dimensionless).

    Returns
    -------
    dict
        ``mean_flow`` (phi) and ``psi`` (total-to-static pressure rise over ``rho u_w^2``).
    """
    q = _q(scan, wheel_speed)
    t = scan["table"]
    dp = t.loc[t["channel"] == "orifice_dp", "pressure_Pa"]
    if dp.empty:
        raise ProcessingError("scan has no 'orifice_dp' channel; expected the orifice-plate pressure drop")
    phi = discharge_constant * np.sqrt(2 * max(float(dp.iloc[0]), 0.0) / q)
    psi = np.mean(_channel_values(scan, "downstream_static_")) / q - np.mean(_channel_values(scan, "pitot_total_")) / q
    return {"mean_flow": float(phi), "psi": float(psi)}


def stall_flow_from_run(
    phi_mean: np.ndarray,
    fs: float,
    f_rotor: float,
    stall_index: int | None,
    *,
    hold_revs: float = 20.0,
    guard_revs: float = 2.0,
) -> dict:
    """Stalling flow coefficient of a stall run in the spirit of §2.4.2: the lowest flow held stable.

    The annulus-mean flow coefficient is averaged over windows of ``hold_revs`` rotor revolutions; the last
    full window ending ``guard_revs`` before the stall onset is the lowest flow at which the compressor was
    held stable (the throttle closes monotonically).

    Parameters
    ----------
    phi_mean : array, shape (n_samples,)
        Annulus-mean flow coefficient.
    fs : float
        Sample rate, Hz.
    f_rotor : float
        Rotor frequency, Hz.
    stall_index : int or None
        Sample of the stall onset (None: the run did not stall).
    hold_revs : float
        Averaging window, rotor revolutions.
    guard_revs : float
        Revolutions left out before the onset.

    Returns
    -------
    dict with ``phi_stall`` (NaN if the run did not stall), ``stalled``, ``t_stall_s``
    """
    if stall_index is None:
        return {"phi_stall": float("nan"), "stalled": False, "t_stall_s": float("nan")}
    n_hold = max(1, int(round(hold_revs / f_rotor * fs)))
    n_guard = int(round(guard_revs / f_rotor * fs))
    stop = max(1, stall_index - n_guard)
    start = max(0, stop - n_hold)
    seg = phi_mean[start:stop]
    seg = seg[np.isfinite(seg)]
    if seg.size == 0:
        return {"phi_stall": float("nan"), "stalled": True, "t_stall_s": stall_index / fs}
    return {"phi_stall": float(np.mean(seg)), "stalled": True, "t_stall_s": stall_index / fs}
