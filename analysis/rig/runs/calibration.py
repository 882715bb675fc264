"""Calibration runs (thesis §2.4.1): one calibration flow at a reduced speed, the screen stepped round the annulus.

``simulate(sim, ctx, run_dir) -> (files, truth, extra)``: the manifest's file entries, the truth groups and the
summary (see :meth:`analysis.rig.simulator.Simulator.run`).
"""

from __future__ import annotations

import numpy as np

from analysis.rig.runs.records import hotwire_record, scan, steady_fields, throttle_position

__all__ = ["simulate"]


def simulate(sim, ctx, run_dir):
    """One calibration flow: steps 1(a)-(d) at 4 screen positions 90° apart (thesis §2.4.1).

    Acquisitions in order: (a) Pitot scan at s, (b) hot-wires at s-5°, (c) Pitot at s-22.5°,
    (d) hot-wires at s-27.5°, for s = 0, 90, 180, 270 (+ the run's screen angle). The steady flow is solved
    once at the run's screen angle and rotated to each acquisition's; the hot-wire records carry the
    ``simulation.calibration`` turbulence (``turbulence_rms``, fraction of the flow) and last ``record_s``.

    Parameters
    ----------
    sim : analysis.rig.runs.context.RigSetup
        The simulator.
    ctx : analysis.rig.runs.context.RunContext
        The run: its row (``rotor_speed_rpm``, ``mean_flow`` φ, ``screen_angle_deg``) and generator.
    run_dir : pathlib.Path
        The run's raw folder: ``scanivalve_<k>.txt`` and ``hotwire_<k>.h5``, k = 0..7 (eight of each).

    Returns
    -------
    files : list of dict
        Manifest entries in acquisition order (``file``, ``instrument``, ``screen_angle_deg``, ``step``
        ``1a`` .. ``4d``).
    truth : dict
        Group ``pitot_velocity``: the true velocity at each hot-wire during each hot-wire record, m/s, (16,).
    extra : dict
        ``rotor_speed_rpm`` (rpm), ``mean_flow`` (φ) and the acquisition ``sequence``.
    """
    row = ctx.row
    ccfg = sim.s["calibration"]
    speed_rpm = float(row["rotor_speed_rpm"])
    u_w = speed_rpm / 60.0 * 2 * np.pi * sim.rig["nominal"]["mean_radius_m"]
    base = float(row["screen_angle_deg"])
    op = sim.steady_state(row)  # solved at the base angle, fields rotated from it
    n_rec = int(round(ccfg["record_s"] * sim.daq_rate))
    files, sequence = [], []
    scan_k = hw_k = 0
    clock = 30.0
    for pos in range(4):
        s = base + 90.0 * pos
        for step, angle, instrument in (
            ("a", s, "scanivalve"),
            ("b", s - 5.0, "hotwire"),
            ("c", s - 22.5, "scanivalve"),
            ("d", s - 27.5, "hotwire"),
        ):
            fields = steady_fields(sim, op, angle, base)
            if instrument == "scanivalve":
                name = f"scanivalve_{scan_k}.txt"
                scan(sim, ctx, fields, angle, u_w, run_dir / name)
                files.append({"file": name, "instrument": "scanivalve", "screen_angle_deg": angle})
                scan_k += 1
            else:
                name = f"hotwire_{hw_k}.h5"
                n_sim = n_rec * sim.decim + 200 * sim.decim
                phi = np.broadcast_to(fields["flow"](sim.theta_s), (n_sim, 16)).copy()
                phi += ccfg["turbulence_rms"] * ctx.rng.standard_normal(phi.shape) * phi
                speed = np.full(n_sim, u_w)
                files.append(
                    hotwire_record(
                        sim,
                        ctx,
                        run_dir / name,
                        phi,
                        speed,
                        200,
                        n_rec,
                        throttle=throttle_position(op.throttle_constant),
                        screen_angle_deg=angle,
                        daq_t0=clock,
                        trigger_id=hw_k + 1,
                    )
                )
                hw_k += 1
                clock += n_sim / sim.fs + 20.0
            sequence.append({"step": f"{pos + 1}{step}", "file": name, "screen_angle_deg": angle})
    for entry, seq in zip(files, sequence):
        entry["step"] = seq["step"]
    truth = {"pitot_velocity": {"description": "true velocity at each hot-wire during each hot-wire record, m/s"}}
    for entry in files:
        if entry["instrument"] == "hotwire":
            fields = steady_fields(sim, op, entry["screen_angle_deg"], base)
            truth["pitot_velocity"][entry["file"].replace(".h5", "")] = (u_w * fields["flow"](sim.theta_s), "m/s")
    extra = {"rotor_speed_rpm": speed_rpm, "mean_flow": float(row["mean_flow"]), "sequence": sequence}
    return files, truth, extra
