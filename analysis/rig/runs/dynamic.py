"""Noise and forced runs (thesis §4.2, App. C.2): the linear model at the run's operating point driven by process
noise and the vanes, open loop or in closed loop with a controller (:mod:`analysis.rig.runs.loop`).

The z-form (Eqs. 3.50–3.51) is discretized exactly at ``sim_rate_hz`` (:class:`analysis.rig.dynamics.ModalPlant`);
the once-per-revolution disturbance and the rotor-locked modulation are added at the measurement plane
(:mod:`analysis.rig.runs.signals`). Open-loop forced runs of the campaigns in ``simulation.forced_second_order``
carry Eq. 5.10's second-order term of psi (:func:`forced_open_loop`).

``simulate(sim, ctx, run_dir) -> (files, truth, extra)`` (see :meth:`analysis.rig.simulator.Simulator.run`).
"""

from __future__ import annotations

from dataclasses import dataclass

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
    """A noise or forced run: the linear model at the run's point, open or closed loop (see the module doc).

    Four steps: the sample counts of the run (:func:`_sample_counts`), the dynamics at the simulation rate
    (:func:`_dynamics`), the instruments' files (:func:`_write_records`) and the truth (:func:`_truth`). Every
    random draw comes from ``ctx.rng``, in that order.

    Parameters
    ----------
    sim : analysis.rig.runs.context.RigSetup
        The simulator: rig, ``simulation:`` settings, model numerics (perturbation harmonics ``N``).
    ctx : analysis.rig.runs.context.RunContext
        The run: its run-sheet row (``kind`` noise or forced) and generator.
    run_dir : pathlib.Path
        The run's raw folder; ``hotwire.h5`` and ``agv.h5`` are written into it.

    Returns
    -------
    files : list of dict
        Manifest entries of the written files (``file``, ``instrument``, ...).
    truth : dict
        Truth groups ``{group: {name: (value, unit)}}``: ``operating_point``, ``model``, ``instruments``,
        ``record``; ``controller`` (closed loop), ``nonlinearity`` (the second-order term of psi),
        ``uniform_flow_parameters`` (uniform flow, Eq. E.1) and ``excitation`` (forced runs) when they apply.
    extra : dict
        The manifest's summary: mean flow φ, first-mode frequency (ω_r), least-stable eigenvalue ``[re, im]``
        (ω_r), controller, rig variant (and the uniform-flow parameters when in the truth).
    """
    row = ctx.row
    op, lin = sim.operating_point(row)
    counts = _sample_counts(sim, row)
    loop = _dynamics(sim, ctx, op, lin, counts)
    files, record = _write_records(sim, ctx, run_dir, op, loop, counts)
    truth = _truth(sim, row, op, lin, loop, record)
    return files, truth, _summary(row, op, lin, truth)


def _sample_counts(sim, row) -> dict:
    """DAQ samples of the preroll, settle, record and whole run; ``n_ctrl`` (control rate, 0.1 s past the record)
    and ``n_sim`` (simulation rate)."""
    settle = float(row["settle_s"]) if np.isfinite(row["settle_s"]) else 0.0
    n_pre = int(round(sim.s["preroll_s"] * sim.daq_rate))
    n_rec = int(round(float(row["duration_s"]) * sim.daq_rate))
    n_settle = int(round(settle * sim.daq_rate))
    n_ctrl = n_pre + n_settle + n_rec + int(0.1 * sim.daq_rate)
    return {
        "n_pre": n_pre,
        "n_rec": n_rec,
        "n_settle": n_settle,
        "rec0": n_pre + n_settle,
        "n_ctrl": n_ctrl,
        "n_sim": n_ctrl * sim.decim,
    }


@dataclass
class _Loop:
    """What the dynamics of a run give the records and the truth (:func:`_dynamics`)."""

    servo: Servo
    Mv: np.ndarray  # vane coefficient matrix, (2N+1, 12)
    plant: ModalPlant
    commands: np.ndarray  # vane commands at the control rate, deg, (n_ctrl, 12)
    vanes: np.ndarray  # vane deflections at the simulation rate, deg, (n_sim, 12)
    reference: np.ndarray  # excitation / reference at the control rate, deg, (n_ctrl, 12)
    dphi: np.ndarray  # flow perturbation at the hot-wires, (n_sim, 16)
    truth_ctrl: dict
    truth_nl: dict


def _dynamics(sim, ctx, op, lin, counts) -> _Loop:
    """The run's flow perturbation at the hot-wires: the z-form driven by the process noise and the vanes, open loop
    (with the second-order term of psi where :func:`second_order`) or closed loop (:func:`closed_loop`), then the
    rotor-locked modulation and the once-per-revolution disturbance."""
    row, rng = ctx.row, ctx.rng
    N, m = sim.N, fourier.n_coefficients(sim.N)
    n_pre, n_ctrl, n_sim = counts["n_pre"], counts["n_ctrl"], counts["n_sim"]
    tau = np.arange(n_sim) / sim.fs / sim.ts
    servo = Servo.from_rig(sim.rig, rng, sim.fs)
    Mv = vane_coefficient_matrix(sim.rig.vane_angles_deg, N, sim.rig["agvs"]["spacing_deg"])
    W = process_noise(sim, rng, n_sim, m)
    S = fourier.synthesis_matrix(N, sim.theta_s)
    plant = sim.memo(
        ("modal_plant", *sim.point_key(row)),
        lambda: ModalPlant(lin.A, np.hstack([lin.Bz, lin.G]), lin.C, np.hstack([lin.Dz, np.zeros((m, m + 1))]), sim.h),
    )
    # excitation / reference at the control rate (held between control samples)
    t_exc = np.arange(n_ctrl) / sim.daq_rate - (n_pre / sim.daq_rate)
    reference = excitation(sim, row, t_exc) * (t_exc >= 0)[:, None]
    dist_1rev, modulation = disturbance_terms(sim, row, rng, tau)
    truth_ctrl, truth_nl = {}, {}
    if row["controller"] == "none":
        commands = servo.saturate(reference)
        vanes = servo.run(np.repeat(commands, sim.decim, axis=0))  # degrees, (n_sim, 12)
        gamma = np.deg2rad(vanes) @ Mv.T  # (n_sim, m)
        if second_order(sim, row):
            Y, truth_nl = forced_open_loop(sim, row, op, lin, gamma, W, counts["rec0"])
        else:
            Y = plant.simulate([gamma, W])  # flow coefficients at x_m, (n_sim, m)
    else:
        commands, Y, vanes, truth_ctrl = closed_loop(sim, lin, servo, Mv, S, W, reference, dist_1rev, rng, row)
    dphi = (Y @ S.T) * modulation + dist_1rev
    return _Loop(servo, Mv, plant, commands, vanes, reference, dphi, truth_ctrl, truth_nl)


def _write_records(sim, ctx, run_dir, op, loop: _Loop, counts) -> tuple[list, dict]:
    """The hot-wire log (steady flow + perturbation, wheel speed with its jitter) and the AGV log of a run.

    Returns the manifest entries of the two files and the record's bookkeeping for the truth: ``phi_s`` (steady
    flow at the hot-wires, (16,)), ``clock`` (the controllers' clock, :func:`agv_log`), ``daq_t0`` (s),
    ``rec0`` and ``n_rec`` (DAQ samples)."""
    row, rng = ctx.row, ctx.rng
    rec0, n_rec, n_sim = counts["rec0"], counts["n_rec"], counts["n_sim"]
    screen = float(row["screen_angle_deg"])
    phi_s = steady_fields(sim, op, screen, screen)["flow"](sim.theta_s)
    f_r = sim.rig.rotor_frequency_hz
    u_w0 = float(sim.rig["nominal"]["wheel_speed_m_s"])
    jitter = (
        sim.rig["rotor_pickup"]["speed_jitter_fraction"] * one_over_f_noise(rng, n_sim, 1, sim.fs, 0.01 * f_r)[:, 0]
    )
    daq_t0 = float(np.round(rng.uniform(10.0, 100.0) * sim.daq_rate) / sim.daq_rate)
    trigger_id = int(rng.integers(1, 10**6))
    files = [
        hotwire_record(
            sim,
            ctx,
            run_dir / "hotwire.h5",
            phi_s[None, :] + loop.dphi,
            u_w0 * (1 + jitter),
            rec0,
            n_rec,
            throttle=throttle_position(op.throttle_constant),
            screen_angle_deg=screen,
            daq_t0=daq_t0,
            trigger_id=trigger_id,
        )
    ]
    reference = loop.reference if row["controller"] != "none" else None
    clock = agv_log(sim, ctx, run_dir / "agv.h5", loop.vanes, loop.commands, reference, rec0, n_rec, daq_t0, trigger_id)
    files.append({"file": "agv.h5", "instrument": "agv"})
    return files, {"phi_s": phi_s, "clock": clock, "daq_t0": daq_t0, "rec0": rec0, "n_rec": n_rec}


def _model_truth(sim, lin, plant) -> dict:
    """The truth group ``model`` of a run's operating point (the same for every run there: :meth:`RigSetup.memo`)."""
    modes = lin.modes()
    least = lin.least_stable()
    first = next((md for md in modes if md.number == 1), least)
    omega_grid = np.linspace(-3.0, 3.0, 601)
    return {
        "A": (lin.A, "1/tau"),
        "Bz": (lin.Bz, "1/(tau rad)"),
        "C": (lin.C, "1"),
        "Dz": (lin.Dz, "1/rad"),
        "G": (lin.G, "1"),
        "eigenvalues": (lin.eigenvalues(), "omega_r"),
        "first_mode_eigenvalue": (complex(first.eigenvalue), "omega_r"),
        "first_mode_frequency": (float(first.frequency), "omega_r"),
        "least_stable_eigenvalue": (complex(least.eigenvalue), "omega_r"),
        "tf_frequencies": (omega_grid, "omega_r"),
        "tf_g_pq": (complex_tf(plant, omega_grid, fourier.n_coefficients(sim.N)), "1/rad"),
        "mode_frequencies": (np.array([md.frequency for md in modes if 0 <= md.number <= 3]), "omega_r"),
    }


def _truth(sim, row, op, lin, loop: _Loop, record) -> dict:
    """The truth groups of a noise or forced run (see :func:`simulate`)."""
    rec0 = record["rec0"]
    truth = {
        "operating_point": {
            "mean_flow": (op.mean_flow, "1"),
            "throttle_constant": (op.throttle_constant, "1"),
            "phi_coefficients": (op.phi, "1"),
            "flow_at_hotwires": (record["phi_s"], "1"),
        },
        "model": sim.memo(("model_truth", *sim.point_key(row)), lambda: _model_truth(sim, lin, loop.plant)),
        "instruments": {
            "servo_omega_n": (loop.servo.omega_n, "rad/s"),
            "servo_damping": (loop.servo.damping, "1"),
            "bessel_analog_b": (sim.memo(("bessel_analog",), bessel_analog)[0], "s-domain, rad/s"),
            "bessel_analog_a": (sim.memo(("bessel_analog",), bessel_analog)[1], "s-domain, rad/s"),
            "vane_coefficient_matrix": (loop.Mv, "1"),
            "agv_clock_offset": (record["clock"]["offset"], "s"),
            "agv_clock_drift": (record["clock"]["drift"], "1"),
            "modulation_epsilon": (float(sim.s["modulation"]["epsilon"]), "1"),
            "once_per_rev_amplitudes": (once_per_rev_amplitudes(sim, row), "1"),
        },
        "record": {"daq_start": (record["daq_t0"] + rec0 / sim.daq_rate, "s"), "n_samples": (record["n_rec"], "1")},
    }
    if loop.truth_ctrl:
        truth["controller"] = loop.truth_ctrl
    if loop.truth_nl:
        truth["nonlinearity"] = loop.truth_nl
    if float(row["distortion_magnitude"]) == 0:
        # the uniform-flow parameters of thesis Eq. E.1 of the compressor actually simulated (App. E truth)
        xi, _ = sim.memo(
            ("uniform_flow_parameters", *sim.point_key(row)), lambda: nominal_parameters(op.compressor, op.mean_flow)
        )
        truth["uniform_flow_parameters"] = {k: (float(v), "1") for k, v in xi.items()}
    if row["kind"] == "forced":
        w = float(row["excitation_frequency"]) * (1.0 if row["excitation_direction"] == "co" else -1.0)
        truth["excitation"] = {
            "signed_frequency": (w, "omega_r"),
            "g_pq": (_excitation_g_pq(sim, row, lin, w), "1/rad"),
        }
    return truth


def _excitation_g_pq(sim, row, lin, w: float) -> np.ndarray:
    """The model's real-coefficient response at the excitation's signed frequency ``w`` (omega_r), ``(m, m)``:
    ``lin.transfer_function([w])[:, :, 0]``, computed once per operating point and ``w`` (the harmonics and
    amplitudes of a forced set share them); one memo entry per point holds its frequencies."""
    at_point = sim.memo(("excitation_g_pq", *sim.point_key(row)), dict)  # {w: response}, filled here only
    if w not in at_point:
        at_point[w] = lin.transfer_function([w])[:, :, 0]
    return at_point[w]


def _summary(row, op, lin, truth) -> dict:
    """The manifest's summary of a noise or forced run (the ``extra`` of :func:`simulate`)."""
    least = truth["model"]["least_stable_eigenvalue"][0]
    extra = {
        "mean_flow": op.mean_flow,
        "first_mode_frequency": truth["model"]["first_mode_frequency"][0],
        "least_stable_eigenvalue": [float(least.real), float(least.imag)],
        "controller": row["controller"],
        "rig_variant": str(row.get("rig_variant", "nominal")),
    }
    if "uniform_flow_parameters" in truth:
        extra["uniform_flow_parameters"] = {k: v[0] for k, v in truth["uniform_flow_parameters"].items()}
    return extra


def second_order(sim, row) -> bool:
    """True if the run's dynamics carry Eq. 5.10's second-order term of psi: an open-loop forced run of a
    campaign listed in ``simulation.forced_second_order``.

    Parameters
    ----------
    sim : analysis.rig.runs.context.RigSetup
        The simulator (its ``campaign`` and settings).
    row : dict
        The run-sheet row (``kind``, ``controller``).

    Returns
    -------
    bool
    """
    return row["kind"] == "forced" and row["controller"] == "none" and sim.campaign in sim.s["forced_second_order"]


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
    sim : analysis.rig.runs.context.RigSetup
        The simulator (``simulation.stall_model.phi_branch``, step ``h``, ``decim``).
    row : dict
        The run-sheet row (for messages).
    op, lin : analysis.model.SteadyState, analysis.model.LinearModel
        The run's steady state and linear model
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
    """Model complex-harmonic transfer functions g_pq from the modal form (inputs = AGV deflection coefficients γ).

    Parameters
    ----------
    plant : analysis.rig.dynamics.ModalPlant
        The run's z-form plant (first ``2N+1`` inputs the AGV coefficients, first outputs the flow at x_m).
    omega : array_like, shape (n_freq,)
        Frequencies, rotor frequencies ω_r, any sign (positive = co-rotating).
    m : int
        Flow coefficients ``2N+1`` (unused: the harmonics select the rows and columns).
    harmonics : sequence of int
        Harmonics n of the outputs and inputs.

    Returns
    -------
    ndarray of complex, shape (n_harmonics, n_harmonics, n_freq)
        ``g_pq``, flow coefficient per rad, indexed ``[output, input, frequency]``.
    """
    top = max(harmonics)
    idx = np.arange(fourier.n_coefficients(top))
    Greal = plant.transfer_function(omega, outputs=idx, inputs=idx)
    return fourier.complex_transfer_matrix(Greal, harmonics, harmonics)
