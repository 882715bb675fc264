"""Test-side helpers: turn generated raw files into flow harmonics with the TRUE calibration.

These deliberately do not use the simulator's internal arrays: they read the raw files with the public
readers and the truth tree, as an ideal analysis would (exact King's law, known temperature).
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from analysis import fourier
from analysis.rigdata.formats import read_hotwire_log, read_agv_log, read_manifest
from analysis.rig.instruments import KingsLaw
from analysis.rigdata.truth import read_truth


def kings_from_truth(truth) -> KingsLaw:
    k = truth["kings_law"]
    return KingsLaw(
        A=k["A"],
        B=k["B"],
        n=k["n"],
        wire_temperature_K=float(k["wire_temperature"]),
        reference_temperature_K=float(k["reference_temperature"]),
    )


def flow_from_hotwire(log, truth, wheel_speed=None):
    """Flow coefficient at each hot-wire, (n_samples, 16), using the true King's law at the run temperature."""
    kings = kings_from_truth(truth)
    T = float(truth["conditions"]["ambient_temperature"])
    u = kings.velocity(log.voltages, T)
    u_w = log.rotor_speed_hz * 2 * np.pi * 0.286 if wheel_speed is None else wheel_speed
    return u / np.asarray(u_w)[:, None]


def harmonics(flow, log, n=3):
    """Complex harmonics (n_samples, n+1) of the flow perturbation (mean over time removed)."""
    d = flow - flow.mean(axis=0, keepdims=True)
    return fourier.harmonics_from_sensors(d, np.deg2rad(log.sensor_angles_deg), n)


def two_sided_psd(x, fs, nperseg):
    """Two-sided Welch PSD of a complex signal, fftshifted: (f, P)."""
    f, P = scipy.signal.welch(x.astype(complex), fs=fs, nperseg=nperseg, return_onesided=False, window="hann")
    return np.fft.fftshift(f), np.fft.fftshift(P)


def load_run(raw_root, truth_root, run_id):
    run_dir = raw_root / run_id
    manifest = read_manifest(run_dir)
    truth = read_truth(truth_root / run_id / "truth.h5")
    hw = read_hotwire_log(run_dir / "hotwire.h5") if (run_dir / "hotwire.h5").exists() else None
    agv = read_agv_log(run_dir / "agv.h5") if (run_dir / "agv.h5").exists() else None
    return manifest, truth, hw, agv
