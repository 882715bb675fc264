"""The rig description: what the measurement side needs to know about the MIT three-stage rig (thesis §2.3).

Shared by the rig simulator (which writes logs as these instruments would) and the measurement processing
(which reads them); neither owns it.

* :class:`RigConfig` — the rig description (``config/rigs/mit_three_stage.yaml``): angles, stations.
* :func:`bessel_analog`, :func:`bessel_response` — the 4th-order Bessel anti-alias filters (200 Hz).
* :func:`vane_coefficient_matrix` — 12 discrete vanes (piecewise-constant deflection) → Fourier coefficients.
* :func:`scanivalve_ports` — the port map of the 48-channel Scanivalve.

Units: SI unless stated; angles in degrees in files and configs, radians inside computations.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis import fourier

__all__ = ["RigConfig", "bessel_analog", "bessel_response", "vane_coefficient_matrix", "scanivalve_ports"]


@dataclass
class RigConfig:
    """The rig description read from ``config/rigs/<rig>.yaml`` (see that file for every field)."""

    data: dict
    path: Path | None = None

    @classmethod
    def from_yaml(cls, path) -> "RigConfig":
        """Read a rig description (a path or an :mod:`importlib.resources` file; :func:`analysis.config.load_yaml`).

        Parameters
        ----------
        path : str, Path or importlib.resources Traversable
            ``config/rigs/<rig>.yaml``.

        Returns
        -------
        RigConfig
            The description, ``path`` kept for messages.

        Raises
        ------
        ValueError
            Not valid YAML (:func:`analysis.config.load_yaml`), or a section missing (``hotwires``, ``agvs``,
            ``pitot_probes``, ``static_taps``, ``scanivalve``, ``nominal``, ``control``).
        """
        from analysis.config import load_yaml

        path = path if hasattr(path, "read_text") else Path(path)
        data = load_yaml(path, what="rig description")
        for key in ("hotwires", "agvs", "pitot_probes", "static_taps", "scanivalve", "nominal", "control"):
            if key not in data:
                raise ValueError(f"{path}: rig configuration has no section '{key}'")
        return cls(data=data, path=path)

    @classmethod
    def mit_three_stage(cls) -> "RigConfig":
        """The MIT three-stage rig (package data, :func:`analysis.resources.default_rig`).

        Returns
        -------
        RigConfig
            ``config/rigs/mit_three_stage.yaml`` read by :meth:`from_yaml`.
        """
        from analysis.resources import default_rig

        return cls.from_yaml(default_rig())

    def __getitem__(self, key):
        return self.data[key]

    @staticmethod
    def _ring(count, first, spacing):
        return (first + spacing * np.arange(count)) % 360.0

    @property
    def hotwire_angles_deg(self) -> np.ndarray:
        """Shape (16,), degrees."""
        h = self.data["hotwires"]
        return self._ring(h["count"], h["first_angle_deg"], h["spacing_deg"])

    @property
    def vane_angles_deg(self) -> np.ndarray:
        """AGV centre angles, shape (12,), degrees."""
        a = self.data["agvs"]
        return self._ring(a["count"], a["first_angle_deg"], a["spacing_deg"])

    @property
    def pitot_angles_deg(self) -> np.ndarray:
        """Total-static Pitot probes, 5° from every other hot-wire, shape (8,), degrees."""
        p = self.data["pitot_probes"]
        return (self.hotwire_angles_deg[:: p["hotwire_stride"]][: p["count"]] + p["offset_from_hotwire_deg"]) % 360.0

    @property
    def upstream_tap_angles_deg(self) -> np.ndarray:
        t = self.data["static_taps"]["upstream"]
        return self._ring(t["count"], t["first_angle_deg"], t["spacing_deg"])

    @property
    def downstream_tap_angles_deg(self) -> np.ndarray:
        t = self.data["static_taps"]["downstream"]
        return self._ring(t["count"], t["first_angle_deg"], t["spacing_deg"])

    @property
    def axial_station(self) -> float:
        return float(self.data["hotwires"]["axial_station"])

    @property
    def rotor_frequency_hz(self) -> float:
        return self.data["nominal"]["rotor_speed_rpm"] / 60.0

    @property
    def time_scale_s(self) -> float:
        """Seconds per unit of nondimensional time ``tau = t u_w / r``."""
        n = self.data["nominal"]
        return n["mean_radius_m"] / n["wheel_speed_m_s"]


#: The coefficients ``(b, a)`` of :func:`bessel_analog` for the filters the workflow uses (the DAQ's 4th-order
#: 200 Hz anti-alias filter, config ``processing.transfer.anti_alias``), bit for bit as :func:`scipy.signal.bessel`
#: returns them (``float.hex``; ``tests/rigdata/test_I_bessel_response.py`` checks them against SciPy): a job
#: that only divides the filter out of a transfer function then never imports :mod:`scipy.signal` (about 1 s of
#: CPU). Any other filter is designed by SciPy.
_BESSEL_COEFFICIENTS = {
    (4, 200.0): (
        ("0x1.7d9db529cc131p+43",),
        (
            "0x1.0000000000000p+0",
            "0x1.73896a54679d4p+12",
            "0x1.e54b9ec1a88a5p+23",
            "0x1.48ae5fa6a2333p+34",
            "0x1.7d9db529cc12ap+43",
        ),
    ),
}


@functools.lru_cache(maxsize=None)
def _bessel_coefficients(order: int, cutoff_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` of the analog Bessel low-pass, read-only, designed once per process (:func:`bessel_analog`)."""
    known = _BESSEL_COEFFICIENTS.get((order, cutoff_hz))
    if known is not None:
        b, a = (np.array([float.fromhex(v) for v in c]) for c in known)
    else:
        import scipy.signal

        b, a = scipy.signal.bessel(order, 2 * np.pi * cutoff_hz, btype="low", analog=True, norm="mag")
    b.flags.writeable = False
    a.flags.writeable = False
    return b, a


def bessel_analog(order: int = 4, cutoff_hz: float = 200.0):
    """Analog Bessel low-pass (``b``, ``a``) in s [rad/s], -3 dB at ``cutoff_hz`` (``norm='mag'``).

    Parameters
    ----------
    order : int
        Filter order.
    cutoff_hz : float
        The -3 dB frequency (Hz).

    Returns
    -------
    b, a : ndarray
        Numerator and denominator polynomial coefficients in s (s in rad/s), highest power first
        (:func:`scipy.signal.bessel` with ``analog=True``; the workflow's filter from :data:`_BESSEL_COEFFICIENTS`,
        the same numbers). Fresh copies: the caller may change them.
    """
    b, a = _bessel_coefficients(order, float(cutoff_hz))
    return b.copy(), a.copy()


def _polyval(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Horner's rule, highest power first, in the order of :func:`scipy.signal.freqs` (the same bits)."""
    y = np.zeros_like(s)
    for coefficient in p:  # loop over the filter's coefficients (order + 1), not samples
        y = y * s + coefficient
    return y


def bessel_response(frequency_hz, order: int = 4, cutoff_hz: float = 200.0) -> np.ndarray:
    """Complex frequency response of the analog anti-alias filter at ``frequency_hz`` (any sign).

    The filter is designed once per process (:func:`bessel_analog`) and evaluated as :func:`scipy.signal.freqs`
    does (``b(s) / a(s)`` at ``s = i 2 pi f``, Horner's rule), without importing :mod:`scipy.signal`.

    Parameters
    ----------
    frequency_hz : float or array_like
        Frequencies (Hz), any shape; negative frequencies give the complex conjugate response.
    order : int
        Filter order (:func:`bessel_analog`).
    cutoff_hz : float
        The -3 dB frequency (Hz).

    Returns
    -------
    ndarray of complex, shape of ``frequency_hz`` ((1,) for a scalar)
        H(i 2π f), dimensionless.
    """
    b, a = _bessel_coefficients(order, float(cutoff_hz))
    s = 1j * np.atleast_1d(2 * np.pi * np.asarray(frequency_hz, float))
    return _polyval(b, s) / _polyval(a, s)


def vane_coefficient_matrix(vane_angles_deg, n: int, spacing_deg: float | None = None) -> np.ndarray:
    """Fourier coefficients of the piecewise-constant deflection of discrete vanes.

    Vane ``k`` turns the flow in the sector ``theta_k ± spacing/2``. ``gamma(theta) = sum_k gamma_k
    1_sector_k(theta)`` has coefficients ``M @ gamma_vanes``: ``f0 = mean``, ``c_n = (2/pi n) sum_k
    gamma_k sin(n h) cos(n theta_k)`` (``h`` half-sector), ``s_n`` with ``sin(n theta_k)``.

    Parameters
    ----------
    vane_angles_deg : array_like, shape (n_vanes,)
        Centre angles θ_k of the vanes (deg), as :attr:`RigConfig.vane_angles_deg`.
    n : int
        Highest harmonic of the coefficients.
    spacing_deg : float, optional
        Width of the sector one vane turns (deg); default ``360 / n_vanes``.

    Returns
    -------
    ndarray, shape (2n+1, n_vanes)
        ``M``: the real Fourier coefficients ``[f0, c1, s1, ..., cn, sn]`` (thesis Eq. 3.2) of γ(θ) are
        ``M @ gamma_vanes`` (vane deflections γ_k in any angle unit; the coefficients carry the same unit).
    """
    th = np.deg2rad(np.asarray(vane_angles_deg, float))
    K = th.size
    h = np.deg2rad(spacing_deg if spacing_deg is not None else 360.0 / K) / 2
    M = np.empty((fourier.n_coefficients(n), K))
    M[0] = 2 * h / (2 * np.pi)
    k = np.arange(1, n + 1)[:, None]
    # c_n = (1/pi) int gamma cos(n theta) = (1/pi) sum_k gamma_k (2/n) sin(n h) cos(n theta_k)
    w = (2.0 / (np.pi * k)) * np.sin(k * h)
    M[1::2] = w * np.cos(k * th[None, :])
    M[2::2] = w * np.sin(k * th[None, :])
    return M


def scanivalve_ports(rig: RigConfig) -> list[tuple[int, str, str, float]]:
    """Port map: list of (port, channel name, quantity, angle_deg).

    quantity is one of ``upstream_static``, ``downstream_static``, ``pitot_total``, ``pitot_static``,
    ``screen_total``, ``screen_static``, ``orifice_dp``.

    Parameters
    ----------
    rig : RigConfig
        The rig description (static taps, Pitot probes, ``screen_pitot_probes.angles_deg``, ``scanivalve.channels``).

    Returns
    -------
    list of (int, str, str, float)
        ``(port, channel, quantity, angle_deg)`` per port, ports numbered from 1 in the order upstream taps,
        downstream taps, Pitot total/static pairs, screen Pitot total/static pairs, orifice (angle NaN); angles
        in degrees.

    Raises
    ------
    ValueError
        More ports needed than the scanner's ``scanivalve.channels``.
    """
    ports = []
    p = 1
    for i, a in enumerate(rig.upstream_tap_angles_deg):
        ports.append((p, f"upstream_static_{i + 1:02d}", "upstream_static", float(a)))
        p += 1
    for i, a in enumerate(rig.downstream_tap_angles_deg):
        ports.append((p, f"downstream_static_{i + 1:02d}", "downstream_static", float(a)))
        p += 1
    for i, a in enumerate(rig.pitot_angles_deg):
        ports.append((p, f"pitot_total_{i + 1:02d}", "pitot_total", float(a)))
        p += 1
        ports.append((p, f"pitot_static_{i + 1:02d}", "pitot_static", float(a)))
        p += 1
    for i, a in enumerate(rig["screen_pitot_probes"]["angles_deg"]):
        ports.append((p, f"screen_total_{i + 1:02d}", "screen_total", float(a)))
        p += 1
        ports.append((p, f"screen_static_{i + 1:02d}", "screen_static", float(a)))
        p += 1
    ports.append((p, "orifice_dp", "orifice_dp", float("nan")))
    if p > rig["scanivalve"]["channels"]:
        raise ValueError(f"{rig.path}: {p} Scanivalve ports needed; the scanner has {rig['scanivalve']['channels']}")
    return ports
