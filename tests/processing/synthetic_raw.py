"""A tiny hand-made raw run written with analysis.rigdata.formats writers (known answers, controlled defects).

Independent of the simulator: a forced run whose flow harmonic 1 responds to a co-rotating AGV wave
through a known complex gain, 16 King's-law hot-wires, a 60-tooth pick-up, an AGV log on an offset clock.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.processing.calibration import KingFit
from analysis.rigdata import formats as rf

FS = 500.0
F_ROT = 40.0
R_MEAN = 0.286
U_W = 2 * np.pi * F_ROT * R_MEAN
KINGS = [(1.4 + 0.01 * w, 0.85, 0.42 + 0.002 * w) for w in range(16)]
ANGLES = np.arange(16) * 22.5
VANES = 15.0 + 30.0 * np.arange(12)
X_M = -0.6


def king_fits(u_range=(6.0, 60.0)):
    return [KingFit(w, A, B, n, u_range[0], u_range[1], 0.0, 0.0, 24, A, B) for w, (A, B, n) in enumerate(KINGS)]


def write_forced_run(
    root: Path,
    run_id: str = "f001",
    *,
    duration_s=20.0,
    f_exc=0.4,
    harmonic=1,
    amp_deg=3.0,
    direction="co",
    gain=0.3 - 0.2j,
    noise=0.002,
    mean_flow=0.5,
    seed=0,
    dead_wire=None,
    nan_burst=None,
    no_excitation=False,
    clock_offset=0.3001234,
    drift_ppm=60.0,
):
    """Write one forced run; returns (run_dir, true gain). ``gain`` maps gamma_q [rad] -> phi_q at x_m."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * FS)
    t = np.arange(n) / FS
    sign = 1 if direction == "co" else -1
    w = 2 * np.pi * f_exc * F_ROT * sign
    a = np.deg2rad(amp_deg) * (0 if no_excitation else 1)
    gam_q = a * np.exp(1j * w * t)  # complex harmonic of the AGV deflection (rad)
    phi_q_xm = gain * gam_q
    th = np.deg2rad(ANGLES)
    phi = mean_flow + np.real(phi_q_xm[:, None] * np.exp(-1j * harmonic * th[None, :]))
    phi = phi + noise * rng.standard_normal(phi.shape)
    U = phi * U_W
    A = np.array([k[0] for k in KINGS])
    B = np.array([k[1] for k in KINGS])
    nn = np.array([k[2] for k in KINGS])
    E = np.sqrt(A + B * U**nn)
    if dead_wire is not None:
        E[:, dead_wire] = 0.0
    counts, conv, off = (np.clip(np.round(E / (5.0 / 2**16)), 0, 2**16 - 1).astype(np.uint16), 5.0 / 2**16, 0.0)
    if nan_burst is not None:
        counts[nan_burst[0] : nan_burst[1], :] = 0
    run_dir = Path(root) / run_id
    trig_daq = 0.0  # the trigger is the first sample of the record (docs/raw-formats.md)
    rf.write_hotwire_log(
        run_dir / "hotwire.h5",
        counts=counts,
        conversion=conv,
        offset=off,
        adc_bits=16,
        starting_time=0.0,
        sensor_angles_deg=ANGLES,
        probe_ids=[f"HW{i + 1:02d}" for i in range(16)],
        axial_station=X_M,
        session_start_time="2026-01-01T00:00:00",
        trigger_time=trig_daq,
        trigger_id=7,
        rotor_pickup=np.full(n, F_ROT * 60 * 1e-3),
        rotor_pickup_volts_per_hz=1e-3,
        rotor_pickup_teeth=60,
        throttle=np.full(n, 0.5),
        screen_angle_deg=0.0,
    )
    # controller clock: t_c = t_daq (1 + drift) + offset, 2 kHz ticks; commands held at the 500 Hz DAQ ticks
    d = drift_ppm * 1e-6
    c0 = np.ceil(clock_offset * 2000) / 2000
    na = int(duration_s * 2000) - 4
    tc = c0 + np.arange(na) / 2000.0
    tdaq = (tc - clock_offset) / (1 + d)
    gam_a = a * np.exp(1j * w * tdaq)
    defl = np.real(gam_a[:, None] * np.exp(-1j * harmonic * np.deg2rad(VANES)[None, :]))  # rad
    enc = np.round(np.rad2deg(defl) / (360 / 4096)).astype(np.int32)
    tick = np.floor(tdaq * FS + 1e-9) / FS
    cmd = np.real(a * np.exp(1j * w * tick)[:, None] * np.exp(-1j * harmonic * np.deg2rad(VANES)[None, :]))
    trig_c = np.ceil((trig_daq * (1 + d) + clock_offset) * 2000) / 2000
    rf.write_agv_log(
        run_dir / "agv.h5",
        encoder_counts=enc,
        commanded_deg=np.rad2deg(cmd),
        vane_angles_deg=VANES,
        starting_time=c0,
        trigger_time=trig_c,
        trigger_id=7,
        session_start_time="2026-01-01T00:00:00",
    )
    row = {
        "run_id": run_id,
        "kind": "forced",
        "distortion": "uniform",
        "distortion_magnitude": 0.0,
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": mean_flow,
        "end_flow": float("nan"),
        "flow_label": "phi0.5",
        "controller": "none",
        "excitation_harmonic": harmonic,
        "excitation_frequency": f_exc,
        "excitation_amplitude_deg": amp_deg,
        "excitation_direction": direction,
        "duration_s": duration_s,
        "settle_s": 0.0,
        "seed": seed,
        "rig_variant": "nominal",
    }
    rf.write_manifest(
        run_dir,
        {
            "format": "stallscope-run-manifest",
            "run_id": run_id,
            "kind": "forced",
            "files": [{"file": "hotwire.h5", "instrument": "hotwire"}, {"file": "agv.h5", "instrument": "agv"}],
            "run": row,
        },
    )
    return run_dir, gain
