"""Write a *recorded* campaign folder with h5py / yaml / plain text from ``docs/raw-formats.md`` alone.

Nothing here imports the simulator (``analysis.rig``) or the project's writers
(``analysis.rigdata.formats.write_*``): every file is written as the format document describes it, so the
tests that use this module check the document as much as the readers. Signals are synthesised with a
*known* ground truth that :func:`write_campaign` returns.

Public API
----------
``standard_spec(seed, *, forced=..., duration_s=4.0, ...) -> dict``
    A campaign spec: the §2.4.1 calibration set (3 runs: 600 rpm φ 0.50, 1500 rpm φ 0.60, 2400 rpm φ 0.78,
    8 files each in the documented order), a steady Scanivalve scan, a noise run and forced runs
    (``forced`` = list of ``(frequency [rotor freqs], direction 'counter'|'co')``, harmonic 1, 2 deg).
``write_campaign(root, spec) -> truth``
    Writes ``root/runs.tsv`` and ``root/<run_id>/{manifest.yaml, hotwire*.h5, agv.h5, scanivalve*.txt}``.
``g11_model(w, spec) -> complex``
    The known transfer function from the AGV harmonic-1 input (rad, the piecewise-constant 30 deg sector
    pattern of the *actual* vane deflections) to the flow-coefficient harmonic 1 at the sensor station
    x_m, at the signed frequency ``w`` (rotor frequencies; + = co-rotating): ``K / (i w - lam)``.
``quantizer_gain(amplitude_deg, step_deg) -> float``
    Describing function of the rounding encoder for a sine (independent formula, for tests).

``truth`` (dict): ``kings`` {A, B, n: (16,) arrays, wire_temperature_K, reference_temperature_K},
``runs`` {run_id: {kind, rotor_hz, mean_flow, temperature_K, temperature_drift_K_s, clock_offset_s,
clock_drift, frequency (signed, rotor freqs), g11, u1 (true input correlation, rad), f0_hz, ...}}.

Physics (as documented): per-wire King's law ``E^2 = (A + B U^n)(T_w - T)/(T_w - T_ref)`` with the fluid
temperature drifting linearly within a record; velocity ``U = u_w phi`` with ``u_w = 2 pi r f_rot`` at the
*actual* shaft speed (pick-up), r = 0.286 m; bridge voltages through the 4th-order Bessel anti-alias filter
(200 Hz, -3 dB), 16-bit 0-5 V ADC; flow harmonics ``c_n + i s_n`` with ``phi(theta) = Re sum a_n e^{-i n theta}``;
AGV deflections = 2nd-order servo response (bandwidth 2 rotor freqs, damping 0.7, +-3 % mismatch) to the
500 Hz held command, read by a 4096-count encoder (rounded to the nearest count) at 2 kHz on the controllers'
clock ``t_c = offset + (1 + drift) t_daq`` (offset +-0.5 s, drift +-80 ppm), which latches the trigger and the
command updates at its next 0.5 ms tick.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

FS_HW = 500.0
FS_AGV = 2000.0
CPR = 4096
Q_DEG = 360.0 / CPR
R_MEAN = 0.286
TW, TREF = 523.15, 293.15
R_GAS = 287.05
INH2O = 249.08891
HW_ANGLES = 22.5 * np.arange(16)
VANE_ANGLES = 15.0 + 30.0 * np.arange(12)
PITOT_ANGLES = 5.0 + 45.0 * np.arange(8)
TAP_ANGLES = 11.25 + 45.0 * np.arange(8)
SCREEN_PROBES = (0.0, 180.0)
CONVERSION = 5.0 / 65536
SECTOR = np.sin(np.deg2rad(15.0)) / np.deg2rad(15.0)  # sin(n h)/(n h), n = 1, h = 15 deg

__all__ = ["standard_spec", "write_campaign", "g11_model", "quantizer_gain", "bessel4", "Q_DEG"]


# ------------------------------------------------------------------------------------------ models
def g11_model(w, spec: dict | None = None):
    """Known g11 at signed frequency ``w`` (rotor frequencies): ``K / (i w - lam)``, per radian."""
    s = spec or {}
    K = complex(s.get("g_gain", 0.35))
    lam = complex(s.get("g_pole", -0.10 + 0.30j))
    return K / (1j * np.asarray(w, float) - lam)


def bessel4(f_hz, cutoff_hz: float = 200.0):
    """4th-order Bessel low pass, -3 dB at ``cutoff_hz`` (any sign of frequency), written out.

    Reverse Bessel polynomial ``105 + 105 x + 45 x^2 + 10 x^3 + x^4`` in ``x = s / w0``, with ``w0`` chosen so
    that ``|H(i 2 pi f_c)| = 1/sqrt(2)`` (scipy's ``norm='mag'``).
    """
    from scipy.optimize import brentq

    poly = lambda x: 105 + 105 * x + 45 * x**2 + 10 * x**3 + x**4  # noqa: E731
    k = brentq(lambda k: abs(105 / poly(1j * k)) - 2**-0.5, 0.1, 10.0)  # |H(i k)| = -3 dB at k = w_c / w0
    w0 = 2 * np.pi * cutoff_hz / k
    return 105 / poly(1j * 2 * np.pi * np.asarray(f_hz, float) / w0)


def quantizer_gain(amplitude_deg, step_deg: float = Q_DEG):
    """Describing function (fundamental gain) of ``step * round(x / step)`` for ``x = A cos``.

    ``N(A) = (4 q / (pi A)) sum_{k=1}^{M} sqrt(1 - ((k - 1/2) q / A)^2)``, ``M = floor(A/q + 1/2)``.
    """
    A = np.atleast_1d(np.asarray(amplitude_deg, float))
    out = np.ones_like(A)
    for i, a in enumerate(A):
        m = int(np.floor(a / step_deg + 0.5))
        if m < 1 or a <= 0:
            out[i] = 0.0
            continue
        k = np.arange(1, m + 1)
        out[i] = 4 * step_deg / (np.pi * a) * np.sum(np.sqrt(1 - ((k - 0.5) * step_deg / a) ** 2))
    return out if np.ndim(amplitude_deg) else float(out[0])


def _servo(f_hz, f_rot, mismatch):
    """2nd-order servo at signed frequency (per vane), with the 500 Hz hold's half-sample delay."""
    wn = 2 * 2 * np.pi * f_rot * (1 + mismatch)
    s = 2j * np.pi * f_hz
    return wn**2 / (s**2 + 2 * 0.7 * wn * s + wn**2) * np.exp(-1j * np.pi * f_hz / FS_HW)


def _profile(theta_rel_deg, depth):
    """Velocity ratio of the screen pattern (1 outside a 120 deg sector centred at 180 deg)."""
    x = np.deg2rad((np.asarray(theta_rel_deg) - 180.0 + 180.0) % 360.0 - 180.0)
    return 1.0 - depth * np.where(np.abs(x) < np.pi / 3, 0.5 * (1 + np.cos(3 * x)), 0.0)


def _kings_E(U, A, B, n, T):
    return np.sqrt((A + B * np.power(np.maximum(U, 0.1), n)) * (TW - T) / (TW - TREF))


def _filter_fft(x, fs):
    """Apply the anti-alias filter along axis 0 (circular, FFT)."""
    n = x.shape[0]
    f = np.fft.fftfreq(n, 1 / fs)
    return np.real(np.fft.ifft(np.fft.fft(x, axis=0) * bessel4(f)[:, None], axis=0))


# ------------------------------------------------------------------------------------------ writers
def _h5(path):
    import h5py

    return h5py.File(path, "w", libver=("v108", "v108"), track_order=True)


def _ds(g, name, data, unit, **attrs):
    d = g.create_dataset(name, data=data)
    d.attrs["unit"] = unit
    for k, v in attrs.items():
        d.attrs[k] = v
    return d


def _root(f, fmt, run_id, campaign, T, start):
    f.attrs["format"] = fmt
    f.attrs["format_version"] = "1.0"
    f.attrs["session_start_time"] = start
    f.attrs["run_id"] = run_id
    f.attrs["campaign"] = campaign
    f.attrs["ambient_temperature_K"] = float(T)
    f.attrs["instrument"] = "docwriter (tests/recorded)"


def write_hotwire(path, *, E, t0, f_rot_series, screen_deg, trigger_id, run_id, campaign, T0, start):
    """``hotwire*.h5`` from bridge voltages ``E`` (n, 16) V after the anti-alias filter."""
    counts = np.clip(np.round(E / CONVERSION), 0, 65535).astype(np.uint16)
    with _h5(path) as f:
        _root(f, "stallscope-hotwire", run_id, campaign, T0, start)
        g = f.create_group("acquisition").create_group("hotwire")
        _ds(
            g,
            "data",
            counts,
            "V",
            conversion=CONVERSION,
            offset=0.0,
            adc_bits=16,
            filter="4th-order Bessel, 200 Hz (-3 dB)",
        )
        _ds(g, "starting_time", float(t0), "s", rate=FS_HW, clock="daq")
        _ds(g, "sensor_angles", HW_ANGLES, "deg")
        _ds(g, "probe_ids", np.array([f"HW{k + 1:02d}".encode() for k in range(16)]), "none")
        _ds(g, "axial_station", -0.6, "mean radii")
        acq = f["acquisition"]
        _ds(
            acq.create_group("rotor_pickup"),
            "data",
            (f_rot_series * 60 * 0.001).astype(np.float32),
            "V",
            teeth=60,
            volts_per_hz=0.001,
        )
        _ds(acq.create_group("throttle"), "data", np.full(E.shape[0], 0.5, np.float32), "fraction open")
        _ds(acq.create_group("trigger"), "time", float(t0), "s", trigger_id=int(trigger_id), clock="daq")
        _ds(f.create_group("general"), "screen_angle", float(screen_deg), "deg")


def write_scan(path, *, run_id, start, screen_deg, p_amb, T, pressures_Pa: dict):
    """``scanivalve*.txt``: header + ``port, channel, pressure`` (inH2O), ports in the documented order."""
    lines = [
        "# Scanivalve DSA scan",
        "# scanner: Scanivalve 48-channel, reference port vented to ambient",
        f"# run_id: {run_id}",
        f"# date: {start}",
        "# unit: inH2O",
        f"# screen_angle: {screen_deg:.3f} deg",
        f"# ambient_pressure: {p_amb:.1f} Pa",
        f"# ambient_temperature: {T:.3f} K",
        "# samples_averaged: 64",
        "port\tchannel\tpressure",
    ]
    for port, (ch, p) in enumerate(pressures_Pa.items(), start=1):
        lines.append(f"{port}\t{ch}\t{p / INH2O:.7f}")
    Path(path).write_text("\n".join(lines) + "\n")


def _scan_pressures(rng, *, U0, depth, screen, rho, u_w, phi, noise_Pa):
    """Gauge pressures (Pa) of every documented channel for a flow pattern at screen angle ``screen``."""
    q = lambda th: 0.5 * rho * (U0 * _profile(th - screen, depth)) ** 2  # noqa: E731
    loss = lambda th: 0.5 * rho * U0**2 * 2.0 * depth * (1 - _profile(th - screen, 1.0))  # noqa: E731
    out = {}
    for k, a in enumerate(TAP_ANGLES):
        out[f"upstream_static_{k + 1:02d}"] = -loss(a) - q(a)
    for k, a in enumerate(TAP_ANGLES):
        out[f"downstream_static_{k + 1:02d}"] = 0.45 * rho * u_w**2 + 0 * a
    for k, a in enumerate(PITOT_ANGLES):
        out[f"pitot_total_{k + 1:02d}"] = -loss(a)
        out[f"pitot_static_{k + 1:02d}"] = -loss(a) - q(a)
    for k, a in enumerate(SCREEN_PROBES):
        out[f"screen_total_{k + 1:02d}"] = -loss(a)
        out[f"screen_static_{k + 1:02d}"] = -loss(a) - q(a)
    out["orifice_dp"] = 0.5 * rho * (u_w * phi / 1.0) ** 2
    return {k: float(v + noise_Pa * rng.standard_normal()) for k, v in out.items()}


def write_agv(path, *, t_daq_ticks_fn, counts, commanded, t_c0, trigger_ctrl, trigger_id, run_id, campaign, T0, start):
    with _h5(path) as f:
        _root(f, "stallscope-agv-encoder", run_id, campaign, T0, start)
        acq = f.create_group("acquisition")
        g = acq.create_group("encoder")
        _ds(g, "data", counts.astype(np.int32), "count", counts_per_rev=CPR, conversion=360.0 / CPR)
        _ds(g, "starting_time", float(t_c0), "s", rate=FS_AGV, clock="servo controller")
        _ds(acq.create_group("commanded"), "data", commanded.astype(np.float32), "deg")
        _ds(acq, "vane_angles", VANE_ANGLES, "deg")
        _ds(
            acq.create_group("trigger"),
            "time",
            float(trigger_ctrl),
            "s",
            trigger_id=int(trigger_id),
            clock="servo controller",
        )


# ------------------------------------------------------------------------------------------ spec
SHEET_COLUMNS = [
    "run_id",
    "kind",
    "distortion",
    "distortion_magnitude",
    "distortion_extent_deg",
    "screen_angle_deg",
    "mean_flow",
    "end_flow",
    "flow_label",
    "controller",
    "excitation_harmonic",
    "excitation_frequency",
    "excitation_amplitude_deg",
    "excitation_direction",
    "rotor_speed_rpm",
    "screen_step_deg",
    "duration_s",
    "settle_s",
]


def standard_spec(
    seed: int,
    *,
    forced=((0.4, "counter"), (0.8, "counter"), (0.4, "co")),
    duration_s: float = 4.0,
    noise_phi: float = 0.004,
    coherent_noise: float = 0.002,
    amplitude_deg: float = 2.0,
    mean_flow: float = 0.50,
    noise_run: bool = True,
    steady_run: bool = True,
    cal_record_s: float = 1.0,
    scan_noise_Pa: float = 0.1,
    clock=None,
    campaign: str = "docwriter",
) -> dict:
    """A campaign spec (plain dict; every key is read by :func:`write_campaign`)."""
    runs = [
        {"run_id": f"cal_{rpm}", "kind": "calibration", "rpm": rpm, "mean_flow": phi, "duration_s": cal_record_s}
        for rpm, phi in ((600, 0.50), (1500, 0.60), (2400, 0.78))
    ]
    if steady_run:
        runs.append(
            {
                "run_id": f"steady_{mean_flow:.3f}",
                "kind": "steady",
                "rpm": 2400,
                "mean_flow": mean_flow,
                "duration_s": 1.0,
            }
        )
    if noise_run:
        runs.append(
            {
                "run_id": f"noise_{mean_flow:.3f}",
                "kind": "noise",
                "rpm": 2400,
                "mean_flow": mean_flow,
                "duration_s": duration_s,
            }
        )
    for w, d in forced:
        runs.append(
            {
                "run_id": f"forced_h1_w{w:.4f}_{d}",
                "kind": "forced",
                "rpm": 2400,
                "mean_flow": mean_flow,
                "duration_s": duration_s,
                "frequency": float(w),
                "direction": d,
                "amplitude_deg": amplitude_deg,
            }
        )
    return {
        "seed": int(seed),
        "campaign": campaign,
        "runs": runs,
        "noise_phi": noise_phi,
        "coherent_noise": coherent_noise,
        "depth": 0.15,
        "scan_noise_Pa": scan_noise_Pa,
        "turbulence_cal": 0.015,
        "clock": clock or {},
    }


def write_campaign(root, spec: dict) -> dict:
    """Write the campaign of ``spec`` under ``root`` (a recorded-campaign folder); return the ground truth.

    Parameters
    ----------
    root : path — created if missing.
    spec : dict — from :func:`standard_spec` (or the same keys).
        ``clock`` may fix ``offset`` (s) and ``drift`` (fraction) instead of drawing them.
    """
    import yaml

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(spec["seed"])
    campaign = spec.get("campaign", "docwriter")
    kings = {
        "A": rng.normal(1.40, 0.05, 16),
        "B": rng.normal(0.85, 0.04, 16),
        "n": rng.uniform(0.40, 0.45, 16),
        "wire_temperature_K": TW,
        "reference_temperature_K": TREF,
    }
    truth = {"kings": kings, "runs": {}, "spec": spec}
    rows = []
    t_session = 0.0
    for i_run, run in enumerate(spec["runs"]):
        rid, kind = run["run_id"], run["kind"]
        rdir = root / rid
        rdir.mkdir(exist_ok=True)
        rrng = np.random.default_rng([spec["seed"], i_run])
        f_rot = run["rpm"] / 60.0 * (1 + rrng.uniform(-0.003, 0.003))  # actual shaft speed (pick-up), not nominal
        u_w = 2 * np.pi * R_MEAN * f_rot
        T0 = 296.0 + rrng.uniform(-3, 3)
        dTdt = rrng.uniform(-0.01, 0.01)  # K/s drift within the record (no channel records it)
        p_amb = 101325.0 + rrng.uniform(-500, 500)
        rho = p_amb / (R_GAS * T0)
        phi = float(run["mean_flow"])
        start = f"1996-03-04T{10 + i_run // 60:02d}:{i_run % 60:02d}:00"
        t_session += 60.0
        tr = {
            "kind": kind,
            "rotor_hz": f_rot,
            "mean_flow": phi,
            "temperature_K": T0,
            "temperature_drift_K_s": dTdt,
            "wheel_speed": u_w,
            "ambient_pressure_Pa": p_amb,
        }
        row = {c: "NaN" for c in SHEET_COLUMNS}
        row.update(
            run_id=rid,
            kind=kind,
            distortion="d19",
            distortion_magnitude=1.9,
            distortion_extent_deg=120.0,
            screen_angle_deg=0.0,
            mean_flow=phi,
            flow_label="docwriter",
            controller="none",
            excitation_harmonic=-1,
            excitation_direction="none",
            rotor_speed_rpm=float(run["rpm"]),
            duration_s=float(run["duration_s"]),
            settle_s=0.0,
        )
        files = []
        depth = spec.get("depth", 0.15)
        if kind == "calibration":
            seq = []
            for p in range(4):
                s = 90.0 * p
                seq += [
                    (f"{p + 1}a", f"scanivalve_{2 * p}.txt", s),
                    (f"{p + 1}b", f"hotwire_{2 * p}.h5", s - 5.0),
                    (f"{p + 1}c", f"scanivalve_{2 * p + 1}.txt", s - 22.5),
                    (f"{p + 1}d", f"hotwire_{2 * p + 1}.h5", s - 27.5),
                ]
            n = int(round(run["duration_s"] * FS_HW))
            for k, (step, name, ang) in enumerate(seq):
                T = T0 + dTdt * 30.0 * k  # slow drift between the steps
                if name.startswith("scan"):
                    pr = _scan_pressures(
                        rrng,
                        U0=u_w * phi,
                        depth=depth,
                        screen=ang,
                        rho=p_amb / (R_GAS * T),
                        u_w=u_w,
                        phi=phi,
                        noise_Pa=spec.get("scan_noise_Pa", 0.1),
                    )
                    write_scan(rdir / name, run_id=rid, start=start, screen_deg=ang, p_amb=p_amb, T=T, pressures_Pa=pr)
                    files.append(
                        {"file": name, "instrument": "scanivalve", "screen_angle_deg": float(ang), "step": step}
                    )
                else:
                    U = (
                        u_w
                        * phi
                        * _profile(HW_ANGLES[None, :] - ang, depth)
                        * (1 + spec.get("turbulence_cal", 0.015) * rrng.standard_normal((n, 16)))
                    )
                    E = _filter_fft(_kings_E(U, kings["A"], kings["B"], kings["n"], T), FS_HW)
                    t0 = 1.0 + 30.0 * k
                    write_hotwire(
                        rdir / name,
                        E=E,
                        t0=t0,
                        f_rot_series=f_rot * (1 + 5e-4 * rrng.standard_normal(n)),
                        screen_deg=ang,
                        trigger_id=1000 * i_run + k,
                        run_id=rid,
                        campaign=campaign,
                        T0=T,
                        start=start,
                    )
                    files.append({"file": name, "instrument": "hotwire", "screen_angle_deg": float(ang), "step": step})
            tr["pitot_velocity_profile"] = "U0 * profile(theta - screen)"
        elif kind == "steady":
            pr = _scan_pressures(
                rrng,
                U0=u_w * phi,
                depth=depth,
                screen=0.0,
                rho=rho,
                u_w=u_w,
                phi=phi,
                noise_Pa=spec.get("scan_noise_Pa", 0.1),
            )
            write_scan(
                rdir / "scanivalve.txt", run_id=rid, start=start, screen_deg=0.0, p_amb=p_amb, T=T0, pressures_Pa=pr
            )
            n = int(round(run["duration_s"] * FS_HW))
            U = (
                u_w
                * phi
                * _profile(HW_ANGLES[None, :], depth)
                * (1 + spec["noise_phi"] / phi * rrng.standard_normal((n, 16)))
            )
            E = _filter_fft(_kings_E(U, kings["A"], kings["B"], kings["n"], T0), FS_HW)
            write_hotwire(
                rdir / "hotwire.h5",
                E=E,
                t0=2.0,
                f_rot_series=f_rot * (1 + 5e-4 * rrng.standard_normal(n)),
                screen_deg=0.0,
                trigger_id=1000 * i_run,
                run_id=rid,
                campaign=campaign,
                T0=T0,
                start=start,
            )
            files = [
                {"file": "scanivalve.txt", "instrument": "scanivalve", "screen_angle_deg": 0.0},
                {"file": "hotwire.h5", "instrument": "hotwire", "screen_angle_deg": 0.0},
            ]
        else:  # noise / forced: hotwire.h5 + agv.h5
            forced = kind == "forced"
            w = float(run.get("frequency", 0.0))
            sgn = -1.0 if run.get("direction") == "counter" else 1.0
            f0 = w * f_rot  # Hz (the excitation frequency in rotor frequencies times the actual shaft speed)
            if forced:
                k_per = max(1, int(round(run["duration_s"] * f0)))
                n = int(round(k_per * FS_HW / f0))  # whole periods of the actual excitation frequency
            else:
                n = int(round(run["duration_s"] * FS_HW))
            t0 = float(np.round(rrng.uniform(1.0, 5.0), 3))
            t = t0 + np.arange(n) / FS_HW
            amp = float(run.get("amplitude_deg", 0.0))
            mism = rrng.uniform(-0.03, 0.03, 12)
            # actual vane deflection delta_v(t) = Re[D_v e^{i sgn 2 pi f0 (t - t0)}], deg
            S = _servo(sgn * f0, f_rot, mism)
            D = amp * np.exp(-1j * np.deg2rad(VANE_ANGLES)) * S if forced else np.zeros(12, complex)
            e = np.exp(-1j * np.deg2rad(VANE_ANGLES))
            U_plus = SECTOR * np.sum(D * np.conj(e)) / 12 * np.pi / 180  # true harmonic-1 input at +sgn f0, rad
            U_minus = SECTOR * np.sum(np.conj(D) * np.conj(e)) / 12 * np.pi / 180  # at -sgn f0
            g_p, g_m = g11_model(sgn * w, spec), g11_model(-sgn * w, spec)
            ph = np.exp(1j * sgn * 2 * np.pi * f0 * (t - t0))
            y1 = g_p * U_plus * ph + g_m * U_minus * np.conj(ph) if forced else np.zeros(n, complex)
            # coherent harmonic-1 disturbance shaped by the same mode (both directions), plus wire noise
            fr = np.fft.fftfreq(n, 1 / FS_HW) / f_rot
            shape = np.abs(g11_model(fr, spec)) / np.abs(g11_model(np.array([0.3]), spec))
            wn = (rrng.standard_normal(n) + 1j * rrng.standard_normal(n)) / np.sqrt(2)
            y1n = (
                np.fft.ifft(np.fft.fft(wn) * shape)
                * spec.get("coherent_noise", 0.002)
                / max(np.sqrt(np.mean(shape**2)), 1e-12)
            )
            yy = y1 + y1n
            dphi = np.real(yy[:, None] * np.exp(-1j * np.deg2rad(HW_ANGLES))[None, :])
            phi_w = phi * _profile(HW_ANGLES[None, :], depth) + dphi + spec["noise_phi"] * rrng.standard_normal((n, 16))
            T = T0 + dTdt * (t - t0)
            E = _filter_fft(_kings_E(u_w * phi_w, kings["A"], kings["B"], kings["n"], T[:, None]), FS_HW)
            trig = 1000 * i_run + 7
            write_hotwire(
                rdir / "hotwire.h5",
                E=E,
                t0=t0,
                f_rot_series=f_rot * (1 + 5e-4 * rrng.standard_normal(n)),
                screen_deg=0.0,
                trigger_id=trig,
                run_id=rid,
                campaign=campaign,
                T0=T0,
                start=start,
            )
            # ---- AGV log on the controllers' clock
            ck = spec.get("clock", {})
            offset = float(ck.get("offset", rrng.uniform(-0.5, 0.5)))
            drift = float(ck.get("drift", rrng.uniform(-80e-6, 80e-6)))
            t_start_daq = t0 - 0.05
            t_c0 = offset + (1 + drift) * t_start_daq + rrng.uniform(0, 1 / FS_AGV)
            n_agv = int(np.ceil(((n - 1) / FS_HW + 0.1) * (1 + drift) * FS_AGV)) + 1
            t_c = t_c0 + np.arange(n_agv) / FS_AGV
            t_daq = (t_c - offset) / (1 + drift)
            tau_trig = offset + (1 + drift) * t0
            trig_ctrl = t_c0 + np.ceil((tau_trig - t_c0) * FS_AGV - 1e-9) / FS_AGV
            # command computed at the 500 Hz DAQ instants t0 + j/500 and held; visible from the next controller tick
            j = np.floor((t_daq - t0) * FS_HW + 1e-9)
            t_cmd = t0 + j / FS_HW
            cmd_ph = np.exp(1j * sgn * 2 * np.pi * f0 * (t_cmd - t0))
            commanded = np.real(amp * e[None, :] * cmd_ph[:, None]) if forced else np.zeros((n_agv, 12))
            act_ph = np.exp(1j * sgn * 2 * np.pi * f0 * (t_daq - t0))
            actual = np.real(D[None, :] * act_ph[:, None]) + 0.003 * rrng.standard_normal((n_agv, 12))
            counts = np.round(actual / Q_DEG).astype(np.int32)
            write_agv(
                rdir / "agv.h5",
                t_daq_ticks_fn=None,
                counts=counts,
                commanded=commanded,
                t_c0=t_c0,
                trigger_ctrl=trig_ctrl,
                trigger_id=trig,
                run_id=rid,
                campaign=campaign,
                T0=T0,
                start=start,
            )
            files = [
                {"file": "hotwire.h5", "instrument": "hotwire", "screen_angle_deg": 0.0},
                {"file": "agv.h5", "instrument": "agv"},
            ]
            tr.update(clock_offset_s=offset, clock_drift=drift, n_samples=n, start_time_s=t0)
            if forced:
                tr.update(
                    frequency=sgn * w,
                    f0_hz=sgn * f0,
                    g11=complex(g_p),
                    u1=complex(U_plus),
                    u1_conj_channel=complex(U_minus),
                    vane_amplitudes_deg=np.abs(D),
                    harmonic=1,
                    direction=run.get("direction"),
                )
                row.update(
                    excitation_harmonic=1,
                    excitation_frequency=w,
                    excitation_amplitude_deg=amp,
                    excitation_direction=run["direction"],
                )
        manifest = {
            "format": "stallscope-run-manifest",
            "format_version": "1.0",
            "run_id": rid,
            "kind": kind,
            "campaign": campaign,
            "rig": "config/rigs/mit_three_stage.yaml",
            "run": {k: (float("nan") if v == "NaN" else v) for k, v in row.items()},
            "conditions": {
                "start_time": start,
                "ambient_pressure_Pa": round(p_amb, 1),
                "ambient_temperature_K": round(T0, 3),
            },
            "files": files,
        }
        (rdir / "manifest.yaml").write_text(yaml.safe_dump(_plain(manifest), sort_keys=False))
        rows.append(row)
        truth["runs"][rid] = tr
    with open(root / "runs.tsv", "w") as fh:
        fh.write("\t".join(SHEET_COLUMNS) + "\n")
        for r in rows:
            fh.write("\t".join(_cell(r[c]) for c in SHEET_COLUMNS) + "\n")
    return truth


def _cell(v):
    if isinstance(v, float):
        return "NaN" if not np.isfinite(v) else repr(v)
    return str(v)


def _plain(o):
    if isinstance(o, dict):
        return {str(k): _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(v) for v in o]
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    return o
