"""The controllers and the sampled closed loop of the simulated rig (thesis Chapter 5).

The control computer samples the 16 filtered hot-wires at the 500 Hz control rate, computes the vane commands
(the constant gain ``K' = F_na^-1 K F_ns`` of Eq. 5.6, or the dynamic LQG of §5.2.1 as a discrete state space) and
applies them one sample later, limited to ±15°; 2nd-order servos move the vanes. The servos, the model's z-form
and the anti-alias filters form one continuous augmented system (:func:`loop_system`), discretized exactly at the
simulation step and stepped sample by sample (:func:`closed_loop`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg.blas
import scipy.signal

from analysis.control.controllers import controller_matrices, k_prime
from analysis.control.loop import DiscreteController
from analysis.control.lqg import design_rig_lqg
from analysis.rig.dynamics import gemv_blocks, lifted
from analysis.rigdata.description import bessel_analog

__all__ = ["controller", "loop_system", "sampled_loop_eigenvalues", "controller_view", "closed_loop"]

#: ``np.clip``'s ufunc, without its Python wrappers (per control step of the loops; the same numbers).
_clip = np._core.umath.clip
_dgemv = scipy.linalg.blas.dgemv  # y = alpha M x + beta y in place (overwrite_y)
_matmul, _add = np.matmul, np.add


def controller(sim, name: str, row: dict | None = None):
    """The controller ``name`` between the 16 hot-wires and the 12 vanes, from :mod:`analysis.control`.

    Table 5.1 names (the rig file's ``control.controllers``) give the constant gain ``K'`` (Eq. 5.6) as a
    controller without states (``HF-8``, ``DF-8``: the same on every other hot-wire, Table 5.2); ``LQG`` gives the
    rig's LQG design (§5.2.1, the rig file's ``control.lqg``) for the run's distortion at its nominal screen
    position (a turned screen is the offset of Fig. 5.2), discretized at the control rate, designed once per
    distortion and simulator (``sim.lqg_designs``).

    Parameters
    ----------
    sim : RigSetup
        The simulator (rig description, model numerics, compressor; its LQG designs are cached on it).
    name : str
        ``HF``, ``HFC``, ``DF`` (Table 5.1), ``HF-8``, ``DF-8`` (Table 5.2) or ``LQG``.
    row : dict, optional
        The run-sheet row (``distortion``, ``distortion_magnitude``, ``distortion_extent_deg``, ``run_id``); needed
        for ``LQG`` only.

    Returns
    -------
    ctrl : analysis.control.loop.DiscreteController
        On the sensors: ``Ak`` (nk, nk), ``Bk`` (nk, 16), ``Ck`` (12, nk), ``Dk`` (12, 16); radians per flow
        coefficient, one step = one control period (nk = 0 for the constant gains).
    truth : dict
        The controller's truth group (matrices, design summary).
    """
    if name == "LQG":
        if row is None:
            raise ValueError("controller 'LQG' is designed for a run's distortion: pass the run-sheet row")
        key = (str(row["distortion"]), float(row["distortion_magnitude"]), float(row["distortion_extent_deg"]))
        if key not in sim.lqg_designs:
            try:
                sim.lqg_designs[key] = design_rig_lqg(sim.rig, sim.model, sim.comp, sim.distortion(row, 0.0), key[0])
            except ValueError as exc:
                raise ValueError(f"run {row['run_id']}: controller 'LQG': {exc}") from None
        des = sim.lqg_designs[key]
        ctrl = des.controller.on_sensors(sim.rig.hotwire_angles_deg, sim.rig.vane_angles_deg)
        summary = des.summary()
        truth = {
            "name": name,
            "Ak": (ctrl.Ak, "1"),
            "Bk": (ctrl.Bk, "rad per flow coefficient"),
            "Ck": (ctrl.Ck, "1"),
            "Dk": (ctrl.Dk, "rad per flow coefficient"),
            "controller_states": (ctrl.n_states, "1"),
            "design_slope_factor": (summary["slope_factor"], "1"),
            "design_flow": (summary["design_flow"], "1"),
            "kalman_bandwidth": (summary["kalman_bandwidth_omega_r"], "omega_r"),
        }
        return ctrl, truth
    base, wires = (name[:-2], 8) if name.endswith("-8") else (name, 16)
    K, Kp = controller_matrices(base, sim.rig)
    if wires == 8:
        # HF-8 / DF-8 (Table 5.2): every other hot-wire at x_m (0, 45, ... deg), the others unused
        used = np.arange(0, sim.theta_s.size, 2)
        Kp = np.zeros_like(Kp)
        Kp[:, used] = k_prime(
            K,
            np.asarray(sim.rig.hotwire_angles_deg)[used],
            sim.rig.vane_angles_deg,
            name=f"{name} (every other hot-wire)",
        )
    ns, nv = Kp.shape[1], Kp.shape[0]
    ctrl = DiscreteController(np.zeros((0, 0)), np.zeros((0, ns)), np.zeros((nv, 0)), Kp, name)
    return ctrl, {
        "name": name,
        "K": (K, "rad per flow coefficient"),
        "K_prime": (Kp, "rad per flow coefficient"),
        "hotwires_used": (wires, "1"),
    }


def loop_system(sim, lin, servo, Mv, S) -> dict:
    """The continuous augmented system servo -> 12 vanes -> AGV coefficients -> model -> 16 sensors -> Bessel
    filters, in nondimensional time.

    State ``[servos (2 n_v), plant z (n), filters (n_f n_s)]``; inputs ``[commands (n_v, deg), w (m + 1)]``
    (``w`` = the model's ``G`` inputs: inlet total pressure coefficients and plenum). Outputs: ``Cy`` the
    filtered sensors (n_s), ``Cout`` the flow coefficients at x_m (m), ``Cface`` the compressor-face flow
    ``dphi^(3) = z[:m] + E[:m] g`` (m), ``Cvane`` the vane deflections (n_v, deg).

    Parameters
    ----------
    sim : RigSetup
    lin : analysis.model.LinearModel
    servo : analysis.rig.instruments.Servo
    Mv : ndarray, shape (2N+1, n_v)
        Vane deflections (rad) -> AGV deflection coefficients.
    S : ndarray, shape (n_s, 2N+1)
        Synthesis at the sensors.

    Returns
    -------
    dict
        ``A``, ``B``, ``Cy``, ``Cout``, ``Cface``, ``Cvane`` and ``nv``.
    """
    nv = Mv.shape[1]
    As = np.zeros((2 * nv, 2 * nv))
    Bs = np.zeros((2 * nv, nv))
    Cs = np.zeros((nv, 2 * nv))
    for k in range(nv):
        w = servo.omega_n[k] * sim.ts  # rad per unit tau
        As[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [[0, 1], [-w * w, -2 * servo.damping * w]]
        Bs[2 * k + 1, k] = w * w
        Cs[k, 2 * k] = 1.0  # vane deflection, degrees
    Af, Bf, Cf, _ = sim.memo(("bessel_ss",), lambda: scipy.signal.tf2ss(*bessel_analog()))
    Af, Bf = Af * sim.ts, Bf * sim.ts
    nf, ns, n, m = Af.shape[0], S.shape[0], lin.A.shape[0], lin.C.shape[0]
    Ain = Mv @ Cs * (np.pi / 180.0)  # servo states -> AGV coefficients (rad)
    N_aug = 2 * nv + n + nf * ns
    i_s, i_p, i_f = slice(0, 2 * nv), slice(2 * nv, 2 * nv + n), slice(2 * nv + n, None)
    A = np.zeros((N_aug, N_aug))
    A[i_s, i_s] = As
    A[i_p, i_s] = lin.Bz @ Ain
    A[i_p, i_p] = lin.A
    A[i_f, i_s] = np.kron(S @ lin.Dz @ Ain, Bf)
    A[i_f, i_p] = np.kron(S @ lin.C, Bf)
    A[i_f, i_f] = np.kron(np.eye(ns), Af)
    B = np.zeros((N_aug, nv + lin.G.shape[1]))
    B[i_s, :nv] = Bs
    B[i_p, nv:] = lin.G
    Cy = np.zeros((ns, N_aug))
    Cy[:, i_f] = np.kron(np.eye(ns), Cf)
    Cout = np.zeros((m, N_aug))
    Cout[:, i_s] = lin.Dz @ Ain
    Cout[:, i_p] = lin.C
    Cface = np.zeros((m, N_aug))
    Cface[:, i_s] = lin.E[:m] @ Ain
    Cface[:, 2 * nv : 2 * nv + m] = np.eye(m)
    Cvane = np.zeros((nv, N_aug))
    Cvane[:, i_s] = Cs
    return {"A": A, "B": B, "Cy": Cy, "Cout": Cout, "Cface": Cface, "Cvane": Cvane, "nv": nv}


def sampled_loop_eigenvalues(sim, Phi, Gc, ctrl, Cy):
    """Continuous-time equivalent eigenvalues (omega_r) of the sampled loop: hold over one control period
    (``decim`` simulation steps), one sample of computation delay, the controller's own states.

    Parameters
    ----------
    sim : RigSetup
        The simulator (``decim``, step ``h`` in tau).
    Phi : ndarray, shape (N_aug, N_aug)
        State transition of the augmented system (:func:`loop_system`) over one simulation step.
    Gc : ndarray, shape (N_aug, 12)
        Its input matrix of the vane commands (deg) over one simulation step.
    ctrl : analysis.control.loop.DiscreteController
        The controller on the sensors (:func:`controller`).
    Cy : ndarray, shape (16, N_aug)
        The filtered sensors of the augmented state.

    Returns
    -------
    z : ndarray
        Eigenvalues of the loop over one control period.
    lam : ndarray
        ``log z / T`` in rotor frequencies, least stable first.
    """
    PhiT, GamT = Phi.copy(), Gc.copy()
    for _ in range(sim.decim - 1):
        GamT = Phi @ GamT + Gc
        PhiT = Phi @ PhiT
    N, nv, nk = Phi.shape[0], Gc.shape[1], ctrl.n_states
    Z = np.zeros((N + nv + nk, N + nv + nk))
    Z[:N, :N] = PhiT
    Z[:N, N : N + nv] = GamT
    Z[N : N + nv, :N] = np.rad2deg(ctrl.Dk) @ Cy
    Z[N : N + nv, N + nv :] = np.rad2deg(ctrl.Ck)
    Z[N + nv :, :N] = ctrl.Bk @ Cy
    Z[N + nv :, N + nv :] = ctrl.Ak
    z = np.linalg.eigvals(Z)
    lam = np.log(z.astype(complex)) / (sim.decim * sim.h)
    return z, lam[np.argsort(-lam.real)]


def controller_view(sim, dist_1rev, rng, n_ctrl) -> np.ndarray:
    """Additive terms the control computer also sees (white measurement noise, once-per-rev), filtered by
    the anti-alias filters and sampled at the control rate.

    Parameters
    ----------
    sim : RigSetup
        The simulator (``simulation.measurement_noise.white_rms``, the anti-alias sections ``sos``, ``decim``).
    dist_1rev : ndarray, shape (n_sim, 16)
        The once-per-revolution disturbance at the hot-wires (flow coefficient), simulation rate.
    rng : numpy.random.Generator
        The run's generator (one standard normal draw per element of ``dist_1rev``).
    n_ctrl : int
        Control samples wanted.

    Returns
    -------
    ndarray, shape (n_ctrl, 16)
        Flow coefficients added to the sensors the controller samples.
    """
    extra = dist_1rev + sim.s["measurement_noise"]["white_rms"] * rng.standard_normal(dist_1rev.shape)
    return scipy.signal.sosfilt(sim.sos, extra, axis=0)[:: sim.decim][:n_ctrl]


def closed_loop(sim, lin, servo, Mv, S, W, reference, dist_1rev, rng, row):
    """Closed loop with the run's controller (``row["controller"]``, :func:`controller`), one control sample of
    delay, ±15° limit.

    The augmented continuous system (:func:`loop_system`) is discretized exactly at the simulation step
    and stepped sample by sample (the open-loop plant may be unstable, so the loop cannot be superposed on
    a free response; :func:`_step_closed_loop`); the control computer samples the filtered sensors (plus the
    filtered measurement noise and the once-per-rev disturbance) at 500 Hz, steps its own states (LQG) and updates
    the vane commands one sample later.

    Parameters
    ----------
    sim : RigSetup
        The simulator.
    lin : analysis.model.LinearModel
        The model at the run's operating point.
    servo : analysis.rig.instruments.Servo
        The run's servos.
    Mv : ndarray, shape (2N+1, 12)
        Vane deflections (rad) -> AGV deflection coefficients γ.
    S : ndarray, shape (16, 2N+1)
        Synthesis at the hot-wire angles.
    W : ndarray, shape (n_sim, 2N+2)
        Process noise (``dp_t1`` coefficients, ``dp_s6``) at the simulation rate.
    reference : ndarray, shape (n_ctrl, 12)
        Reference added to the commands at the control rate, degrees (0 for closed-loop noise runs).
    dist_1rev : ndarray, shape (n_sim, 16)
        The once-per-revolution disturbance at the hot-wires (flow coefficient).
    rng : numpy.random.Generator
        The run's generator (the controller's measurement noise, :func:`controller_view`).
    row : dict
        The run-sheet row (``controller``; the distortion for ``LQG``).

    Returns
    -------
    commands : ndarray, shape (n_ctrl, 12)
        Vane commands at the control rate, degrees.
    Y : ndarray, shape (n_sim, 2N+1)
        Flow coefficients at x_m.
    vanes : ndarray, shape (n_sim, 12)
        Vane deflections, degrees.
    truth : dict
        The controller's truth group (:func:`controller`) with the sampled loop's eigenvalues.
    """
    ctrl, truth = controller(sim, str(row["controller"]), row)
    n_ctrl = reference.shape[0]
    L = loop_system(sim, lin, servo, Mv, S)
    nv, Cy = L["nv"], L["Cy"]
    Phi, Gam = lifted(L["A"], L["B"], sim.h)
    Gc, Gw = Gam[:, :nv], Gam[:, nv:]
    extra = controller_view(sim, dist_1rev, rng, n_ctrl)
    lim = servo.limit_deg
    X = np.empty((W.shape[0] + 1, Phi.shape[0]))  # the state at every simulation step, and one past the last
    commands = np.empty((n_ctrl, nv))
    X[0] = 0.0
    commands[0] = np.clip(reference[0], -lim, lim)
    _step_closed_loop(sim, Phi, Gc, W @ Gw.T, Cy, ctrl, extra, reference, lim, X, commands)
    finite = np.isfinite(X[1:, 0])
    if not finite.all():
        raise FloatingPointError(f"closed loop diverged at step {int(np.argmin(finite))}")
    X = X[:-1]
    Y = X @ L["Cout"].T
    vanes = X @ L["Cvane"].T
    zcl, lam = sampled_loop_eigenvalues(sim, Phi, Gc, ctrl, Cy)
    truth.update(
        {
            "computational_delay_samples": (1, "1"),
            "control_rate": (sim.daq_rate, "Hz"),
            "closed_loop_max_abs_z": (float(np.abs(zcl).max()), "1"),
            "closed_loop_eigenvalues": (lam[:20], "omega_r"),
            "saturated_fraction": (float(np.mean(np.abs(commands) >= lim - 1e-9)), "1"),
        }
    )
    return commands, Y, vanes, truth


# shape: eleven parameters - the loop's one-step matrices and controller, its inputs, and the two arrays it fills.
def _step_closed_loop(sim, Phi, Gc, GW, Cy, ctrl, extra, reference, lim, X, commands) -> None:
    """Step the closed loop of :func:`closed_loop` sample by sample, filling ``X`` and ``commands`` in place.

    Per control sample ``k`` (every ``decim`` simulation steps): the command held from it, ``c_k`` (computed from
    sample ``k - 1``), and its increment ``Gc c_k``; the next command ``K' (Cy x + extra_k)`` (plus ``Ck xk`` and
    one step of the controller states for a dynamic controller) plus the reference of sample ``k + 1``, limited to
    ``±lim``. Per simulation step ``x <- (Phi x + Gc c) + GW_j`` (a BLAS ``dgemv``: ``y = Phi x + y`` with ``y``
    the increment, then the noise). The numbers of the products and sums written out, bit for bit, without their
    temporaries and per-step checks (``tests/rig/test_S3_closed_loop.py`` compares the two for this rig's sizes); the
    sensors' products by their nonzero columns (:func:`~analysis.rig.dynamics.gemv_blocks`) and ``K' extra_k`` of all
    samples at once (``tests/rig/test_S5_loop_products.py``).

    Parameters
    ----------
    sim : RigSetup
        The simulator (``decim``).
    Phi : ndarray, shape (N_aug, N_aug)
        The augmented system's transition over one simulation step (:func:`loop_system`, :func:`lifted`).
    Gc : ndarray, shape (N_aug, 12)
        Its vane-command input (deg) over one simulation step.
    GW : ndarray, shape (n_sim, N_aug)
        The process noise's forcing of each simulation step.
    Cy : ndarray, shape (16, N_aug)
        The filtered sensors of the augmented state.
    ctrl : analysis.control.loop.DiscreteController
        The controller on the sensors (:func:`controller`).
    extra : ndarray, shape (n_ctrl, 16)
        What the control computer also samples (:func:`controller_view`).
    reference : ndarray, shape (n_ctrl, 12)
        Added to the commands, degrees.
    lim : float
        The command limit, degrees.
    X : ndarray, shape (n_sim + 1, N_aug)
        ``X[0]`` the initial state; ``X[j]`` written for ``j >= 1``.
    commands : ndarray, shape (n_ctrl, 12)
        ``commands[0]`` the first command; the rest written (degrees).
    """
    decim, n_ctrl = sim.decim, commands.shape[0]
    Kp_deg = np.rad2deg(ctrl.Dk)
    # the sensors' products by the columns of the filters' outputs only (gemv_blocks: the same numbers), and
    # K' extra_k of every control sample up front (a stacked matrix-vector product: one gemv each, as per sample)
    ((_, _, q0, q1, KpCy),) = gemv_blocks(Kp_deg @ Cy)
    ((_, _, y0, y1, Cy_cols),) = gemv_blocks(Cy)
    Kp_extra = list(_matmul(Kp_deg, extra[:, :, None])[:, :, 0])
    Ak, Bk, Ck_deg = ctrl.Ak, ctrl.Bk, np.rad2deg(ctrl.Ck)
    dynamic = ctrl.n_states > 0
    xk = np.zeros(ctrl.n_states)
    PhiT = np.ascontiguousarray(Phi).T  # Fortran order: dgemv with trans=1 multiplies by Phi, no copy a call
    rows, grows, crows = list(X), list(GW), list(commands)
    refs = list(reference[1:]) + [reference[-1]]  # the reference of sample k + 1 (the last one held)
    for k in range(n_ctrl):
        j0 = k * decim
        x = rows[j0]
        _matmul(Gc, crows[k], out=rows[j0 + 1])  # the held command's increment, the same over the period
        if decim > 1:
            X[j0 + 2 : j0 + decim + 1] = rows[j0 + 1]
        u = KpCy @ x[q0:q1] + Kp_extra[k]  # computed from sample k, applied at k + 1
        if dynamic:
            y = Cy_cols @ x[y0:y1] + extra[k]
            u = u + Ck_deg @ xk
            xk = Ak @ xk + Bk @ y
        if k + 1 < n_ctrl:
            _add(u, refs[k], out=u)
            _clip(u, -lim, lim, out=crows[k + 1])
        for j in range(j0, j0 + decim):
            z = rows[j + 1]
            _dgemv(1.0, PhiT, rows[j], 1.0, z, overwrite_y=1, trans=1)
            _add(z, grows[j], out=z)
