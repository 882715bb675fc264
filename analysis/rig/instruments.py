"""Instrument models of the rig simulator (thesis §2.3): what each sensor does to the flow.

The rig description itself (:class:`~analysis.rigdata.description.RigConfig`, the anti-alias filter's
response, the vane coefficient matrix, the Scanivalve port map) lives in :mod:`analysis.rigdata`, shared with
the measurement side. Here only what the simulator needs to *produce* the signals:

* :class:`KingsLaw` — per-wire King's law ``E^2 = (A + B U^n) (T_w - T)/(T_w - T_ref)``.
* :func:`bessel_sos` — the 4th-order Bessel anti-alias filters (200 Hz) discretized at the simulation rate.
* :func:`adc_counts` — the 16-bit A/D converter.
* :class:`Servo` — AGV servo loops (2nd order, bandwidth ~2 rotor frequencies), ±15° limit, encoders.
* :func:`one_over_f_noise` — 1/f noise.

Units: SI unless stated; angles in degrees in files and configs, radians inside computations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

from analysis.rigdata.description import RigConfig, bessel_analog


__all__ = ["KingsLaw", "bessel_sos", "adc_counts", "Servo", "one_over_f_noise"]


# =============================================================================================== hot-wires
@dataclass
class KingsLaw:
    """Per-wire King's law with temperature dependence.

    ``E^2 = (A + B U^n) (T_w - T) / (T_w - T_ref)``; ``E`` bridge voltage (V), ``U`` velocity (m/s),
    ``T`` fluid temperature (K).

    Attributes
    ----------
    A : ndarray, shape (n_wires,), V^2
    B : ndarray, shape (n_wires,), V^2 (m/s)^-n
    n : ndarray, shape (n_wires,)
    wire_temperature_K, reference_temperature_K : float
    """

    A: np.ndarray
    B: np.ndarray
    n: np.ndarray
    wire_temperature_K: float
    reference_temperature_K: float

    @classmethod
    def draw(cls, rng: np.random.Generator, rig: RigConfig) -> "KingsLaw":
        """The coefficients of one campaign's hot-wires, drawn from the rig description's spreads.

        Parameters
        ----------
        rng : numpy.random.Generator
            The campaign's generator (seeded by ``simulation.campaign_seed``).
        rig : RigConfig
            Reads ``hotwires``: ``count``, ``kings_law`` (``A_V2`` and ``B`` mean and std, ``n`` low and high),
            ``wire_temperature_K``, ``reference_temperature_K``.

        Returns
        -------
        KingsLaw
            ``A``, ``B`` (normal draws) and ``n`` (uniform draw), one per wire.
        """
        h = rig["hotwires"]
        k = h["kings_law"]
        m = h["count"]
        return cls(
            A=rng.normal(k["A_V2"]["mean"], k["A_V2"]["std"], m),
            B=rng.normal(k["B"]["mean"], k["B"]["std"], m),
            n=rng.uniform(k["n"]["low"], k["n"]["high"], m),
            wire_temperature_K=float(h["wire_temperature_K"]),
            reference_temperature_K=float(h["reference_temperature_K"]),
        )

    def _temperature_factor(self, temperature_K):
        return (self.wire_temperature_K - np.asarray(temperature_K)) / (
            self.wire_temperature_K - self.reference_temperature_K
        )

    def voltage(self, velocity, temperature_K):
        """Bridge voltage from velocity at a fluid temperature.

        Parameters
        ----------
        velocity : array_like, shape (..., n_wires)
            Velocity, m/s (negative values count as 0).
        temperature_K : float or array_like
            Fluid temperature, K, broadcastable against ``velocity``.

        Returns
        -------
        ndarray, shape (..., n_wires)
            Bridge voltage ``E``, V.
        """
        u = np.maximum(np.asarray(velocity, float), 0.0)
        e2 = (self.A + self.B * u**self.n) * self._temperature_factor(temperature_K)
        return np.sqrt(e2)

    def velocity(self, voltage, temperature_K):
        """Inverse of :meth:`voltage`: the velocity a bridge voltage means at a fluid temperature.

        Parameters
        ----------
        voltage : array_like, shape (..., n_wires)
            Bridge voltage, V.
        temperature_K : float or array_like
            Fluid temperature, K, broadcastable against ``voltage``.

        Returns
        -------
        ndarray, shape (..., n_wires)
            Velocity, m/s (0 where the voltage is below the wire's zero-flow voltage).
        """
        e2 = np.asarray(voltage, float) ** 2 / self._temperature_factor(temperature_K)
        return np.maximum((e2 - self.A) / self.B, 0.0) ** (1.0 / self.n)


def adc_counts(volts, bits: int = 16, v_range=(0.0, 5.0)):
    """Quantize volts to unsigned ADC counts (rounded, clipped to the converter's range).

    Parameters
    ----------
    volts : array_like
        Input voltage, V (any shape).
    bits : int
        Converter resolution, bits.
    v_range : tuple of float
        ``(low, high)`` input range, V.

    Returns
    -------
    counts : ndarray of uint16
        Counts, shape of ``volts``.
    conversion : float
        V per count.
    offset : float
        Voltage of count 0, V (``low``).
    """
    lo, hi = v_range
    conversion = (hi - lo) / 2**bits
    counts = np.clip(np.round((np.asarray(volts) - lo) / conversion), 0, 2**bits - 1).astype(np.uint16)
    return counts, conversion, lo


# =============================================================================================== AGVs
@dataclass
class Servo:
    """The 12 AGV servo loops: second order, natural frequency ``omega_n`` (rad/s) per vane, limit.

    Discretized exactly (zero-order hold) at the controller rate; :meth:`run` is vectorised over vanes
    (scipy.signal.lfilter).
    """

    omega_n: np.ndarray  # (12,), rad/s
    damping: float
    limit_deg: float
    fs_hz: float

    @classmethod
    def from_rig(cls, rig: RigConfig, rng: np.random.Generator, fs_hz: float) -> "Servo":
        """The servos of one run: the rig's nominal bandwidth, each vane's natural frequency drawn within the
        bandwidth mismatch.

        Parameters
        ----------
        rig : RigConfig
            Reads ``agvs``: ``servo_bandwidth_rotor_freq`` (-3 dB bandwidth in rotor frequencies ω_r),
            ``servo_damping``, ``bandwidth_mismatch`` (fraction), ``count``, ``deflection_limit_deg``.
        rng : numpy.random.Generator
            The run's generator (one uniform draw per vane).
        fs_hz : float
            Rate the servos are discretized at (:meth:`discrete`), Hz.

        Returns
        -------
        Servo
        """
        a = rig["agvs"]
        bw = 2 * np.pi * rig.rotor_frequency_hz * a["servo_bandwidth_rotor_freq"]
        # 2nd-order bandwidth (-3 dB) -> natural frequency for the given damping
        z = a["servo_damping"]
        bw_ratio = np.sqrt(1 - 2 * z**2 + np.sqrt((1 - 2 * z**2) ** 2 + 1))
        wn = bw / bw_ratio * (1 + rng.uniform(-a["bandwidth_mismatch"], a["bandwidth_mismatch"], a["count"]))
        return cls(omega_n=wn, damping=z, limit_deg=float(a["deflection_limit_deg"]), fs_hz=fs_hz)

    def state_space(self, k: int):
        """Discrete state space of vane ``k``'s servo at ``fs_hz`` (zero-order hold), for step-by-step
        closed-loop simulation.

        Parameters
        ----------
        k : int
            Vane, 0..11 (the order of the rig's vane angles).

        Returns
        -------
        Ad : ndarray, shape (2, 2)
        Bd : ndarray, shape (2, 1)
        Cd : ndarray, shape (1, 2)
            States: deflection and its rate; input the command, output the deflection (same angle unit).
        """
        w = self.omega_n[k]
        A = np.array([[0.0, 1.0], [-(w**2), -2 * self.damping * w]])
        B = np.array([[0.0], [w**2]])
        C = np.array([[1.0, 0.0]])
        Ad, Bd, Cd, _, _ = scipy.signal.cont2discrete((A, B, C, np.zeros((1, 1))), 1.0 / self.fs_hz, method="zoh")
        return Ad, Bd, Cd

    def saturate(self, commanded_deg):
        """Commands clipped to the ±``limit_deg`` deflection limit.

        Parameters
        ----------
        commanded_deg : array_like
            Vane commands, degrees (any shape, e.g. (n_ctrl, 12)).

        Returns
        -------
        ndarray
            The clipped commands, degrees, same shape.
        """
        return np.clip(commanded_deg, -self.limit_deg, self.limit_deg)

    def run(self, commanded_deg: np.ndarray) -> np.ndarray:
        """Vane deflections from saturated commands, every servo starting at rest.

        Parameters
        ----------
        commanded_deg : ndarray, shape (n_samples, 12)
            Commands at ``fs_hz``, degrees (held: :meth:`saturate` first).

        Returns
        -------
        ndarray, shape (n_samples, 12)
            Vane deflections, degrees.
        """
        out = np.empty_like(commanded_deg, dtype=float)
        for k, (b, a) in enumerate(self.discrete_all()):
            out[:, k] = scipy.signal.lfilter(b, a, commanded_deg[:, k])
        return out

    def discrete_all(self) -> list:
        """Discrete transfer function of every vane's servo at ``fs_hz`` (zero-order hold): the numbers of
        ``scipy.signal.cont2discrete((w^2, [1, 2 zeta w, w^2]), 1 / fs_hz, method="zoh")`` vane by vane, with its
        per-vane work done once.

        ``scipy.signal.cont2discrete`` of ``(num, den)`` by zero-order hold is ``tf2ss`` (controllable canonical
        form, here ``A = [[-2 zeta w, -w^2], [1, 0]]``, ``B = [1, 0]^T``, ``C = [0, w^2]``: the same numbers, as
        ``den[0] = 1`` and ``num`` has no leading part), the exponential of ``dt [[A, B], [0, 0]]`` and ``ss2tf``
        (``den = poly(Ad)``, ``num = poly(Ad - Bd C) - den``); here the exponentials (``scipy.linalg.expm``) and
        the eigenvalues of ``poly`` are taken of the 12 vanes' stacked matrices, slice by slice as for one.
        ``tests/rig/test_S5_servo_discrete.py`` compares the two bit for bit.

        Returns
        -------
        list of (ndarray, ndarray)
            ``(b, a)`` of each vane, numerator and denominator (``scipy.signal.lfilter`` order, 3 each).
        """
        w = np.asarray(self.omega_n, float)
        w2 = np.array([wk**2 for wk in self.omega_n], float)  # the scalar power of :meth:`discrete`
        em = np.zeros((w.size, 3, 3))
        em[:, 0, 0] = -(2 * self.damping * w)
        em[:, 0, 1] = -w2
        em[:, 1, 0] = 1.0
        em[:, 0, 2] = 1.0
        ms = scipy.linalg.expm((1.0 / self.fs_hz) * em)
        Ad, Bd = ms[:, :2, :2], ms[:, :2, 2:]
        C = np.zeros((w.size, 1, 2))
        C[:, 0, 1] = w2
        poles, zeros = np.linalg.eigvals(Ad), np.linalg.eigvals(Ad - Bd @ C)
        out = []
        for p, z in zip(poles, zeros):
            den = np.poly(_as_eigvals(p))
            out.append((np.poly(_as_eigvals(z)) + -1.0 * den, den))
        return out

    def response(self, frequency_hz) -> np.ndarray:
        """Continuous servo frequency responses ``omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)``.

        Parameters
        ----------
        frequency_hz : array_like, shape (n_freq,)
            Frequencies, Hz.

        Returns
        -------
        ndarray of complex, shape (12, n_freq)
            Actual over commanded deflection, per vane.
        """
        s = 2j * np.pi * np.asarray(frequency_hz, float)[None, :]
        w = self.omega_n[:, None]
        return w**2 / (s**2 + 2 * self.damping * w * s + w**2)


def _as_eigvals(roots: np.ndarray) -> np.ndarray:
    """Eigenvalues of one matrix as ``numpy.linalg.eigvals`` returns them for it alone: real when all are real (a
    stacked call returns every matrix's complex when one has a complex pair)."""
    return roots.real if np.iscomplexobj(roots) and not roots.imag.any() else roots


def bessel_sos(fs_hz: float, order: int = 4, cutoff_hz: float = 200.0) -> np.ndarray:
    """Discrete second-order sections of the analog Bessel filter at simulation rate ``fs_hz``.

    Exact discretization of the analog filter for inputs that are linear between samples (first-order
    hold), so the simulated filter has the analog filter's phase (the bilinear transform would lead it by
    ~7° at 120 Hz at a 1 kHz simulation rate). Used before the 500 Hz sampler.

    Parameters
    ----------
    fs_hz : float
        Simulation rate, Hz.
    order : int
        Filter order.
    cutoff_hz : float
        Cut-off frequency, Hz (:func:`analysis.rigdata.description.bessel_analog`).

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections (``scipy.signal.sosfilt``).
    """
    b, a = bessel_analog(order, cutoff_hz)
    bd, ad, _ = scipy.signal.cont2discrete((b, a), 1.0 / fs_hz, method="foh")
    return scipy.signal.tf2sos(np.ravel(bd), np.ravel(ad))


# =============================================================================================== noise
def one_over_f_noise(rng: np.random.Generator, n_samples: int, n_channels: int, fs: float, f_min: float) -> np.ndarray:
    """Noise with power spectral density proportional to ``1/f`` (above ``f_min``, flat below).

    Unit variance overall; deterministic for a given generator state.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the white noise (``n_channels * n_samples`` standard normal draws).
    n_samples, n_channels : int
        Length and number of the independent channels.
    fs : float
        Sample rate, Hz.
    f_min : float
        Frequency below which the spectrum is flat, Hz.

    Returns
    -------
    ndarray, shape (n_samples, n_channels)
        The noise, unit standard deviation per channel (zero mean).
    """
    import scipy.fft

    white = rng.standard_normal((n_channels, n_samples))  # channels on rows: FFTs along contiguous memory
    n_fft = scipy.fft.next_fast_len(n_samples, real=True)
    X = scipy.fft.rfft(white, n=n_fft, axis=-1)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs)
    shape = 1.0 / np.sqrt(np.maximum(f, f_min))
    shape[0] = 0.0
    X *= shape[None, :]
    x = scipy.fft.irfft(X, n=n_fft, axis=-1)[:, :n_samples]
    x /= np.maximum(x.std(axis=1, keepdims=True), 1e-300)
    return x.T
