"""Noise and forced runs (thesis §4.2, App. C.2): the linear model at the run's operating point driven by process
noise and the vanes, open loop or in closed loop with a controller (:mod:`analysis.rig.runs.loop`).

The z-form (Eqs. 3.50–3.51) is discretized exactly at ``sim_rate_hz`` (:class:`analysis.rig.dynamics.ModalPlant`);
the once-per-revolution disturbance and the rotor-locked modulation are added at the measurement plane
(:mod:`analysis.rig.runs.signals`). Open-loop forced runs of the campaigns in ``simulation.forced_second_order``
carry Eq. 5.10's second-order term of psi (:func:`forced_open_loop`).

``simulate(sim, ctx, run_dir) -> (files, truth, extra)`` (see :meth:`analysis.rig.simulator.Simulator.run`).
"""

from __future__ import annotations

import numpy as np

from analysis import fourier
from analysis.model.parameters import nominal_parameters
from analysis.rig.dynamics import ModalPlant, residual_correction
from analysis.rig.instruments import Servo, one_over_f_noise
from analysis.rig.runs.loop import closed_loop
from analysis.rig.runs.records import agv_log, hotwire_record, steady_fields, throttle_position
from analysis.rig.runs.signals import disturbance_terms, excitation, once_per_rev_amplitudes, process_noise
from analysis.rigdata.description import bessel_analog, vane_coefficient_matrix

__all__ = ["simulate", "second_order", "forced_open_loop", "complex_tf"]


def simulate(sim, ctx, run_dir):
    """A noise or forced run: the linear model at the run's point, open or closed loop (see the module doc)."""
    row, rng = ctx.row, ctx.rng
    op, lin = sim.operating_point(row)
    N, m = sim.N, fourier.n_coefficients(sim.N)
    settle = float(row["settle_s"]) if np.isfinite(row["settle_s"]) else 0.0
    n_pre = int(round(sim.s["preroll_s"] * sim.daq_rate))
    n_rec = int(round(float(row["duration_s"]) * sim.daq_rate))
    n_settle = int(round(settle * sim.daq_rate))
    n_ctrl = n_pre + n_settle + n_rec + int(0.1 * sim.daq_rate)
    n_sim = n_ctrl * sim.decim
    t = np.arange(n_sim) / sim.fs
    tau = t / sim.ts
    servo = Servo.from_rig(sim.rig, rng, sim.fs)
    Mv = vane_coefficient_matrix(sim.rig.vane_angles_deg, N, sim.rig["agvs"]["spacing_deg"])
    W = process_noise(sim, rng, n_sim, m)
    S = fourier.synthesis_matrix(N, sim.theta_s)
    plant = ModalPlant(lin.A, np.hstack([lin.Bz, lin.G]), lin.C, np.hstack([lin.Dz, np.zeros((m, m + 1))]), sim.h)
    # excitation / reference at the control rate (held between control samples)
    t_ctrl = np.arange(n_ctrl) / sim.daq_rate
    t_exc = t_ctrl - (n_pre / sim.daq_rate)
    reference = excitation(sim, row, t_exc) * (t_exc >= 0)[:, None]
    controller = row["controller"]
    dist_1rev, modulation = disturbance_terms(sim, row, rng, tau)
    truth_ctrl = {}
    truth_nl = {}
    if controller == "none":
        commands = servo.saturate(reference)
        cmd_sim = np.repeat(commands, sim.decim, axis=0)
        vanes = servo.run(cmd_sim)  # degrees, (n_sim, 12)
        gamma = np.deg2rad(vanes) @ Mv.T  # (n_sim, m)
        if second_order(sim, row):
            Y, truth_nl = forced_open_loop(sim, row, op, lin, gamma, W, n_pre + n_settle)
        else:
            Y = plant.simulate([gamma, W])  # flow coefficients at x_m, (n_sim, m)
    else:
        commands, Y, vanes, truth_ctrl = closed_loop(sim, lin, servo, Mv, S, W, reference, dist_1rev, rng, row)
    dphi = Y @ S.T
    dphi = dphi * modulation + dist_1rev
    phi_s = steady_fields(sim, op, float(row["screen_angle_deg"]), float(row["screen_angle_deg"]))["flow"](sim.theta_s)
    f_r = sim.rig.rotor_frequency_hz
    u_w0 = float(sim.rig["nominal"]["wheel_speed_m_s"])
    jitter = (
        sim.rig["rotor_pickup"]["speed_jitter_fraction"] * one_over_f_noise(rng, n_sim, 1, sim.fs, 0.01 * f_r)[:, 0]
    )
    speed = u_w0 * (1 + jitter)
    daq_t0 = float(np.round(rng.uniform(10.0, 100.0) * sim.daq_rate) / sim.daq_rate)
    rec0 = n_pre + n_settle
    trigger_id = int(rng.integers(1, 10**6))
    files = [
        hotwire_record(
            sim,
            ctx,
            run_dir / "hotwire.h5",
            phi_s[None, :] + dphi,
            speed,
            rec0,
            n_rec,
            throttle=throttle_position(op.throttle_constant),
            screen_angle_deg=float(row["screen_angle_deg"]),
            daq_t0=daq_t0,
            trigger_id=trigger_id,
        )
    ]
    clock = agv_log(
        sim,
        ctx,
        run_dir / "agv.h5",
        vanes,
        commands,
        reference if controller != "none" else None,
        rec0,
        n_rec,
        daq_t0,
        trigger_id,
    )
    files.append({"file": "agv.h5", "instrument": "agv"})
    # ---- truth
    modes = lin.modes()
    first = next((md for md in modes if md.number == 1), lin.least_stable())
    omega_grid = np.linspace(-3.0, 3.0, 601)
    G = complex_tf(plant, omega_grid, m)
    truth = {
        "operating_point": {
            "mean_flow": (op.mean_flow, "1"),
            "throttle_constant": (op.throttle_constant, "1"),
            "phi_coefficients": (op.phi, "1"),
            "flow_at_hotwires": (phi_s, "1"),
        },
        "model": {
            "A": (lin.A, "1/tau"),
            "Bz": (lin.Bz, "1/(tau rad)"),
            "C": (lin.C, "1"),
            "Dz": (lin.Dz, "1/rad"),
            "G": (lin.G, "1"),
            "eigenvalues": (lin.eigenvalues(), "omega_r"),
            "first_mode_eigenvalue": (complex(first.eigenvalue), "omega_r"),
            "first_mode_frequency": (float(first.frequency), "omega_r"),
            "least_stable_eigenvalue": (complex(lin.least_stable().eigenvalue), "omega_r"),
            "tf_frequencies": (omega_grid, "omega_r"),
            "tf_g_pq": (G, "1/rad"),
            "mode_frequencies": (np.array([md.frequency for md in modes if 0 <= md.number <= 3]), "omega_r"),
        },
        "instruments": {
            "servo_omega_n": (servo.omega_n, "rad/s"),
            "servo_damping": (servo.damping, "1"),
            "bessel_analog_b": (bessel_analog()[0], "s-domain, rad/s"),
            "bessel_analog_a": (bessel_analog()[1], "s-domain, rad/s"),
            "vane_coefficient_matrix": (Mv, "1"),
            "agv_clock_offset": (clock["offset"], "s"),
            "agv_clock_drift": (clock["drift"], "1"),
            "modulation_epsilon": (float(sim.s["modulation"]["epsilon"]), "1"),
            "once_per_rev_amplitudes": (once_per_rev_amplitudes(sim, row), "1"),
        },
        "record": {"daq_start": (daq_t0 + rec0 / sim.daq_rate, "s"), "n_samples": (n_rec, "1")},
    }
    if truth_ctrl:
        truth["controller"] = truth_ctrl
    if truth_nl:
        truth["nonlinearity"] = truth_nl
    if float(row["distortion_magnitude"]) == 0:
        # the uniform-flow parameters of thesis Eq. E.1 of the compressor actually simulated (App. E truth)
        xi, _ = nominal_parameters(op.compressor, op.mean_flow)
        truth["uniform_flow_parameters"] = {k: (float(v), "1") for k, v in xi.items()}
    if row["kind"] == "forced":
        w = float(row["excitation_frequency"]) * (1.0 if row["excitation_direction"] == "co" else -1.0)
        truth["excitation"] = {
            "signed_frequency": (w, "omega_r"),
            "g_pq": (lin.transfer_function([w])[:, :, 0], "1/rad"),
        }
    extra = {
        "mean_flow": op.mean_flow,
        "first_mode_frequency": float(first.frequency),
        "least_stable_eigenvalue": [
            float(lin.least_stable().eigenvalue.real),
            float(lin.least_stable().eigenvalue.imag),
        ],
        "controller": controller,
        "rig_variant": str(row.get("rig_variant", "nominal")),
    }
    if "uniform_flow_parameters" in truth:
        extra["uniform_flow_parameters"] = {k: v[0] for k, v in truth["uniform_flow_parameters"].items()}
    return files, truth, extra


def second_order(sim, row) -> bool:
    """True if the run's dynamics carry Eq. 5.10's second-order term of psi: an open-loop forced run of a
    campaign listed in ``simulation.forced_second_order``."""
    return (
        row["kind"] == "forced"
        and row["controller"] == "none"
        and sim.campaign in (sim.s.get("forced_second_order") or [])
    )


def forced_open_loop(sim, row, op, lin, gamma, W, rec0):
    """An open-loop forced run with the second-order term of psi (thesis Eq. 5.10, §5.4).

    The linear z-form (exact for the held vane and noise inputs, :class:`ModalPlant`) gives the flow at x_m
    and the compressor-face flow ``dphi^(3) = z[:m] + E[:m] gamma``; the pressure rise beyond its
    linearization, ``1/2 psi'' dphi^2`` for the quadratic ``psi`` (the stall model's stalled characteristic,
    :class:`analysis.rig.dynamics.PsiResidual`, with the run's compressor), drives the correction state
    stepped on top (:func:`analysis.rig.dynamics.residual_correction`); the two add.

    A run whose face flow enters the stalled branch (``phi < stall_model.phi_branch`` anywhere on the
    annulus: the perturbation has left the basin of the operating point, the compressor stalls) is an
    error: a forced run is a transfer-function measurement about a stable point; lower its amplitude
    (the forced set's ``max_response``).

    Parameters
    ----------
    row : dict
        The run-sheet row (for messages).
    op, lin : the run's steady state and linear model
    gamma : ndarray, shape (n_sim, 2N+1)
        AGV deflection coefficients (rad) at the simulation rate.
    W : ndarray, shape (n_sim, 2N+2)
        Process noise (``dp_t1`` coefficients, ``dp_s6``).
    rec0 : int
        First DAQ sample of the record (for the truth's record statistics).

    Returns
    -------
    Y : ndarray, shape (n_sim, 2N+1)
        Flow coefficients at x_m.
    truth : dict
        Truth group ``nonlinearity``: the term's curvature ``psi''``, the record's peak face-flow
        perturbation ``max |dphi^(3)(theta, t)|`` and the mean-flow shift the term causes.
    """
    m = lin.C.shape[0]
    n = lin.A.shape[0]
    face_C = np.eye(m, n)
    face_D = np.hstack([lin.E[:m], np.zeros((m, m + 1))])
    plant = ModalPlant(
        lin.A,
        np.hstack([lin.Bz, lin.G]),
        np.vstack([lin.C, face_C]),
        np.vstack([np.hstack([lin.Dz, np.zeros((m, m + 1))]), face_D]),
        sim.h,
    )
    out = plant.simulate([gamma, W])
    sc = sim.s["stall_model"]
    comp = op.compressor
    residual = sim.psi_residual(comp)
    base = residual.about(op.flow_at)
    hint = f"run {row['run_id']}: forced at phi = {op.mean_flow:.4f} with the second-order term of psi"
    try:
        Z = residual_correction(lin.A, lin.G[:, :m], out[:, m:], residual, base, sim.h)
    except FloatingPointError as exc:
        raise FloatingPointError(
            f"{hint}: {exc} (stalled); lower its excitation amplitude (forced set max_response)"
        ) from None
    Y = out[:, :m] + Z @ lin.C.T
    face = out[:, m:] + Z[:, :m]
    flow = base[0][:, None] + residual.S @ face.T  # face flow on the grid, (n_grid, n_sim)
    if flow.min() < sc["phi_branch"]:
        j = int(np.argmax(flow.min(axis=0) < sc["phi_branch"]))
        raise FloatingPointError(
            f"{hint}: the face flow fell to {flow.min():.3f} < phi_branch = {sc['phi_branch']} "
            f"(stalled) {(j - rec0 * sim.decim) / sim.fs:+.2f} s from the record start; "
            f"excitation {row['excitation_amplitude_deg']} deg: lower it (forced set max_response)"
        )
    k0 = rec0 * sim.decim
    peak = float(np.abs(flow[:, k0:] - base[0][:, None]).max())
    return Y, {
        "second_order_psi": (1, "1"),
        "psi_curvature": (float(np.polyval(np.polyder(comp.psi_coeffs, 2), op.mean_flow)), "1"),
        "face_peak_perturbation": (peak, "1"),
        "mean_flow_shift": (float(Z[k0:, 0].mean()), "1"),
    }


def complex_tf(plant, omega, m, harmonics=(0, 1, 2, 3)):
    """Model complex-harmonic TFs g_pq (4, 4, n_freq) from the modal form (inputs = AGV coefficients)."""
    top = max(harmonics)
    idx = np.arange(fourier.n_coefficients(top))
    Greal = plant.transfer_function(omega, outputs=idx, inputs=idx)
    return fourier.complex_transfer_matrix(Greal, harmonics, harmonics)
