"""Compressor description: geometry, loss parameters and characteristics (thesis Table 3.2).

A compressor is data, not code: another machine is a new YAML file under ``config/compressors/``.
All quantities are nondimensional (lengths over the mean radius, pressures over ``rho u_w^2``,
flow coefficient ``phi = c_x / u_w``) unless a unit is named.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Compressor"]

_GEOMETRY = ("mu_r", "mu_s", "mu_i", "mu_a", "b_r", "b_s", "l1", "l4", "b_G", "x_m")


@dataclass(frozen=True)
class Compressor:
    """Parameters of the extended Hynes–Greitzer model of one compressor (thesis Table 3.2).

    Attributes
    ----------
    mu_r, mu_s, mu_i, mu_a : float
        Rotor, stator, inlet-guide-vane and AGV fluid inertias (§3.3.1).
    b_r, b_s : float
        Mean rotor and stator axial lengths (Eqs. 3.61–3.62).
    l1, l4 : float
        Upstream and downstream duct lengths (Eqs. 3.23, 3.31).
    b_G : float
        Greitzer B parameter (Eq. 3.37).
    x_m : float
        Axial measurement station (x < 0 upstream of the compressor face).
    tau_f : float
        Loss time constant in flow-through times (Eqs. 3.61–3.62; Table 3.2's "tau_r", see errata).
    reaction : float
        Reaction ``r`` splitting losses between rotors and stators (Eqs. 3.56–3.57).
    psi_coeffs, psi_i_coeffs, dpsi_dgamma_coeffs : tuple of float
        Polynomials in phi, highest power first: total-to-static rise ``psi``, isentropic rise
        ``psi_i`` and the AGV sensitivity ``d psi / d gamma`` (per radian).
    measured_range : (float, float)
        Flow range over which the characteristic was measured (extrapolated outside it).
    wheel_speed_m_s, rotor_speed_rpm, mean_radius_m : float
        Dimensional scales (u_w in m/s, rotor speed in rpm, mean radius in m).
    """

    mu_r: float
    mu_s: float
    mu_i: float
    mu_a: float
    b_r: float
    b_s: float
    l1: float
    l4: float
    b_G: float
    x_m: float
    tau_f: float
    reaction: float
    psi_coeffs: tuple
    psi_i_coeffs: tuple
    dpsi_dgamma_coeffs: tuple
    measured_range: tuple = (0.0, np.inf)
    wheel_speed_m_s: float = 72.0
    rotor_speed_rpm: float = 2400.0
    mean_radius_m: float = 0.286
    name: str = "compressor"
    extra: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        for name in ("mu_r", "mu_s", "mu_a", "b_r", "b_s", "l1", "l4", "b_G", "tau_f"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"compressor parameter {name} must be positive and finite; got {value!r}")
        if self.mu_i < 0:
            raise ValueError(f"compressor parameter mu_i must be >= 0; got {self.mu_i!r}")
        if not 0.0 <= self.reaction <= 1.0:
            raise ValueError(f"compressor parameter reaction must lie in [0, 1]; got {self.reaction!r}")
        if self.x_m > 0:
            raise ValueError(f"measurement station x_m must be <= 0 (upstream); got {self.x_m!r}")
        for name in ("psi_coeffs", "psi_i_coeffs", "dpsi_dgamma_coeffs"):
            c = tuple(float(v) for v in getattr(self, name))
            if len(c) == 0:
                raise ValueError(f"compressor characteristic {name} needs at least one coefficient")
            object.__setattr__(self, name, c)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dict(cls, cfg: dict) -> "Compressor":
        """Build from the YAML layout of ``config/compressors/*.yaml``.

        Parameters
        ----------
        cfg : dict
            The parsed compressor file: mappings ``geometry`` (``mu_r, mu_s, mu_i, mu_a, b_r, b_s, l1, l4, b_G,
            x_m``, nondimensional), ``losses`` (``tau_f``, ``reaction``) and ``characteristics`` (``psi``,
            ``psi_i``, ``dpsi_dgamma`` polynomial coefficients, highest power first; optional ``measured_range``),
            optional scales ``wheel_speed_m_s`` (m/s), ``rotor_speed_rpm`` (rpm), ``mean_radius_m`` (m) and
            ``name`` (``"compressor"`` if absent); other top-level keys are kept in :attr:`extra`.

        Returns
        -------
        Compressor
            Checked at construction: ``mu_r, mu_s, mu_a, b_r, b_s, l1, l4, b_G, tau_f`` positive, ``mu_i >= 0``,
            ``reaction`` in [0, 1], ``x_m <= 0``, each characteristic at least one coefficient.

        Raises
        ------
        ValueError
            If a required field is missing or a parameter is out of range.
        """
        try:
            geom = cfg["geometry"]
            losses = cfg["losses"]
            ch = cfg["characteristics"]
            kwargs = {k: float(geom[k]) for k in _GEOMETRY}
            kwargs.update(
                tau_f=float(losses["tau_f"]),
                reaction=float(losses["reaction"]),
                psi_coeffs=tuple(ch["psi"]),
                psi_i_coeffs=tuple(ch["psi_i"]),
                dpsi_dgamma_coeffs=tuple(ch["dpsi_dgamma"]),
            )
        except KeyError as exc:
            raise ValueError(f"compressor description is missing the field {exc.args[0]!r}") from None
        if "measured_range" in ch:
            kwargs["measured_range"] = tuple(float(v) for v in ch["measured_range"])
        for key in ("wheel_speed_m_s", "rotor_speed_rpm", "mean_radius_m"):
            if key in cfg:
                kwargs[key] = float(cfg[key])
        kwargs["name"] = str(cfg.get("name", "compressor"))
        kwargs["extra"] = {k: v for k, v in cfg.items() if k not in ("geometry", "losses", "characteristics")}
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path: str | Path) -> "Compressor":
        """Read a compressor description file (see ``config/compressors/mit_three_stage.yaml``).

        Parameters
        ----------
        path : str, Path or importlib.resources Traversable
            The file; read by :func:`analysis.config.load_yaml` and laid out as :meth:`from_dict` reads it.

        Returns
        -------
        Compressor
            As :meth:`from_dict` builds it from the file's mapping.

        Raises
        ------
        ValueError
            A missing file, duplicate keys, a non-YAML file or a malformed layout; the message names the file
            (and the line where YAML locates the problem).
        """
        from analysis.config import load_yaml

        try:
            cfg = load_yaml(path, what="compressor file")
        except FileNotFoundError:
            raise ValueError(f"compressor file not found: {path}") from None
        try:
            return cls.from_dict(cfg)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        except (TypeError, AttributeError) as exc:  # e.g. `geometry: 3` where a mapping belongs
            raise ValueError(
                f"{path}: expected the layout of config/compressors/mit_three_stage.yaml (mappings "
                f"geometry, losses, characteristics), found a malformed entry ({exc})"
            ) from None

    @classmethod
    def mit_three_stage(cls) -> "Compressor":
        """The MIT three-stage compressor of Table 3.2 (package data, :func:`analysis.resources.default_compressor`).

        Returns
        -------
        Compressor
        """
        from analysis.resources import default_compressor

        return cls.from_yaml(default_compressor())

    def replace(self, **changes) -> "Compressor":
        """A copy with some parameters changed (e.g. ``comp.replace(tau_f=1.0)``).

        Parameters
        ----------
        **changes
            New values of fields of the class (same units as the attributes); validated as at construction.

        Returns
        -------
        Compressor
        """
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ derived quantities
    @property
    def mu_c(self) -> float:
        """Compressor fluid inertia ``mu_r + mu_s + mu_i`` (§3.3.1)."""
        return self.mu_r + self.mu_s + self.mu_i

    @property
    def l_t(self) -> float:
        """Effective compressor length ``l1 + l4 + mu_a + mu_c`` (Eq. 3.36)."""
        return self.l1 + self.l4 + self.mu_a + self.mu_c

    @property
    def rotor_frequency_hz(self) -> float:
        """Rotor frequency in Hz (``rpm / 60``)."""
        return self.rotor_speed_rpm / 60.0

    @property
    def time_scale_s(self) -> float:
        """Seconds per unit of nondimensional time ``tau = t u_w / r``."""
        return self.mean_radius_m / self.wheel_speed_m_s

    # ------------------------------------------------------------------ characteristics
    @functools.cached_property
    def _psi_slope_coeffs(self) -> np.ndarray:
        """Coefficients of ``d psi / d phi`` (``np.polyder`` of :attr:`psi_coeffs`, formed once per compressor)."""
        return np.polyder(self.psi_coeffs)

    @functools.cached_property
    def _psi_i_slope_coeffs(self) -> np.ndarray:
        """Coefficients of ``d psi_i / d phi`` (``np.polyder`` of :attr:`psi_i_coeffs`)."""
        return np.polyder(self.psi_i_coeffs)

    def psi(self, phi):
        """Total-to-static pressure rise ``psi(phi)`` (Table 3.2).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) ``c_x / u_w``; the polynomial extrapolates outside :attr:`measured_range`.

        Returns
        -------
        float or ndarray, shape of ``phi``
            ``psi``, over ``rho u_w^2``.
        """
        return np.polyval(self.psi_coeffs, phi)

    def psi_i(self, phi):
        """Isentropic pressure rise ``psi_i(phi)`` (Table 3.2).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s).

        Returns
        -------
        float or ndarray, shape of ``phi``
            ``psi_i``, over ``rho u_w^2`` (no loss: the rise an ideal blade row gives).
        """
        return np.polyval(self.psi_i_coeffs, phi)

    def dpsi_dphi(self, phi):
        """Slope ``d psi / d phi`` of the total-to-static characteristic.

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) where the slope is taken.

        Returns
        -------
        float or ndarray, shape of ``phi``
            Slope, dimensionless (zero at the peak of the characteristic).
        """
        return np.polyval(self._psi_slope_coeffs, phi)

    def dpsi_i_dphi(self, phi):
        """Slope ``d psi_i / d phi`` of the isentropic characteristic.

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) where the isentropic slope is taken.

        Returns
        -------
        float or ndarray, shape of ``phi``
            Slope, dimensionless.
        """
        return np.polyval(self._psi_i_slope_coeffs, phi)

    def dpsi_dgamma(self, phi):
        """AGV sensitivity ``d psi / d gamma`` per radian of deflection (Table 3.2).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) of the operating point.

        Returns
        -------
        float or ndarray, shape of ``phi``
            ``d psi / d gamma``, over ``rho u_w^2`` per rad of AGV deflection ``gamma``.
        """
        return np.polyval(self.dpsi_dgamma_coeffs, phi)

    def loss(self, phi):
        """Total steady loss ``psi_i - psi`` (Eq. 3.54).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) at which the steady loss is read.

        Returns
        -------
        float or ndarray, shape of ``phi``
            Loss, over ``rho u_w^2``.
        """
        return self.rise_and_loss(phi)[1]

    def rise_and_loss(self, phi):
        """The isentropic rise ``psi_i`` and the loss ``psi_i - psi`` together, ``psi_i`` evaluated once for both
        (the numbers of :meth:`psi_i` and :meth:`loss`).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s).

        Returns
        -------
        rise, loss : float or ndarray, shape of ``phi``
            ``psi_i(phi)`` and ``psi_i(phi) - psi(phi)``, over ``rho u_w^2``.
        """
        rise = self.psi_i(phi)
        return rise, rise - self.psi(phi)

    def rise_and_loss_slopes(self, phi):
        """The slopes ``d psi_i / d phi`` and ``d (psi_i - psi) / d phi`` together, the first evaluated once for
        both (the numbers of :meth:`dpsi_i_dphi` and :meth:`loss_slope`).

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s).

        Returns
        -------
        rise_slope, loss_slope : float or ndarray, shape of ``phi``
            Dimensionless slopes.
        """
        rise_slope = self.dpsi_i_dphi(phi)
        return rise_slope, rise_slope - self.dpsi_dphi(phi)

    def loss_slope(self, phi):
        """Slope of the steady loss, ``d (psi_i - psi) / d phi``.

        Parameters
        ----------
        phi : float or array_like
            Flow coefficient(s) at which the loss is differentiated.

        Returns
        -------
        float or ndarray, shape of ``phi``
            ``d (psi_i - psi) / d phi``, dimensionless.
        """
        return self.rise_and_loss_slopes(phi)[1]

    def parameter_table(self) -> list[tuple[str, str, float]]:
        """Rows ``(symbol, description, value)`` for Table 3.2.

        Returns
        -------
        list of (str, str, float)
            One row per parameter, in the table's order; nondimensional except the mean radius (mm), wheel speed
            (m/s) and rotor speed (rpm), whose descriptions name the unit.
        """
        return [
            ("mu_r", "rotor fluid inertia", self.mu_r),
            ("mu_s", "stator fluid inertia", self.mu_s),
            ("mu_a", "AGV fluid inertia", self.mu_a),
            ("mu_i", "IGV fluid inertia", self.mu_i),
            ("b_r", "mean rotor length", self.b_r),
            ("b_s", "mean stator length", self.b_s),
            ("l1", "upstream duct length", self.l1),
            ("l4", "downstream duct length", self.l4),
            ("b_G", "Greitzer B parameter", self.b_G),
            ("x_m", "measurement station", self.x_m),
            ("r_mm", "mean radius [mm]", self.mean_radius_m * 1000.0),
            ("u_w", "wheel speed [m/s]", self.wheel_speed_m_s),
            ("rpm", "rotor speed [rpm]", self.rotor_speed_rpm),
            ("r", "reaction", self.reaction),
            ("tau_f", "loss time constant", self.tau_f),
        ]
