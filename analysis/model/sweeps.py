"""Parameter sweeps of the extended Hynes–Greitzer model (thesis §3.7, §4.1.2).

* :func:`extent_sweep` — the most unstable pole and the dominant zero of ``g_11`` as the extent of a
  square distortion goes from 0° to 360° at a fixed mean flow (Fig. 3.7);
* :func:`flow_sweep` — the same quantities as functions of the mean flow coefficient (Fig. 3.8);
* :func:`speed_line` and :func:`peak_pressure_loss` — the steady pressure rise along the speed line, the
  peak pressure rise on its stable branch and its loss with distortion (Figs. 4.7–4.8, §4.1.2).

The *dominant zero* is the transmission zero of the complex SISO transfer function ``g_11`` (first AGV
harmonic to first measured flow harmonic, Eq. 3.75 convention) that the thesis tracks: it is seeded, at
the first point of a sweep, as the zero closest to the imaginary axis whose frequency lies in a band
around one rotor frequency (config ``model.dominant_zero_band``), ignoring zeros that cancel a pole, and
then followed continuously from point to point (:func:`track_zeros`). Pole–zero cancellations are exact
in uniform flow (all harmonics but the first are unobservable in ``g_11``) and nearly exact in distorted
flow, so without that filter the "closest zero" would often be a pole in disguise.

Every sweep point is an extended-model operating point (steady solve, state space, eigenvalues and the
zeros of ``g_11``, about 20 ms with 32/16 harmonics). Sweeps warm-start each steady solve from the
previous point; flow sweeps run from high to low flow (the stable side first) whatever order the caller
gives, and results come back in the caller's order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel
from analysis.model.settings import ModelSettings
from analysis.model.stall import StallPoint

__all__ = [
    "ModelSettings",
    "Sweep",
    "SpeedLine",
    "candidate_zeros",
    "dominant_zero",
    "track_zeros",
    "sign_changes",
    "extent_sweep",
    "flow_sweep",
    "speed_line",
    "peak_pressure_loss",
    "distortions_from_config",
]


def distortions_from_config(cfg: dict) -> dict[str, Distortion]:
    """``{name: Distortion}`` from the ``model.distortions`` config section (order kept).

    Parameters
    ----------
    cfg : dict
        The validated ``model.distortions`` section: name -> entry read by :meth:`Distortion.from_config`
        (``magnitude``, ``extent_deg``, ``center_deg``, ``label``).

    Returns
    -------
    dict of str to Distortion
    """
    return {name: Distortion.from_config(entry) for name, entry in cfg.items()}


# ---------------------------------------------------------------------------- zeros
def candidate_zeros(
    lin: LinearModel, band: Sequence[float] | None = None, *, harmonic: int = 1, cancel_tol: float = 1e-6
) -> np.ndarray:
    """Transmission zeros of ``g_nn`` that are not cancelled by a pole, optionally inside a band.

    Parameters
    ----------
    lin : LinearModel
    band : (float, float), optional
        Keep zeros with ``band[0] <= Im z <= band[1]`` (rotor frequencies, signed: > 0 co-rotating).
    harmonic : int
        ``n`` of ``g_nn`` (1 for the thesis's dominant zero).
    cancel_tol : float
        A zero within ``cancel_tol * max(1, |z|)`` of an eigenvalue of ``A`` counts as cancelled
        (exact cancellations in uniform flow sit at ~1e-14).

    Returns
    -------
    ndarray, complex, shape (k,)
        Sorted by distance from the imaginary axis.
    """
    z = lin.zeros(harmonic)
    if band is not None:
        z = z[(z.imag >= band[0]) & (z.imag <= band[1])]
    if z.size:
        poles = lin.eigenvalues()
        dist = np.min(np.abs(z[:, None] - poles[None, :]), axis=1)
        z = z[dist > cancel_tol * np.maximum(1.0, np.abs(z))]
    return z[np.argsort(np.abs(z.real))]


def dominant_zero(
    lin: LinearModel, band: Sequence[float] = (0.5, 1.5), *, harmonic: int = 1, cancel_tol: float = 1e-6
) -> complex:
    """The dominant zero of ``g_nn``: the uncancelled zero in ``band`` closest to the imaginary axis.

    Parameters
    ----------
    lin : LinearModel
        The state space at the operating point.
    band : (float, float)
        Range of ``Im z``, rotor frequencies (signed: > 0 co-rotating), as :func:`candidate_zeros`.
    harmonic : int
        ``n`` of ``g_nn``.
    cancel_tol : float
        Relative distance below which a zero counts as cancelled by a pole (:func:`candidate_zeros`).

    Returns
    -------
    complex
        The zero (rotor frequencies); ``nan + nan j`` when the band holds no uncancelled zero.
    """
    z = candidate_zeros(lin, band, harmonic=harmonic, cancel_tol=cancel_tol)
    return complex(z[0]) if z.size else complex(np.nan, np.nan)


def track_zeros(
    candidates: Sequence[np.ndarray], seed: complex, parameter: Sequence[float] | None = None
) -> np.ndarray:
    """Follow one zero through a sequence of zero sets by nearest-neighbour continuation.

    At point ``k`` the zero is predicted by linear extrapolation from points ``k-1`` and ``k-2``
    (scaled by the parameter steps) and the candidate nearest to the prediction is taken.

    Parameters
    ----------
    candidates : sequence of ndarray (complex)
        Zeros at each sweep point (any number each; an empty set gives ``nan`` and restarts the
        prediction from the last tracked value).
    seed : complex
        The zero to follow at point 0 (it must be one of ``candidates[0]``, up to round-off).
    parameter : sequence of float, optional
        Sweep parameter at each point (default equally spaced).

    Returns
    -------
    ndarray, complex, shape (len(candidates),)
    """
    n = len(candidates)
    s = np.arange(n, dtype=float) if parameter is None else np.asarray(parameter, dtype=float)
    out = np.full(n, np.nan + 1j * np.nan)
    history: list[tuple[float, complex]] = []
    target = complex(seed)
    for k, cand in enumerate(candidates):
        cand = np.asarray(cand, dtype=complex)
        if cand.size == 0:
            continue
        if len(history) >= 2:
            (s1, z1), (s2, z2) = history[-2], history[-1]
            target = z2 + (z2 - z1) * ((s[k] - s2) / (s2 - s1) if s2 != s1 else 0.0)
        elif len(history) == 1:
            target = history[-1][1]
        j = int(np.argmin(np.abs(cand - target)))
        out[k] = cand[j]
        history.append((s[k], complex(cand[j])))
    return out


def sign_changes(x, y) -> np.ndarray:
    """Abscissae where ``y(x)`` changes sign, by linear interpolation between neighbouring samples.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Samples (``x`` monotonic); NaNs break the curve; a sample exactly on zero is one crossing.

    Returns
    -------
    ndarray, shape (k,)
        Crossings in the order of ``x``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    y0, y1 = y[:-1], y[1:]
    # a sample exactly on zero counts once: with the interval that arrives at it
    idx = np.flatnonzero(((y0 < 0) & (y1 >= 0)) | ((y0 > 0) & (y1 <= 0)))
    return x[idx] - y0[idx] * (x[idx + 1] - x[idx]) / (y1[idx] - y0[idx])


# ---------------------------------------------------------------------------- sweeps
@dataclass
class Sweep:
    """Most unstable pole and dominant zero of ``g_11`` along a one-parameter sweep.

    Attributes
    ----------
    parameter : {"extent_deg", "mean_flow"}
        Name of the swept quantity.
    values : ndarray, shape (n,)
        Its values (degrees for extents, flow coefficient for mean flows), in the caller's order.
    mean_flow, extent_deg : ndarray, shape (n,)
        Mean flow coefficient and distortion extent (degrees; 0 = uniform flow) at each point.
    magnitude : float
        Distortion depth, inlet dynamic heads.
    pole : ndarray, complex, shape (n,)
        Eigenvalue of the least-stable non-trivial mode (rotor frequencies).
    pole_harmonic : ndarray of int, shape (n,)
        Dominant harmonic of that mode.
    zero : ndarray, complex, shape (n,)
        Tracked dominant zero of ``g_11`` (rotor frequencies).
    label : str
    """

    parameter: str
    values: np.ndarray
    mean_flow: np.ndarray
    extent_deg: np.ndarray
    magnitude: float
    pole: np.ndarray
    pole_harmonic: np.ndarray
    zero: np.ndarray
    label: str = ""
    settings: ModelSettings = field(default_factory=ModelSettings, repr=False)

    def to_frame(self) -> pd.DataFrame:
        """One row per point: parameter values, pole and zero real/imaginary parts (rotor frequencies).

        Returns
        -------
        DataFrame
            Columns ``mean_flow, extent_deg`` (deg), ``magnitude_dynamic_heads``, ``pole_real, pole_imag,
            pole_harmonic, zero_real, zero_imag`` (``omega_r``), rows in the caller's order of the sweep.
        """
        return pd.DataFrame(
            {
                "mean_flow": self.mean_flow,
                "extent_deg": self.extent_deg,
                "magnitude_dynamic_heads": np.full(self.values.size, self.magnitude),
                "pole_real": self.pole.real,
                "pole_imag": self.pole.imag,
                "pole_harmonic": self.pole_harmonic,
                "zero_real": self.zero.real,
                "zero_imag": self.zero.imag,
            }
        )

    def crossings(self, which: str = "pole") -> np.ndarray:
        """Values of the swept parameter where the real part of the pole (or zero) changes sign.

        Parameters
        ----------
        which : {"pole", "zero"}
            The least-stable pole or the tracked dominant zero of ``g_11``.

        Returns
        -------
        ndarray, shape (k,)
            Crossings (deg for an extent sweep, flow coefficient for a mean-flow sweep), ascending
            (:func:`sign_changes` on the points sorted by the parameter).
        """
        if which not in ("pole", "zero"):
            raise ValueError(f"which must be 'pole' or 'zero'; got {which!r}")
        order = np.argsort(self.values)
        y = (self.pole if which == "pole" else self.zero).real
        return sign_changes(self.values[order], y[order])

    def maximum(self, which: str = "pole") -> tuple[float, float]:
        """``(parameter, real part)`` at the largest real part of the pole (or zero).

        Refined by the parabola through the largest sample and its two neighbours (exact for a
        locally quadratic curve; the sample itself at the ends of the sweep).

        Parameters
        ----------
        which : {"pole", "zero"}
            Whose real part is maximised.

        Returns
        -------
        parameter : float
            The swept parameter's value there (deg or flow coefficient).
        real_part : float
            The largest real part, rotor frequencies.
        """
        if which not in ("pole", "zero"):
            raise ValueError(f"which must be 'pole' or 'zero'; got {which!r}")
        order = np.argsort(self.values)
        x = self.values[order]
        y = (self.pole if which == "pole" else self.zero).real[order]
        k = int(np.nanargmax(y))
        if 0 < k < x.size - 1:
            a, b, c = np.polyfit(x[k - 1 : k + 2], y[k - 1 : k + 2], 2)
            if a < 0:
                xm = -b / (2 * a)
                return float(xm), float(np.polyval([a, b, c], xm))
        return float(x[k]), float(y[k])


def _pole_and_zeros(lin: LinearModel, settings: ModelSettings):
    mode = lin.least_stable(settings.max_harmonic)
    return mode.eigenvalue, mode.dominant_harmonic, candidate_zeros(lin)


def _assemble(parameter, values, order, mean_flow, extent, magnitude, results, settings, label):
    """Seed the dominant zero at the first computed point, track it, return a Sweep in caller order."""
    poles = np.array([r[0] for r in results], dtype=complex)
    harm = np.array([r[1] for r in results], dtype=int)
    cands = [r[2] for r in results]
    band = settings.zero_band
    seeds = [c[(c.imag >= band[0]) & (c.imag <= band[1])] for c in cands]
    first = next((k for k, s in enumerate(seeds) if s.size), None)
    if first is None:
        raise ValueError(
            f"no uncancelled zero of g_11 in the band {band} rotor frequencies anywhere on the sweep; "
            f"widen model.dominant_zero_band"
        )
    tracked = np.full(len(cands), np.nan + 1j * np.nan)
    tracked[first:] = track_zeros(cands[first:], seeds[first][0], np.asarray(values)[order][first:])
    if first > 0:  # track backwards to the points before the first seedable one
        tracked[: first + 1] = track_zeros(cands[first::-1], seeds[first][0], np.asarray(values)[order][first::-1])[
            ::-1
        ]
    inv = np.argsort(order)
    return Sweep(
        parameter=parameter,
        values=np.asarray(values, dtype=float),
        mean_flow=np.asarray(mean_flow)[order][inv],
        extent_deg=np.asarray(extent)[order][inv],
        magnitude=float(magnitude),
        pole=poles[inv],
        pole_harmonic=harm[inv],
        zero=tracked[inv],
        label=label,
        settings=settings,
    )


def extent_sweep(
    compressor: Compressor,
    magnitude: float,
    mean_flow: float,
    extents_deg: Iterable[float],
    *,
    center_deg: float = 180.0,
    settings: ModelSettings | None = None,
) -> Sweep:
    """Most unstable pole and dominant zero versus distortion extent at fixed mean flow (Fig. 3.7).

    Parameters
    ----------
    compressor : Compressor
    magnitude : float
        Depth of the square distortion, inlet dynamic heads (Eq. 2.1).
    mean_flow : float
        Mean flow coefficient ``phi_s0`` held fixed.
    extents_deg : iterable of float
        Extents in [0, 360] degrees; 0 means uniform flow (a 360° screen is a uniform total-pressure drop).
    center_deg : float
        Centre of the blocked sector, degrees.
    settings : ModelSettings, optional

    Returns
    -------
    Sweep
        ``parameter == "extent_deg"``; the zero is seeded at the smallest extent.
    """
    settings = settings or ModelSettings()
    extents = np.asarray(list(extents_deg), dtype=float)
    if extents.size == 0 or np.any((extents < 0) | (extents > 360)) or not np.all(np.isfinite(extents)):
        raise ValueError(f"extents_deg must be a non-empty set of values in [0, 360] degrees; got {extents}")
    order = np.argsort(extents, kind="stable")
    results, previous = [], None
    for e in extents[order]:
        dist = Distortion.uniform() if e == 0.0 or magnitude == 0.0 else Distortion.square(magnitude, e, center_deg)
        op = settings.steady(compressor, dist, mean_flow, initial=previous)
        previous = op
        results.append(_pole_and_zeros(settings.linearize(op), settings))
    return _assemble(
        "extent_deg",
        extents,
        order,
        np.full(extents.size, float(mean_flow)),
        extents,
        magnitude,
        results,
        settings,
        f"{magnitude:g} dynamic heads, phi = {mean_flow:g}",
    )


def flow_sweep(
    compressor: Compressor,
    distortion: Distortion,
    mean_flows: Iterable[float],
    *,
    settings: ModelSettings | None = None,
) -> Sweep:
    """Most unstable pole and dominant zero versus mean flow coefficient (Fig. 3.8).

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    mean_flows : iterable of float
        Mean flow coefficients (> 0); computed from high to low flow with warm starts.
    settings : ModelSettings, optional

    Returns
    -------
    Sweep
        ``parameter == "mean_flow"``; the zero is seeded at the highest flow.
    """
    settings = settings or ModelSettings()
    flows = np.asarray(list(mean_flows), dtype=float)
    if flows.size == 0 or np.any(~(flows > 0)):
        raise ValueError(f"mean_flows must be positive flow coefficients; got {flows}")
    order = np.argsort(-flows, kind="stable")
    solver = settings.solver(compressor, distortion)
    results = [_pole_and_zeros(solver.linear(phi), settings) for phi in flows[order]]
    extent = 0.0 if distortion.is_uniform else distortion.extent_deg
    magnitude = 0.0 if distortion.is_uniform else distortion.magnitude
    return _assemble(
        "mean_flow", flows, order, flows, np.full(flows.size, extent), magnitude, results, settings, distortion.label
    )


# ---------------------------------------------------------------------------- speed lines
@dataclass
class SpeedLine:
    """Steady pressure rise along a speed line, with the stall point and the stable-branch peak.

    Attributes
    ----------
    label : str
    mean_flow : ndarray, shape (n,)
        Mean flow coefficients, ascending.
    pressure_rise_area, pressure_rise_mass : ndarray, shape (n,)
        Plenum static minus area-/mass-averaged inlet total pressure, over ``rho u_w^2``.
    stall_flow : float
        Stall point mean flow (the speed line is stable for ``mean_flow >= stall_flow``).
    peak_area, peak_mass : (float, float)
        ``(phi, pressure rise)`` of the peak pressure rise on the stable branch.
    """

    label: str
    mean_flow: np.ndarray
    pressure_rise_area: np.ndarray
    pressure_rise_mass: np.ndarray
    stall_flow: float
    peak_area: tuple
    peak_mass: tuple

    @property
    def stable(self) -> np.ndarray:
        """Boolean mask of the points on the stable branch."""
        return self.mean_flow >= self.stall_flow

    def to_frame(self) -> pd.DataFrame:
        """One row per mean flow of the speed line.

        Returns
        -------
        DataFrame
            Columns ``mean_flow``, ``pressure_rise_area``, ``pressure_rise_mass`` (over ``rho u_w^2``) and
            ``stable`` (bool, :attr:`stable`).
        """
        return pd.DataFrame(
            {
                "mean_flow": self.mean_flow,
                "pressure_rise_area": self.pressure_rise_area,
                "pressure_rise_mass": self.pressure_rise_mass,
                "stable": self.stable,
            }
        )


def speed_line(
    compressor: Compressor,
    distortion: Distortion,
    mean_flows: Iterable[float],
    *,
    settings: ModelSettings | None = None,
    stall: StallPoint | None = None,
) -> SpeedLine:
    """Model speed line: pressure rise versus mean flow, stall point and peak pressure rise (Figs. 4.7–4.8).

    The pressure rise is ``p_s5 - <p_t1>`` (:meth:`SteadyState.pressure_rise`), with the inlet total pressure
    area- and mass-averaged. The stall point is added to the flow grid, so that the stable branch ends
    exactly at stall. The peak is the maximum over the stable branch ``phi >= phi_stall``, refined
    by a bounded scalar search; when the pressure rise still rises at stall the peak is the stall point.

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    mean_flows : iterable of float
        Flow coefficients at which the curve is evaluated (any order, may extend below stall).
    settings : ModelSettings, optional
    stall : StallPoint, optional
        A precomputed stall point with the same settings (else computed).

    Returns
    -------
    SpeedLine
    """
    settings = settings or ModelSettings()
    flows = np.sort(np.asarray(list(mean_flows), dtype=float))
    if flows.size == 0 or np.any(~(flows > 0)):
        raise ValueError(f"mean_flows must be positive flow coefficients; got {flows}")
    stall = stall or settings.stall_point(compressor, distortion)
    flows = np.unique(np.append(flows, stall.mean_flow))
    solver = settings.solver(compressor, distortion)
    ops = [solver.steady(phi) for phi in flows[::-1]][::-1]
    area = np.array([op.pressure_rise("area") for op in ops])
    mass = np.array([op.pressure_rise("mass") for op in ops])
    hi = max(float(flows.max()), stall.mean_flow)
    peaks = []
    for average, values in (("area", area), ("mass", mass)):
        at_stall = stall.steady.pressure_rise(average)
        stable = flows >= stall.mean_flow
        best = (stall.mean_flow, at_stall)
        if np.any(stable):
            k = int(np.argmax(np.where(stable, values, -np.inf)))
            lo_b = max(stall.mean_flow, flows[k - 1] if k > 0 else stall.mean_flow)
            hi_b = min(hi, flows[k + 1] if k + 1 < flows.size else hi)
            if hi_b > lo_b:
                res = minimize_scalar(
                    lambda p: -solver.steady(p).pressure_rise(average),
                    bounds=(lo_b, hi_b),
                    method="bounded",
                    options={"xatol": 1e-7},
                )
                candidates = [best, (float(res.x), float(-res.fun)), (float(flows[k]), float(values[k]))]
            else:
                candidates = [best, (float(flows[k]), float(values[k]))]
            best = max(candidates, key=lambda c: c[1])
        peaks.append(best)
    return SpeedLine(
        label=distortion.label,
        mean_flow=flows,
        pressure_rise_area=area,
        pressure_rise_mass=mass,
        stall_flow=float(stall.mean_flow),
        peak_area=peaks[0],
        peak_mass=peaks[1],
    )


def peak_pressure_loss(lines: dict[str, SpeedLine], reference: str = "uniform") -> pd.DataFrame:
    """Loss of peak pressure rise and rise of the stalling flow relative to a reference speed line (§4.1.2).

    Parameters
    ----------
    lines : dict of SpeedLine
        Speed lines by name; must contain ``reference``.
    reference : str
        Name of the uniform-flow line.

    Returns
    -------
    DataFrame
        One row per line: ``phi_stall``, ``stall_increase_pct``, ``peak_area``, ``peak_mass`` (pressure rise
        over ``rho u_w^2``), ``phi_peak_area``, ``phi_peak_mass`` and ``loss_area_pct``, ``loss_mass_pct``
        (percent of the reference's peak).
    """
    if reference not in lines:
        raise ValueError(f"the reference speed line {reference!r} is missing; have {sorted(lines)}")
    ref = lines[reference]
    rows = []
    for name, line in lines.items():
        rows.append(
            {
                "distortion": name,
                "label": line.label,
                "phi_stall": line.stall_flow,
                "stall_increase_pct": 100.0 * (line.stall_flow / ref.stall_flow - 1.0),
                "phi_peak_area": line.peak_area[0],
                "peak_area": line.peak_area[1],
                "loss_area_pct": 100.0 * (1.0 - line.peak_area[1] / ref.peak_area[1]),
                "phi_peak_mass": line.peak_mass[0],
                "peak_mass": line.peak_mass[1],
                "loss_mass_pct": 100.0 * (1.0 - line.peak_mass[1] / ref.peak_mass[1]),
            }
        )
    return pd.DataFrame(rows)
