"""The signals that drive a simulated run: process noise, the excitation, the disturbances at the measurement plane.

* process noise ``[dp_t1 (2N+1), dp_s6]`` with a ``1/f`` spectrum (§4.3), harmonics decaying;
* the commanded excitation at the 12 vanes (counter- or co-rotating travelling wave of one harmonic);
* a once-per-revolution pattern (``+1 omega_r`` in harmonics 0..3, stronger with distortion, §4.2.2) and a
  rotor-locked modulation ``dphi (1 + eps cos(theta - tau))`` of the flow perturbation (sidebands ``omega_r ± omega_1``).
"""

from __future__ import annotations

import numpy as np

from analysis import fourier
from analysis.rig.instruments import one_over_f_noise

__all__ = ["process_noise", "excitation", "once_per_rev_amplitudes", "disturbance_terms"]


def process_noise(sim, rng, n_sim, m) -> np.ndarray:
    """Process noise at the simulation rate, shape (n_sim, m + 1): ``m = 2N+1`` inlet total-pressure
    coefficients (rms ``p_t1_rms e^{-harmonic_decay n}``) and the plenum pressure (``p_s6_rms``), over ``rho u_w^2``.

    Parameters
    ----------
    sim : run context
        Reads ``sim.s["process_noise"]`` (``f_min_rotor`` in rotor frequencies, ``p_t1_rms``, ``harmonic_decay``,
        ``p_s6_rms``), ``sim.rig.rotor_frequency_hz`` (Hz), ``sim.fs`` (simulation rate, Hz) and ``sim.N``
        (harmonics of the model).
    rng : numpy.random.Generator
    n_sim : int
        Samples at the simulation rate.
    m : int
        Inlet coefficients, ``2N+1``.

    Returns
    -------
    ndarray, shape (n_sim, m + 1)
        ``1/f`` noise (§4.3) from ``f_min_rotor`` up: columns ``[dp_t1 f0, c1, s1, ..., dp_s6]``, over ``rho u_w^2``.
    """
    pc = sim.s["process_noise"]
    f_min = pc["f_min_rotor"] * sim.rig.rotor_frequency_hz
    W = one_over_f_noise(rng, n_sim, m + 1, sim.fs, f_min)
    hidx = fourier.harmonic_index(sim.N)
    W[:, :m] *= pc["p_t1_rms"] * np.exp(-pc["harmonic_decay"] * hidx)[None, :]
    W[:, m] *= pc["p_s6_rms"]
    return W


def excitation(sim, row, t) -> np.ndarray:
    """Commanded excitation at the vanes, shape (n, 12), degrees, at times ``t`` (s, shape (n,)); zero unless forced.

    A travelling wave of one harmonic q with complex harmonic ``gamma_q = A e^{+i w t}`` (co-rotating, Eq. 3.75)
    or ``A e^{-i w t}`` (counter-rotating), synthesised at the vane angles by :mod:`analysis.fourier`.

    Parameters
    ----------
    sim : run context
        Reads ``sim.theta_a`` (vane angles, rad, shape (12,)) and ``sim.rig.rotor_frequency_hz`` (Hz).
    row : dict
        Run-sheet row: ``kind``; for a forced run ``excitation_harmonic`` (q), ``excitation_frequency`` (rotor
        frequencies), ``excitation_amplitude_deg`` (A, deg) and ``excitation_direction`` (``co``, ``counter``).
    t : ndarray, shape (n,)
        Times, s.

    Returns
    -------
    ndarray, shape (n, 12)
        AGV deflection command gamma at each vane, deg.
    """
    if row["kind"] != "forced":
        return np.zeros((t.size, 12))
    q = int(row["excitation_harmonic"])
    f = float(row["excitation_frequency"]) * sim.rig.rotor_frequency_hz
    amp = float(row["excitation_amplitude_deg"])
    sign = {"counter": 1.0, "co": -1.0, "none": -1.0}[row["excitation_direction"]]
    # counter-rotating: cos(q theta + w t) (complex harmonic ~ e^{-i w t}); co-rotating: cos(q theta - w t)
    h = np.zeros((t.size, q + 1), dtype=complex)
    h[:, q] = amp * np.exp(-1j * sign * 2 * np.pi * f * t)
    return fourier.synthesize(fourier.from_complex_harmonics(h), sim.theta_a)


def once_per_rev_amplitudes(sim, row) -> np.ndarray:
    """Once-per-revolution amplitudes of harmonics 0..3 (flow coefficient), shape (4,): uniform part + per dynamic head.

    Parameters
    ----------
    sim : run context
        Reads ``sim.s["once_per_rev"]``: ``uniform`` and ``per_dynamic_head`` (each 4 values, dimensionless).
    row : dict
        Run-sheet row: ``distortion_magnitude`` (inlet dynamic heads).

    Returns
    -------
    ndarray, shape (4,)
        Amplitude of the ``+1 omega_r`` wave in harmonics 0..3 (flow coefficient, dimensionless).
    """
    c = sim.s["once_per_rev"]
    return np.asarray(c["uniform"]) + float(row["distortion_magnitude"]) * np.asarray(c["per_dynamic_head"])


def disturbance_terms(sim, row, rng, tau):
    """Once-per-revolution additive pattern and the rotor-locked modulation factor at the hot-wires.

    Parameters
    ----------
    sim : run context
        Reads ``sim.theta_s`` (hot-wire angles, rad, shape (16,)), ``sim.s["once_per_rev"]`` and
        ``sim.s["modulation"]["epsilon"]`` (dimensionless).
    row : dict
        Run-sheet row (``distortion_magnitude``).
    rng : numpy.random.Generator
        Draws the four harmonic phases, then the modulation phase (rad).
    tau : ndarray, shape (n,)
        Nondimensional time.

    Returns
    -------
    d : ndarray, shape (n, 16)
        Additive once-per-revolution flow-coefficient pattern at the hot-wires.
    modulation : ndarray, shape (n, 16)
        Factor ``1 + eps cos(theta - tau - phase)`` of the flow perturbation at the hot-wires.
    """
    amp = once_per_rev_amplitudes(sim, row)
    phase = rng.uniform(0, 2 * np.pi, 4)
    # complex harmonic n: amp_n e^{i(tau + phase_n)}, a once-per-revolution wave co-rotating with the rotor
    h = amp[None, :] * np.exp(1j * (tau[:, None] + phase[None, :]))  # (n, 4)
    d = fourier.synthesize(fourier.from_complex_harmonics(h), sim.theta_s)
    eps = float(sim.s["modulation"]["epsilon"])
    phase_m = rng.uniform(0, 2 * np.pi)
    # 1 + eps cos(theta - tau - phase_m): harmonic 0 = 1, harmonic 1 = eps e^{i(tau + phase_m)}
    hm = np.ones((tau.size, 2), dtype=complex)
    hm[:, 1] = eps * np.exp(1j * (tau + phase_m))
    modulation = fourier.synthesize(fourier.from_complex_harmonics(hm), sim.theta_s)
    return d, modulation
