"""Steady runs (thesis §4.1): a speed-line point (one Scanivalve scan and a short hot-wire record) or a profile map
(scans with the screen rotated in steps round the annulus).

``simulate(sim, ctx, run_dir) -> (files, truth, extra)`` (see :meth:`analysis.rig.simulator.Simulator.run`).
"""

from __future__ import annotations

import numpy as np

from analysis.rig.runs.records import hotwire_record, scan, steady_fields, throttle_position

__all__ = ["simulate"]


def simulate(sim, ctx, run_dir):
    """Speed-line point (one scan + a short hot-wire record) or a profile map (scans at screen angles).

    A row with a positive ``screen_step_deg`` is a profile map: one Scanivalve scan at each screen angle
    ``screen_angle_deg + k step`` round the annulus (the steady flow solved once and rotated); otherwise one scan
    and a hot-wire record of ``duration_s`` with the ``simulation.calibration.turbulence_rms`` turbulence.

    Parameters
    ----------
    sim : analysis.rig.runs.context.RigSetup
        The simulator.
    ctx : analysis.rig.runs.context.RunContext
        The run: its row (``mean_flow`` φ, ``screen_angle_deg``, ``screen_step_deg`` deg, ``duration_s`` s) and
        generator.
    run_dir : pathlib.Path
        The run's raw folder: ``scanivalve.txt`` and ``hotwire.h5``, or ``scanivalve_<k>.txt`` (profile map).

    Returns
    -------
    files : list of dict
        Manifest entries (``file``, ``instrument``, ``screen_angle_deg``, ...).
    truth : dict
        Group ``steady``: mean flow, flow coefficients, plenum pressure and pressure rise (over ``rho u_w^2``),
        throttle constant, the flow at the hot-wires (16,) at the run's screen angle.
    extra : dict
        ``mean_flow`` (φ) and ``pressure_rise_area`` (over ``rho u_w^2``).
    """
    row = ctx.row
    base = float(row["screen_angle_deg"])
    op = sim.steady_state(row)
    u_w = float(sim.rig["nominal"]["wheel_speed_m_s"])
    step = float(row["screen_step_deg"]) if np.isfinite(row["screen_step_deg"]) else 0.0
    files = []
    if step > 0:
        angles = base + step * np.arange(int(round(360.0 / step)))
        for k, a in enumerate(angles):
            scan(sim, ctx, steady_fields(sim, op, a, base), float(a), u_w, run_dir / f"scanivalve_{k}.txt")
            files.append({"file": f"scanivalve_{k}.txt", "instrument": "scanivalve", "screen_angle_deg": float(a)})
    else:
        scan(sim, ctx, steady_fields(sim, op, base, base), base, u_w, run_dir / "scanivalve.txt")
        files.append({"file": "scanivalve.txt", "instrument": "scanivalve", "screen_angle_deg": base})
        n_rec = int(round(float(row["duration_s"]) * sim.daq_rate))
        n_sim = (n_rec + 200) * sim.decim
        phi = np.broadcast_to(steady_fields(sim, op, base, base)["flow"](sim.theta_s), (n_sim, 16)).copy()
        phi += sim.s["calibration"]["turbulence_rms"] * ctx.rng.standard_normal(phi.shape) * phi
        files.append(
            hotwire_record(
                sim,
                ctx,
                run_dir / "hotwire.h5",
                phi,
                np.full(n_sim, u_w),
                200,
                n_rec,
                throttle=throttle_position(op.throttle_constant),
                screen_angle_deg=base,
                daq_t0=30.0,
                trigger_id=1,
            )
        )
    truth = {
        "steady": {
            "mean_flow": (op.mean_flow, "1"),
            "phi_coefficients": (op.phi, "1"),
            "plenum_pressure": (op.plenum_pressure, "rho u_w^2"),
            "throttle_constant": (op.throttle_constant, "1"),
            "pressure_rise_area": (op.pressure_rise("area"), "rho u_w^2"),
            "pressure_rise_mass": (op.pressure_rise("mass"), "rho u_w^2"),
            "flow_at_hotwires": (steady_fields(sim, op, base, base)["flow"](sim.theta_s), "1"),
        }
    }
    return files, truth, {"mean_flow": op.mean_flow, "pressure_rise_area": op.pressure_rise("area")}
