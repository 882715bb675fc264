"""The instruments' files of a simulated run: steady fields, Scanivalve scans, the hot-wire chain, the AGV log.

Every function takes the simulator's :class:`~analysis.rig.runs.context.RigSetup` ``sim`` and the run's
:class:`~analysis.rig.runs.context.RunContext` ``ctx`` (its generator draws in a fixed order: the files are
reproducible from the run's seed).
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from analysis.rig.instruments import adc_counts, one_over_f_noise
from analysis.rigdata import formats
from analysis.rigdata.description import scanivalve_ports

__all__ = ["steady_fields", "scan", "hotwire_record", "throttle_position", "agv_log"]


def steady_fields(sim, op, screen_angle_deg, base_screen_deg=0.0) -> dict:
    """Steady flow at x_m at the sensors and pressure fields for a screen rotated from the solved one.

    Parameters
    ----------
    sim : RigSetup
    op : analysis.model.SteadyState
        Solved with the screen at ``base_screen_deg``.
    screen_angle_deg, base_screen_deg : float
        The acquisition's screen angle and the solved one, degrees: the fields are the solved ones turned by
        their difference (the model is rotationally symmetric).

    Returns
    -------
    dict
        ``flow``, ``pt1``, ``ps`` (callables of angle in rad: flow coefficient at x_m, inlet total and static
        pressure over ``rho u_w^2``), ``plenum``, ``mean_flow``, ``ps_far`` (floats).
    """
    rot = np.deg2rad(screen_angle_deg - base_screen_deg)
    x_m = sim.rig.axial_station
    return {
        "flow": lambda th: op.flow_at(np.asarray(th) - rot, x_m),
        "pt1": lambda th: op.inlet_total_pressure_at(np.asarray(th) - rot),
        "ps": lambda th: op.static_pressure_at(np.asarray(th) - rot, x_m),
        "plenum": op.plenum_pressure,
        "mean_flow": op.mean_flow,
        "ps_far": float(op.inlet_total_pressure[0] - 0.5 * op.mean_flow**2),
    }


def scan(sim, ctx, fields, screen_angle_deg, wheel_speed, path) -> None:
    """Write one Scanivalve scan of the steady fields: gauge pressures of every port, in the rig's configured unit.

    Each port's pressure (over ``rho u_w^2``) times ``rho u_w^2`` at the run's ambient density, plus the
    transducer noise (and, for the orifice, the Baratron's fractional noise), drawn from ``ctx.rng``.

    Parameters
    ----------
    sim : RigSetup
        The simulator (the rig's ``scanivalve``, ``orifice`` and ``nominal.gas_constant_J_kgK``).
    ctx : RunContext
        The run: ambient pressure (Pa) and temperature (K), start time, run id, generator.
    fields : dict
        :func:`steady_fields` at the scan's screen angle.
    screen_angle_deg : float
        Screen angle of the scan, degrees (written in the file).
    wheel_speed : float
        Wheel speed ``u_w``, m/s.
    path : pathlib.Path
        The scan file to write.
    """
    rig = sim.rig
    rho = ctx.ambient_pressure_Pa / (rig["nominal"]["gas_constant_J_kgK"] * ctx.ambient_temperature_K)
    q = rho * wheel_speed**2
    noise = rig["scanivalve"]["transducer_noise_Pa"]
    rows = []
    for port, name, quantity, ang in scanivalve_ports(rig):
        th = np.deg2rad(ang) if np.isfinite(ang) else 0.0
        if quantity == "upstream_static":
            p = fields["ps"](th)
        elif quantity == "downstream_static":
            p = fields["plenum"]
        elif quantity == "pitot_total":
            p = fields["pt1"](th)
        elif quantity == "pitot_static":
            p = fields["pt1"](th) - 0.5 * fields["flow"](th) ** 2
        elif quantity == "screen_total":
            p = fields["pt1"](th)
        elif quantity == "screen_static":
            p = fields["ps_far"]
        else:  # orifice: dp = 1/2 rho (u_w phi_0 / C_o)^2, C_o = orifice discharge constant
            c_o = float(rig["orifice"]["discharge_constant"])
            p = (
                0.5
                * (fields["mean_flow"] / c_o) ** 2
                * (1 + ctx.rng.normal(0, rig["orifice"]["baratron_noise_fraction"]))
            )
        rows.append((port, name, float(p) * q + ctx.rng.normal(0, noise)))
    formats.write_scanivalve(
        path,
        ports=[r[0] for r in rows],
        channels=[r[1] for r in rows],
        pressures_Pa=[r[2] for r in rows],
        unit=rig["scanivalve"]["unit"],
        screen_angle_deg=screen_angle_deg,
        ambient_pressure_Pa=ctx.ambient_pressure_Pa,
        ambient_temperature_K=ctx.ambient_temperature_K,
        run_id=ctx.row["run_id"],
        timestamp=ctx.start_time.isoformat(),
        samples_averaged=rig["scanivalve"]["samples_averaged"],
    )


# shape: eleven parameters - the signals of one record and its DAQ bookkeeping (see Notes).
def hotwire_record(
    sim, ctx, path, phi_sensors, wheel_speed, record_start, n_record, *, throttle, screen_angle_deg, daq_t0, trigger_id
) -> dict:
    """Sensor chain from flow coefficients at the sensors to a written hot-wire log.

    Measurement noise (white + ``1/f``), King's law at the ambient temperature and its drift, electronic noise,
    the anti-alias filters, sampling at the DAQ rate, the ADC; the rotor pick-up and the throttle position.

    Parameters
    ----------
    sim : RigSetup
    ctx : RunContext
    path : pathlib.Path
    phi_sensors : ndarray, shape (n_sim, 16)
        Flow coefficients at the hot-wires at the simulation rate.
    wheel_speed : ndarray, shape (n_sim,)
        m/s.
    record_start, n_record : int
        First sample and length of the record, DAQ samples.
    throttle : float or ndarray, shape (n_sim,)
        Throttle position, fraction open (:func:`throttle_position`).
    screen_angle_deg, daq_t0 : float
        Screen angle (degrees) and DAQ time (s) of the first simulated sample.
    trigger_id : int

    Notes
    -----
    Eleven parameters: the signals of one record and its DAQ bookkeeping (keyword-only after ``n_record``), the
    same for every run kind; a record object would only rename them.

    Returns
    -------
    dict
        The manifest's file entry.
    """
    rng = ctx.rng
    n_sim = phi_sensors.shape[0]
    mcfg = sim.s["measurement_noise"]
    f_r = sim.rig.rotor_frequency_hz
    noise = mcfg["white_rms"] * rng.standard_normal(phi_sensors.shape)
    noise += mcfg["one_over_f_rms"] * one_over_f_noise(
        rng, n_sim, phi_sensors.shape[1], sim.fs, mcfg["f_min_rotor"] * f_r
    )
    u = np.asarray(wheel_speed)[:, None] * (phi_sensors + noise)
    t = np.arange(n_sim) / sim.fs
    T = ctx.ambient_temperature_K + sim.s["temperature"]["drift_K_per_hour"] * t / 3600.0
    volts = sim.kings.voltage(u, T[:, None]) + mcfg["electronic_V"] * rng.standard_normal(u.shape)
    zi = sim.sos_zi[:, :, None] * volts[0][None, None, :]  # (n_sections, 2, n_channels)
    filtered, _ = scipy.signal.sosfilt(sim.sos, volts, axis=0, zi=zi)
    idx = (record_start + np.arange(n_record)) * sim.decim
    adc = sim.rig["hotwires"]["adc"]
    counts, conv, off = adc_counts(filtered[idx], adc["bits"], tuple(adc["range_V"]))
    pick = sim.rig["rotor_pickup"]
    teeth = int(pick["teeth"])
    pickup = (
        np.asarray(wheel_speed)[idx] / (2 * np.pi * sim.rig["nominal"]["mean_radius_m"]) * teeth * pick["volts_per_hz"]
    )
    starting_time = daq_t0 + record_start / sim.daq_rate
    trig = starting_time + 0.0
    formats.write_hotwire_log(
        path,
        counts=counts,
        conversion=conv,
        offset=off,
        adc_bits=adc["bits"],
        starting_time=starting_time,
        sensor_angles_deg=sim.rig.hotwire_angles_deg,
        probe_ids=[f"HW{k + 1:02d}" for k in range(16)],
        axial_station=sim.rig.axial_station,
        session_start_time=ctx.start_time.isoformat(),
        trigger_time=trig,
        trigger_id=trigger_id,
        rotor_pickup=pickup,
        rotor_pickup_volts_per_hz=pick["volts_per_hz"],
        rotor_pickup_teeth=teeth,
        throttle=np.broadcast_to(np.asarray(throttle, float), (n_sim,))[idx]
        if np.ndim(throttle)
        else np.full(n_record, float(throttle)),
        screen_angle_deg=screen_angle_deg,
        attrs={
            "run_id": ctx.row["run_id"],
            "campaign": sim.campaign,
            "ambient_temperature_K": round(ctx.ambient_temperature_K, 2),
            "instrument": "16 Dantec 55-P11 hot-wires, 56C17 bridges; 4th-order Bessel 200 Hz; DAS-16 16-bit",
        },
    )
    return {"file": path.name, "instrument": "hotwire", "screen_angle_deg": float(screen_angle_deg)}


def throttle_position(k_t):
    """Throttle position, fraction open: ``sqrt(2 / k_t)``, fully open if ``k_t <= 2`` (including k_t <= 0: plenum
    below atmosphere, exhaust fan assisting).

    Parameters
    ----------
    k_t : float or array_like
        Throttle constant of Eq. 3.34 (dimensionless).

    Returns
    -------
    float or ndarray
        Fraction open, 0..1, shaped like ``k_t``.
    """
    k_t = np.asarray(k_t, float)
    out = np.where(k_t > 2.0, np.sqrt(2.0 / np.where(k_t > 2.0, k_t, 1.0)), 1.0)
    return float(out) if out.ndim == 0 else out


def agv_log(sim, ctx, path, vanes, commands, reference, rec0, n_rec, daq_t0, trigger_id) -> dict:
    """Write the AGV log: encoders sampled at 2 kHz on the controllers' clock, covering the record.

    Parameters
    ----------
    sim : RigSetup
        The simulator (the rig's ``agvs``: clock offset and drift spreads, ``controller_rate_hz``, encoders).
    ctx : RunContext
        The run (its generator draws the clock offset and drift).
    path : pathlib.Path
        The AGV log to write.
    vanes : ndarray, shape (n_sim, 12)
        Vane deflections at the simulation rate, degrees.
    commands : ndarray, shape (n_ctrl, 12)
        Commands at the control rate, degrees.
    reference : ndarray, shape (n_ctrl, 12), or None
        The closed-loop reference at the control rate, degrees; None for open loop (not logged).
    rec0, n_rec : int
        Record start and length, DAQ samples.
    daq_t0 : float
        DAQ time of the first simulated sample, s.
    trigger_id : int
        The record's trigger id, shared with the hot-wire log.

    Returns
    -------
    dict
        The controllers' clock: ``offset`` (s) and ``drift`` (1).
    """
    rng = ctx.rng
    a = sim.rig["agvs"]
    offset = float(rng.uniform(a["clock_offset_s"]["low"], a["clock_offset_s"]["high"]))
    drift = float(rng.uniform(a["clock_drift_ppm"]["low"], a["clock_drift_ppm"]["high"]) * 1e-6)
    rate = float(a["controller_rate_hz"])
    # DAQ time of the record start; the controllers log from 50 ms before to 50 ms after
    t_rec = daq_t0 + rec0 / sim.daq_rate
    t_end = t_rec + n_rec / sim.daq_rate
    c_start = np.ceil(((t_rec - 0.05) * (1 + drift) + offset) * rate) / rate
    n = int(np.floor((((t_end + 0.05) * (1 + drift) + offset) - c_start) * rate))
    t_c = c_start + np.arange(n) / rate
    t_daq = (t_c - offset) / (1 + drift)
    t_sim = t_daq - daq_t0  # seconds since simulation start
    ts = np.arange(vanes.shape[0]) / sim.fs
    defl = np.stack([np.interp(t_sim, ts, vanes[:, k]) for k in range(vanes.shape[1])], axis=1)
    counts = np.round(defl * a["encoder_counts_per_rev"] / 360.0).astype(np.int32)
    idx = np.clip(np.floor(t_sim * sim.daq_rate + 1e-9).astype(int), 0, commands.shape[0] - 1)
    cmd = commands[idx]
    ref = None if reference is None else reference[idx]
    trig_c = np.ceil((t_rec * (1 + drift) + offset) * rate) / rate  # latched at the next controller tick
    formats.write_agv_log(
        path,
        encoder_counts=counts,
        commanded_deg=cmd,
        vane_angles_deg=sim.rig.vane_angles_deg,
        starting_time=float(c_start),
        trigger_time=float(trig_c),
        trigger_id=trigger_id,
        session_start_time=ctx.start_time.isoformat(),
        reference_deg=ref,
        attrs={
            "run_id": ctx.row["run_id"],
            "campaign": sim.campaign,
            "instrument": "12 DMC 430 servo controllers, 4096-count encoders",
        },
    )
    return {"offset": offset, "drift": drift}
