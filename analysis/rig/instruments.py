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
        """Bridge voltage, V, from velocity (m/s) shaped (..., n_wires) at fluid temperature (K, broadcastable)."""
        u = np.maximum(np.asarray(velocity, float), 0.0)
        e2 = (self.A + self.B * u**self.n) * self._temperature_factor(temperature_K)
        return np.sqrt(e2)

    def velocity(self, voltage, temperature_K):
        """Inverse of :meth:`voltage`: velocity, m/s, shape of ``voltage`` (..., n_wires)."""
        e2 = np.asarray(voltage, float) ** 2 / self._temperature_factor(temperature_K)
        return np.maximum((e2 - self.A) / self.B, 0.0) ** (1.0 / self.n)


def adc_counts(volts, bits: int = 16, v_range=(0.0, 5.0)):
    """Quantize volts to unsigned ADC counts; returns (counts uint16, conversion V/count, offset V)."""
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
        a = rig["agvs"]
        bw = 2 * np.pi * rig.rotor_frequency_hz * a["servo_bandwidth_rotor_freq"]
        # 2nd-order bandwidth (-3 dB) -> natural frequency for the given damping
        z = a["servo_damping"]
        bw_ratio = np.sqrt(1 - 2 * z**2 + np.sqrt((1 - 2 * z**2) ** 2 + 1))
        wn = bw / bw_ratio * (1 + rng.uniform(-a["bandwidth_mismatch"], a["bandwidth_mismatch"], a["count"]))
        return cls(omega_n=wn, damping=z, limit_deg=float(a["deflection_limit_deg"]), fs_hz=fs_hz)

    def discrete(self, k: int):
        """(b, a) of vane ``k``'s servo at ``fs_hz`` (ZOH)."""
        w = self.omega_n[k]
        num, den = [w**2], [1.0, 2 * self.damping * w, w**2]
        bd, ad, _ = scipy.signal.cont2discrete((num, den), 1.0 / self.fs_hz, method="zoh")
        return np.ravel(bd), np.ravel(ad)

    def state_space(self, k: int):
        """Discrete (A, B, C) of vane ``k`` (2 states) for step-by-step closed-loop simulation."""
        w = self.omega_n[k]
        A = np.array([[0.0, 1.0], [-(w**2), -2 * self.damping * w]])
        B = np.array([[0.0], [w**2]])
        C = np.array([[1.0, 0.0]])
        Ad, Bd, Cd, _, _ = scipy.signal.cont2discrete((A, B, C, np.zeros((1, 1))), 1.0 / self.fs_hz, method="zoh")
        return Ad, Bd, Cd

    def saturate(self, commanded_deg):
        return np.clip(commanded_deg, -self.limit_deg, self.limit_deg)

    def run(self, commanded_deg: np.ndarray) -> np.ndarray:
        """Vane deflections, degrees, shape (n, 12), from saturated commands (n, 12) starting at rest."""
        out = np.empty_like(commanded_deg, dtype=float)
        for k in range(commanded_deg.shape[1]):
            b, a = self.discrete(k)
            out[:, k] = scipy.signal.lfilter(b, a, commanded_deg[:, k])
        return out

    def response(self, frequency_hz) -> np.ndarray:
        """Continuous servo frequency responses, shape (12, n_freq)."""
        s = 2j * np.pi * np.asarray(frequency_hz, float)[None, :]
        w = self.omega_n[:, None]
        return w**2 / (s**2 + 2 * self.damping * w * s + w**2)


def bessel_sos(fs_hz: float, order: int = 4, cutoff_hz: float = 200.0) -> np.ndarray:
    """Discrete second-order sections of the analog Bessel filter at simulation rate ``fs_hz``.

    Exact discretization of the analog filter for inputs that are linear between samples (first-order
    hold), so the simulated filter has the analog filter's phase (the bilinear transform would lead it by
    ~7° at 120 Hz at a 1 kHz simulation rate). Used before the 500 Hz sampler.
    """
    b, a = bessel_analog(order, cutoff_hz)
    bd, ad, _ = scipy.signal.cont2discrete((b, a), 1.0 / fs_hz, method="foh")
    return scipy.signal.tf2sos(np.ravel(bd), np.ravel(ad))


# =============================================================================================== noise
def one_over_f_noise(rng: np.random.Generator, n_samples: int, n_channels: int, fs: float, f_min: float) -> np.ndarray:
    """Noise with power spectral density proportional to ``1/f`` (above ``f_min``, flat below).

    Unit variance overall; shape (n_samples, n_channels); deterministic for a given generator state.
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
