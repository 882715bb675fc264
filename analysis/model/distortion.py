"""Inlet total-pressure distortion (thesis §2.2, Eqs. 2.1–2.3).

The distortion is the far-upstream total pressure ``p_t^(1)(theta)`` (nondimensional, over
``rho u_w^2``, relative to atmosphere). Magnitudes are given as in the thesis, in inlet dynamic heads
``d_cx = dp_t / (1/2 rho c_x^2)`` (Eq. 2.1), converted to ``d = dp_t / (rho u_w^2) = d_cx phi^2 / 2``
(Eq. 2.2) with a reference flow coefficient.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from analysis import fourier

__all__ = ["Distortion", "dc60"]


@dataclass(frozen=True)
class Distortion:
    """A total-pressure distortion around the annulus.

    Use the constructors :meth:`uniform`, :meth:`square` or :meth:`from_profile`.

    Attributes
    ----------
    magnitude : float
        Depth in inlet dynamic heads ``d_cx`` (Eq. 2.1) for the square shape; 0 for uniform flow.
    extent_deg : float
        Blocked sector, degrees, in (0, 360].
    center_deg : float
        Centre of the blocked sector, degrees (the thesis rig: 180, i.e. 120 < theta < 240).
    shape : str
        ``"uniform"``, ``"square"`` or ``"profile"``.
    """

    magnitude: float = 0.0
    extent_deg: float = 120.0
    center_deg: float = 180.0
    shape: str = "uniform"
    profile: Callable | None = None
    label: str = ""

    # ------------------------------------------------------------------ constructors
    @classmethod
    def uniform(cls) -> "Distortion":
        """Circumferentially uniform inlet flow.

        Returns
        -------
        Distortion
            Shape ``"uniform"``, magnitude 0, label ``"uniform flow"``.
        """
        return cls(magnitude=0.0, shape="uniform", label="uniform flow")

    @classmethod
    def square(
        cls, magnitude: float, extent_deg: float = 120.0, center_deg: float = 180.0, label: str = ""
    ) -> "Distortion":
        """Square distortion of ``magnitude`` inlet dynamic heads over ``extent_deg`` (Fig. 2.3).

        Parameters
        ----------
        magnitude : float
            Total-pressure drop in the blocked sector, inlet dynamic heads ``d_cx`` (Eq. 2.1); 0 = uniform flow.
        extent_deg : float
            Blocked sector, deg, in (0, 360].
        center_deg : float
            Centre of the blocked sector, deg, positive with the rotor.
        label : str
            Legend label; empty = ``"<magnitude> dynamic head, <extent> deg"`` (``"uniform flow"`` if 0).

        Returns
        -------
        Distortion
            Shape ``"square"``, or ``"uniform"`` when ``magnitude`` is 0.

        Raises
        ------
        ValueError
            If ``magnitude < 0`` or ``extent_deg`` is outside (0, 360].
        """
        magnitude = float(magnitude)
        extent_deg = float(extent_deg)
        if not np.isfinite(magnitude) or magnitude < 0:
            raise ValueError(f"distortion magnitude must be >= 0 dynamic heads; got {magnitude!r}")
        if not (0.0 < extent_deg <= 360.0):
            raise ValueError(f"distortion extent_deg must lie in (0, 360] degrees; got {extent_deg!r}")
        if magnitude == 0.0:
            return cls(
                magnitude=0.0,
                extent_deg=extent_deg,
                center_deg=float(center_deg),
                shape="uniform",
                label=label or "uniform flow",
            )
        return cls(
            magnitude,
            extent_deg,
            float(center_deg),
            "square",
            None,
            label or f"{magnitude:g} dynamic head, {extent_deg:g} deg",
        )

    @classmethod
    def from_profile(cls, profile: Callable, label: str = "profile") -> "Distortion":
        """Arbitrary profile: ``profile(theta_rad) -> p_t^(1)`` in inlet dynamic heads (negative = loss).

        Parameters
        ----------
        profile : callable
            ``profile(theta)`` for an array of angles (rad) returns the total-pressure perturbation at each, in
            inlet dynamic heads (same shape).
        label : str
            Legend label.

        Returns
        -------
        Distortion
            Shape ``"profile"`` (magnitude NaN).
        """
        return cls(magnitude=float("nan"), shape="profile", profile=profile, label=label)

    @classmethod
    def from_config(cls, cfg: dict) -> "Distortion":
        """From a ``model.distortions`` config entry (:meth:`square`).

        Parameters
        ----------
        cfg : dict
            One entry of the validated ``model.distortions`` section: ``magnitude`` (inlet dynamic heads,
            Eq. 2.1), ``extent_deg`` and ``center_deg`` (deg; required by ``model.schema.yaml``) and ``label``
            (str; the schema's default ``""`` gives :meth:`square`'s generated label).

        Returns
        -------
        Distortion
        """
        return cls.square(cfg["magnitude"], cfg["extent_deg"], cfg["center_deg"], cfg["label"])

    @classmethod
    def from_run_row(
        cls, row, *, screen_angle_deg: float | None = None, base_center_deg: float = 180.0
    ) -> "Distortion":
        """The distortion a rig run sees, from a run-sheet row or an FRD's metadata (the one centre rule).

        The screen at angle 0 blocks the sector centred on ``base_center_deg`` (the thesis rig: 180°,
        120° < theta < 240°); rotating the screen by ``s`` moves the centre to ``base_center_deg + s``.

        Parameters
        ----------
        row : mapping (dict, pandas Series)
            ``distortion_magnitude`` (inlet dynamic heads, Eq. 2.1; 0 = uniform flow),
            ``distortion_extent_deg`` (degrees) and optionally ``screen_angle_deg`` (degrees, default 0;
            older FRD metadata do not carry it).
        screen_angle_deg : float, optional
            Screen angle to use instead of the row's (e.g. the base angle of a calibration sequence).
        base_center_deg : float
            Centre of the blocked sector at screen angle 0, degrees.

        Returns
        -------
        Distortion

        Raises
        ------
        ValueError
            A missing or non-numeric field (named, with the row's ``run_id`` if it has one).
        """
        where = f"run {row['run_id']}" if "run_id" in row else "run row"

        def number(key, default=None):
            if key not in row or row[key] is None:
                if default is None:
                    raise ValueError(f"{where}: missing {key!r}; expected a number")
                return default
            try:
                return float(row[key])
            except (TypeError, ValueError):
                raise ValueError(f"{where}: {key} = {row[key]!r}; expected a number") from None

        magnitude = number("distortion_magnitude")
        if magnitude == 0:
            return cls.uniform()
        angle = number("screen_angle_deg", 0.0) if screen_angle_deg is None else float(screen_angle_deg)
        if not np.isfinite(angle):
            raise ValueError(f"{where}: screen_angle_deg = {angle!r}; expected a finite angle in degrees")
        return cls.square(magnitude, number("distortion_extent_deg"), base_center_deg + angle)

    @property
    def is_uniform(self) -> bool:
        return self.shape == "uniform"

    # ------------------------------------------------------------------ profiles
    def coefficients(self, n: int, reference_flow: float) -> np.ndarray:
        """Fourier coefficients of ``p_t^(1)(theta)`` over ``rho u_w^2`` (layout of Eq. 3.2).

        Parameters
        ----------
        n : int
            Harmonics kept (the square wave is truncated, as in the thesis).
        reference_flow : float
            Flow coefficient converting dynamic heads to wheel-speed units (Eq. 2.2).

        Returns
        -------
        ndarray, shape (2n+1,)
        """
        if not reference_flow > 0:
            raise ValueError(f"reference_flow must be positive; got {reference_flow!r}")
        out = np.zeros(fourier.n_coefficients(n))
        if self.shape == "uniform":
            return out
        scale = 0.5 * reference_flow**2  # one inlet dynamic head in units of rho u_w^2
        if self.shape == "square":
            d = self.magnitude * scale
            half = np.deg2rad(self.extent_deg) / 2.0
            t1 = np.deg2rad(self.center_deg) - half
            t2 = np.deg2rad(self.center_deg) + half
            k = np.arange(1, n + 1)
            out[0] = -d * (t2 - t1) / (2.0 * np.pi)
            out[1::2] = -d / (np.pi * k) * (np.sin(k * t2) - np.sin(k * t1))
            out[2::2] = d / (np.pi * k) * (np.cos(k * t2) - np.cos(k * t1))
            return out
        # arbitrary profile: sample finely and project
        M = max(4096, 8 * n + 8)
        values = np.asarray(self.profile(fourier.grid(M)), dtype=float) * scale
        return fourier.analyze(values, n)

    def total_pressure(self, theta, reference_flow: float) -> np.ndarray:
        """Exact (untruncated) ``p_t^(1)(theta)`` over ``rho u_w^2`` at angles ``theta``.

        Parameters
        ----------
        theta : array_like
            Annulus angles, rad, positive with the rotor.
        reference_flow : float
            Flow coefficient converting dynamic heads to ``rho u_w^2`` units (Eq. 2.2).

        Returns
        -------
        ndarray, shape of ``theta``
            The total-pressure perturbation (negative in the blocked sector), over ``rho u_w^2``.
        """
        theta = np.asarray(theta, dtype=float)
        scale = 0.5 * reference_flow**2
        if self.shape == "uniform":
            return np.zeros_like(theta)
        if self.shape == "square":
            rel = np.mod(theta - np.deg2rad(self.center_deg) + np.pi, 2 * np.pi) - np.pi
            inside = np.abs(rel) < np.deg2rad(self.extent_deg) / 2.0
            return np.where(inside, -self.magnitude * scale, 0.0)
        return np.asarray(self.profile(theta), dtype=float) * scale


def dc60(total_pressure, theta, dynamic_head: float) -> float:
    """DC(60) distortion descriptor (thesis Eq. 2.3).

    Parameters
    ----------
    total_pressure : array_like, shape (M,)
        Total pressure on the equally spaced grid ``theta`` (any consistent unit).
    theta : array_like, shape (M,)
        Equally spaced angles covering the annulus, radians.
    dynamic_head : float
        ``1/2 rho c_x^2`` in the same unit as ``total_pressure``.

    Returns
    -------
    float
        ``(mean over 360 deg - mean over the worst 60 deg sector) / dynamic_head``.
    """
    p = np.asarray(total_pressure, dtype=float)
    M = p.size
    w = int(round(M * 60.0 / 360.0))
    if w < 1:
        raise ValueError(f"need at least 6 samples around the annulus for DC(60); got {M}")
    csum = np.concatenate([[0.0], np.cumsum(np.concatenate([p, p[:w]]))])
    sector_means = (csum[w : w + M] - csum[:M]) / w
    return float((p.mean() - sector_means.min()) / dynamic_head)
