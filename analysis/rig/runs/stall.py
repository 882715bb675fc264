"""Stall-inception runs (thesis §2.4.2): the throttle closing slowly through the stall point.

A nonlinear harmonic model: the linear XHG model scheduled along the ramp (one state space per grid flow, a
warm-started :class:`analysis.model.OperatingPointSolver`) plus the full nonlinearity of a stalled characteristic,
whose second-order term is Eq. 5.10 (:class:`analysis.rig.dynamics.PsiResidual`, evaluated on the characteristic
itself), integrated with an exponential integrator (exact for the linear part, :func:`analysis.rig.dynamics.lifted`);
open loop (:func:`ramp_open_loop`) or in closed loop with the servos, filters and controller of
:mod:`analysis.rig.runs.loop` (:func:`ramp_closed_loop`). The stall is detected when the face mean-flow
perturbation falls below ``-stall_model.detect_drop``; the run goes on for ``post_stall_s``.

``simulate(sim, ctx, run_dir) -> (files, truth, extra)`` (see :meth:`analysis.rig.simulator.Simulator.run`).
"""

from __future__ import annotations

import math

import numpy as np

from analysis import fourier
from analysis.model import linearize
from analysis.rig.dynamics import gemv_blocks, lifted
from analysis.rig.instruments import Servo
from analysis.rig.runs.loop import controller, controller_view, loop_system, sampled_loop_eigenvalues
from analysis.rig.runs.records import hotwire_record, throttle_position
from analysis.rig.runs.signals import disturbance_terms, process_noise
from analysis.rigdata.description import vane_coefficient_matrix

#: ``np.clip`` and ``np.isfinite`` as ufuncs, without their Python wrappers (per step of the loops; the same numbers).
_clip, _finite = np._core.umath.clip, np._core.umath.isfinite
_add, _matmul, _copyto, _sum, _isfinite = np.add, np.matmul, np.copyto, np.add.reduce, math.isfinite

__all__ = [
    "simulate",
    "Ramp",
    "ramp_setpoint",
    "ramp_open_loop",
    "ramp_closed_loop",
    "linear_loop_stall_point",
    "write_record",
]


def simulate(sim, ctx, run_dir):
    """Throttle closing slowly through the stall point; nonlinear harmonic model (see the module doc).

    The ramp runs from the row's ``mean_flow`` to its ``end_flow`` (flow coefficients) over ``duration_s`` after
    ``settle_s``, on a grid of ``simulation.stall_model.grid_step``; open loop, or closed loop with the row's
    ``controller``.

    Parameters
    ----------
    sim : analysis.rig.runs.context.RigSetup
        The simulator (``simulation.stall_model``, ``preroll_s``; model numerics).
    ctx : analysis.rig.runs.context.RunContext
        The run (kind ``stall``) and its generator.
    run_dir : pathlib.Path
        The run's raw folder (``hotwire.h5``).

    Returns
    -------
    files, truth, extra
        As :func:`write_record`.
    """
    row, rng = ctx.row, ctx.rng
    sc = sim.s["stall_model"]
    N, m = sim.N, fourier.n_coefficients(sim.N)
    comp, dist = sim.compressor_for(row), sim.distortion(row)
    sp = sim.memo(("stall_point", dist), lambda: sim.model.stall_point(comp, dist))  # stall runs: design compressor
    phi0, phi1 = float(row["mean_flow"]), float(row["end_flow"])
    settle = float(row["settle_s"]) if np.isfinite(row["settle_s"]) else 0.0
    ramp = float(row["duration_s"])
    grid = np.arange(phi0 + sc["grid_step"], phi1 - sc["grid_step"], -sc["grid_step"])
    solver = sim.model.solver(comp, dist)
    residual = sim.psi_residual(comp, taylor=False)
    n_pre = int(round(sim.s["preroll_s"] * sim.fs))
    n_max = n_pre + int(round((settle + ramp) * sim.fs))
    n_post = int(round(sc["post_stall_s"] * sim.fs))
    ramp_spec = (phi0, phi1, settle, ramp, n_pre, n_post)
    if row["controller"] != "none":
        W = process_noise(sim, rng, n_max, m)
        steps, ops, (dist_1rev, modulation), truth_ctrl = ramp_closed_loop(
            sim, row, rng, solver, grid, W, residual, ramp_spec
        )
    else:
        steps, ops, truth_ctrl = ramp_open_loop(sim, row, rng, solver, grid, residual, ramp_spec, n_max, m)
        dist_1rev = None
    n_sim = steps.n_recorded(sim.decim)
    Y, j_of = steps.Y[:n_sim], steps.j_of[:n_sim]
    t = np.arange(n_sim) / sim.fs
    tau = t / sim.ts
    S = fourier.synthesis_matrix(N, sim.theta_s)
    phis_sensors = np.stack([op.flow_at(sim.theta_s, sim.rig.axial_station) for op in ops])  # (n_grid, 16)
    if dist_1rev is None:
        dist_1rev, modulation = disturbance_terms(sim, row, rng, tau)
    else:
        dist_1rev, modulation = dist_1rev[:n_sim], modulation[:n_sim]
    phi_sensors = phis_sensors[j_of] + (Y @ S.T) * modulation + dist_1rev
    return write_record(sim, ctx, run_dir, sp, grid, steps, ops, phis_sensors, phi_sensors, truth_ctrl)


def ramp_setpoint(sim, n_max, grid, ramp_spec):
    """Throttle ramp per simulation step: held at ``phi0`` over the preroll and ``settle``, then linear to ``phi1``
    over ``ramp`` seconds.

    Parameters
    ----------
    sim : RigSetup
        The simulator (``fs``, ``simulation.stall_model.grid_step``).
    n_max : int
        Simulation steps.
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing, step ``grid_step``).
    ramp_spec : tuple
        ``(phi0, phi1, settle, ramp, n_pre, ...)``: flows, seconds, preroll steps.

    Returns
    -------
    target : ndarray, shape (n_max,)
        The mean-flow set point (flow coefficient).
    j_of : ndarray of int, shape (n_max,)
        Index of the nearest grid flow.
    """
    phi0, phi1, settle, ramp, n_pre = ramp_spec[:5]
    t = (np.arange(n_max) - n_pre) / sim.fs
    frac = np.where(t < settle, 0.0, np.minimum((t - settle) / ramp, 1.0))
    target = phi0 + frac * (phi1 - phi0)
    j_of = np.clip(np.rint((grid[0] - target) / sim.s["stall_model"]["grid_step"]), 0, len(grid) - 1).astype(int)
    return target, j_of


class Ramp:
    """The steps of a stall run as both loops take them: the set point, the flow at x_m and the stall detection.

    Parameters
    ----------
    sim : RigSetup
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing).
    ramp_spec : tuple
        ``(phi0, phi1, settle, ramp, n_pre, n_post)`` (flows, seconds, simulation steps).
    n_max : int
        Steps at the most.
    m : int
        Flow coefficients at x_m per step (``2N+1``).

    Attributes
    ----------
    Y : ndarray, shape (n_max, m)
        Flow coefficients at x_m, filled by the loop (valid up to ``n_end``).
    target, j_of : ndarray, shape (n_max,)
        Set point and its grid index (:func:`ramp_setpoint`).
    stall_k : int or None
        Step at which the face mean-flow perturbation first fell below ``-detect_drop`` after the preroll.
    n_end : int
        Steps taken: ``n_max``, or ``post_stall_s`` after the stall.
    spec : tuple
        ``(phi0, phi1, settle, ramp)`` of ``ramp_spec``.
    """

    def __init__(self, sim, grid, ramp_spec, n_max, m):
        self.spec = tuple(ramp_spec[:4])
        self.n_pre, self.n_post = ramp_spec[4], ramp_spec[5]
        self.fs = sim.fs
        self.detect_drop = sim.s["stall_model"]["detect_drop"]
        self.Y = np.empty((n_max, m))
        self.target, self.j_of = ramp_setpoint(sim, n_max, grid, ramp_spec)
        self.stall_k = None
        self.n_max = self.n_end = n_max

    def n_recorded(self, decim) -> int:
        """Steps recorded: :attr:`n_end` rounded down to whole DAQ samples.

        Parameters
        ----------
        decim : int
            Simulation steps per DAQ sample.

        Returns
        -------
        int
        """
        return (self.n_end // decim) * decim

    def time(self, k) -> float:
        """Seconds of step ``k`` since the end of the preroll.

        Parameters
        ----------
        k : int
            Simulation step.

        Returns
        -------
        float
            s (negative during the preroll).
        """
        return (k - self.n_pre) / self.fs

    def done(self, k, face_mean_flow) -> bool:
        """Stall detection after step ``k``: records the stall step and the end of the run (``post_stall_s`` later).

        Parameters
        ----------
        k : int
            Simulation step just taken.
        face_mean_flow : float
            The compressor-face mean-flow perturbation after it (flow coefficient).

        Returns
        -------
        bool
            True when the run ends.
        """
        if self.stall_k is None and k > self.n_pre and face_mean_flow < -self.detect_drop:
            self.stall_k = k
            self.n_end = min(self.n_max, k + self.n_post)
        return k + 1 >= self.n_end


def ramp_open_loop(sim, row, rng, solver, grid, residual, ramp_spec, n_max, m):
    """The open-loop nonlinear harmonic model along the throttle ramp (no vane input); the residual pressure
    rise (:class:`analysis.rig.dynamics.PsiResidual`) of the face flow forces the inlet total pressure.

    Parameters
    ----------
    sim : RigSetup
        The simulator.
    row : dict
        The run-sheet row (for messages).
    rng : numpy.random.Generator
        The run's generator (the process noise).
    solver : analysis.model.OperatingPointSolver
        Warm-started steady states along the grid (each linearized, as ``solver.linear`` does, where the ramp goes).
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing).
    residual : analysis.rig.dynamics.PsiResidual
        The stalled characteristic's residual (``taylor=False``).
    ramp_spec : tuple
        ``(phi0, phi1, settle, ramp, n_pre, n_post)`` (flows, seconds, simulation steps).
    n_max : int
        Simulation steps at the most.
    m : int
        Flow coefficients ``2N+1``.

    Returns
    -------
    steps : Ramp
    ops : list of SteadyState
        The grid's operating points.
    truth : dict
        Empty (no controller).
    """
    # the warm-started steady states along the whole grid (the truth's, and the chain each solve starts from); the
    # models only where the ramp goes (it ends post_stall_s after the stall)
    ops = [solver.steady(float(phi)) for phi in grid]
    models = {}

    def model(j):
        lin = linearize(ops[j], solver.n_perturbation, keep_tau_perturbation=solver.keep_tau_perturbation)
        Phi, Gam = lifted(lin.A, lin.G, sim.h)
        models[j] = (Phi, Gam, lin.C, residual.about(ops[j].flow_at))
        return models[j]

    W = process_noise(sim, rng, n_max, m)
    steps = Ramp(sim, grid, ramp_spec, n_max, m)
    x = np.zeros(model(steps.j_of[0])[0].shape[0])
    xn, u, face = np.empty_like(x), np.empty(W.shape[1]), x[:m]
    um = u[:m]
    plans = {}  # per grid flow: the products by blocks (gemv_blocks: the same numbers), the residual's stepper

    def plan(j):
        if j not in plans:
            Phi, Gam, C, base = models[j] if j in models else model(j)
            ((_, _, c0, c1, Cb),) = gemv_blocks(C)
            ((_, _, p0, p1, Pb),) = gemv_blocks(Phi)
            plans[j] = (Cb, x[c0:c1], Pb, x[p0:p1], gemv_blocks(Gam, zero_blocks=False), residual.stepper(base))
        return plans[j]

    Wm, Wt = W[:, :m], W[:, m].tolist()  # dp_t1 coefficients; dp_s6
    j_of, Y, j_cur, neg_drop, k_last = steps.j_of.tolist(), steps.Y, None, -steps.detect_drop, n_max - 1
    for k in range(n_max):
        j = j_of[k]
        if j != j_cur:
            j_cur = j
            Cb, xc, Pb, xp, gains, res = plan(j)
            scratch = [(B, u[c0:c1], np.empty(r1 - r0), x[r0:r1]) for r0, r1, c0, c1, B in gains]
        _matmul(Cb, xc, Y[k])
        _add(Wm[k], res(face), um)
        u[m] = Wt[k]
        _matmul(Pb, xp, xn)
        _copyto(x, xn)
        for B, ub, tmp, out in scratch:  # + Gam u
            _matmul(B, ub, tmp)
            _add(out, tmp, out)
        if not _isfinite(_sum(x)) and not _finite(x).all():  # a finite sum: every element finite
            raise FloatingPointError(
                f"run {row['run_id']}: nonlinear stall model diverged at t = {steps.time(k):.3f} s"
            )
        f = x[0]
        if f < neg_drop or k == k_last:  # else Ramp.done is False and changes nothing
            if steps.done(k, f):
                break
            k_last = steps.n_end - 1
    return steps, ops, {}


def ramp_closed_loop(sim, row, rng, solver, grid, W, residual, ramp_spec):
    """The nonlinear harmonic model along the throttle ramp in closed loop with the run's controller.

    Per grid flow the augmented loop of :func:`analysis.rig.runs.loop.loop_system` (servos, plant, anti-alias
    filters) is discretized exactly at the simulation step; the control computer runs at the control rate with one
    sample of delay and the ±15° limit, as in :func:`analysis.rig.runs.loop.closed_loop`; the stalled
    characteristic's residual (beyond its tangent, Eq. 5.10 and the stalled branch) enters at the compressor face
    flow ``dphi^(3)``.

    Truth: the sampled linear loop's growth rate on the grid (with this run's servos) and the flow where
    it crosses zero (``linear_loop_stall_point``), the saturated fraction of the commands.

    Parameters
    ----------
    sim : RigSetup
        The simulator.
    row : dict
        The run-sheet row (``controller``, the distortion for ``LQG``; ``run_id`` for messages).
    rng : numpy.random.Generator
        The run's generator (servos, disturbances, the controller's measurement noise).
    solver : analysis.model.OperatingPointSolver
        Warm-started linear models along the grid.
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing).
    W : ndarray, shape (n_max, 2N+2)
        Process noise (``dp_t1`` coefficients, ``dp_s6``) at the simulation rate.
    residual : analysis.rig.dynamics.PsiResidual
        The stalled characteristic's residual (``taylor=False``).
    ramp_spec : tuple
        ``(phi0, phi1, settle, ramp, n_pre, n_post)`` (flows, seconds, simulation steps).

    Returns
    -------
    steps : Ramp
    ops : list of SteadyState
        The operating points of the grid flows the ramp reached.
    disturbances : tuple
        ``(dist_1rev, modulation)``, each (n_max, 16) (:func:`analysis.rig.runs.signals.disturbance_terms`).
    truth : dict
        The controller's truth group.
    """
    N, m = sim.N, fourier.n_coefficients(sim.N)
    n_max = W.shape[0]
    servo = Servo.from_rig(sim.rig, rng, sim.fs)
    Mv = vane_coefficient_matrix(sim.rig.vane_angles_deg, N, sim.rig["agvs"]["spacing_deg"])
    S = fourier.synthesis_matrix(N, sim.theta_s)
    ctrl, truth = controller(sim, str(row["controller"]), row)
    t = np.arange(n_max) / sim.fs
    dist_1rev, modulation = disturbance_terms(sim, row, rng, t / sim.ts)
    n_ctrl = -(-n_max // sim.decim)
    extra = controller_view(sim, dist_1rev, rng, n_ctrl)
    models, ops = {}, {}

    def model(j):
        """The loop at grid flow ``j``, built when the ramp first reaches it (flows below the stall: never)."""
        if j not in models:
            lin = solver.linear(float(grid[j]))
            ops[j] = lin.steady
            L = loop_system(sim, lin, servo, Mv, S)
            Phi, Gam = lifted(L["A"], L["B"], sim.h)
            Cof, base = np.vstack([L["Cout"], L["Cface"]]), residual.about(lin.steady.flow_at)
            models[j] = (
                Phi,
                Gam[:, :nv],
                Gam[:, nv:],
                Cof,
                L["Cy"],
                base,
                (residual.stepper(base), 2 * nv),
            )
        return models[j]

    nv = sim.rig["agvs"]["count"]
    steps = Ramp(sim, grid, ramp_spec, n_max, m)
    commands = _closed_loop_steps(sim, row, steps, model, ctrl, extra, W, servo.limit_deg)
    n_visited = max(models) + 1  # grid flows the ramp reached
    phi_lin, growth = linear_loop_stall_point(sim, model, ctrl, grid, n_visited)
    ops = [ops[j] for j in range(n_visited)]  # the ramp visits every grid flow down to the last it reached
    n_used = -(-steps.n_end // sim.decim)
    sat = np.abs(commands[:n_used]) >= servo.limit_deg - 1e-9
    k_pre = n_used if steps.stall_k is None else steps.stall_k // sim.decim  # the pre-stall part of the record
    k_2s = max(0, k_pre - int(round(2.0 * sim.daq_rate)))
    truth.update(
        {
            "computational_delay_samples": (1, "1"),
            "control_rate": (sim.daq_rate, "Hz"),
            "grid_growth_rate": (np.array([[grid[j], growth[j]] for j in sorted(growth)]), "phi, omega_r"),
            "linear_loop_stall_point": (phi_lin, "1"),
            "saturated_fraction": (float(np.mean(sat)), "1"),
            "saturated_fraction_2s_before_stall": (float(np.mean(sat[k_2s:k_pre])) if k_pre > k_2s else 0.0, "1"),
            "max_abs_command_before_stall": (float(np.abs(commands[:k_pre]).max()) if k_pre else 0.0, "deg"),
        }
    )
    return steps, ops, (dist_1rev, modulation), truth


def _closed_loop_steps(sim, row, steps, model, ctrl, extra, W, lim):
    """Step the closed loop of :func:`ramp_closed_loop` along the ramp ``steps`` (fills ``steps.Y``).

    Per simulation step: the outputs ``[Cout; Cface] x`` (the flow at x_m recorded, the face flow's residual
    pressure rise added to the process noise), every ``decim`` steps the control computer (its sample of the
    filtered sensors, one step of its states, the command applied one sample later, limited to ``lim``), and
    ``x <- Phi x + Gc c + Gw w``; the products by the matrices' blocks that are not zero (:class:`_LoopPlan`, the
    same numbers as the whole products).

    Parameters
    ----------
    sim : RigSetup
        The simulator (``decim``).
    row : dict
        The run-sheet row (``run_id`` for messages).
    steps : Ramp
        The ramp (grid index per step, stall detection); its ``Y`` is filled.
    model : callable
        ``model(j)``: the loop at grid flow ``j`` (:func:`ramp_closed_loop`), built in the order the ramp needs them.
    ctrl : analysis.control.loop.DiscreteController
        The controller on the sensors (radians per flow coefficient).
    extra : ndarray, shape (n_ctrl, 16)
        What the control computer also samples (:func:`analysis.rig.runs.loop.controller_view`).
    W : ndarray, shape (n_max, 2N+2)
        Process noise at the simulation rate (``dp_t1`` coefficients, ``dp_s6``).
    lim : float
        Command limit, degrees.

    Returns
    -------
    ndarray, shape (n_ctrl, n_v)
        The vane commands at the control rate, degrees (zero after the run's end).

    Raises
    ------
    FloatingPointError
        The state is no longer finite.
    """
    n_max, m, decim = W.shape[0], steps.Y.shape[1], sim.decim
    Kd, Ckd, Ak, Bk = np.rad2deg(ctrl.Dk), np.rad2deg(ctrl.Ck), ctrl.Ak, ctrl.Bk
    dynamic = ctrl.n_states > 0
    plan = _LoopPlan(model(0), W.shape[1])
    x, xn, w, wm, xk = plan.x, plan.xn, plan.w, plan.w[:m], np.zeros(ctrl.n_states)
    c = nxt = np.zeros(Ckd.shape[0])
    commands = np.zeros((extra.shape[0], c.size))
    Wm, Wt = W[:, :m], W[:, m].tolist()  # dp_t1 coefficients; dp_s6
    j_of, Y, j_held, j_cur, neg_drop, k_last = steps.j_of.tolist(), steps.Y, None, None, -steps.detect_drop, n_max - 1
    for k in range(n_max):
        j = j_of[k]
        if j != j_cur:
            j_cur = j
            Gc, residual, (Co, xo), (Cs, xs), transition, noise = plan.use(j, model(j))
        if k % decim == 0:
            kc = k // decim
            c = nxt
            commands[kc] = c
            y = Cs @ xs + extra[kc]
            u = Kd @ y
            if dynamic:
                u = u + Ckd @ xk
                xk = Ak @ xk + Bk @ y
            nxt = _clip(u, -lim, lim)
            j_held = None
        if j != j_held:  # the held command's increment: new command or new grid flow
            gc, j_held = Gc @ c, j
        yo = Co @ xo
        Y[k] = yo[:m]
        _add(Wm[k], residual(yo[m:]), wm)
        w[m] = Wt[k]
        _matmul(*transition)  # Phi x into xn
        _add(xn, gc, x)
        for B, wb, tmp, out in noise:  # + Gw w
            _matmul(B, wb, tmp)
            _add(out, tmp, out)
        if not _isfinite(_sum(x)) and not _finite(x).all():  # a finite sum: every element finite
            raise FloatingPointError(
                f"run {row['run_id']}: nonlinear closed-loop stall model diverged at t = {steps.time(k):.3f} s"
            )
        f = yo[m]
        if f < neg_drop or k == k_last:  # else Ramp.done is False and changes nothing
            if steps.done(k, f):
                break
            k_last = steps.n_end - 1
    return commands


class _LoopPlan:
    """The products of :func:`_closed_loop_steps` by blocks (:func:`gemv_blocks`: the outputs' and sensors' columns,
    the noise's rows), on the state ``x``, the next state ``xn`` and the noise input ``w``, arrays allocated once
    (views of them per grid flow). ``Phi x`` stays whole: cut into the servo, plant and filter rows it has fewer
    products but costs more (three calls).

    Parameters
    ----------
    first : tuple
        The first loop model (:func:`ramp_closed_loop`'s ``model(0)``): the state's size.
    n_w : int
        Noise inputs ``2N+2``.
    """

    def __init__(self, first, n_w):
        n = first[0].shape[0]
        self.x, self.xn, self.w = np.zeros(n), np.empty(n), np.empty(n_w)
        self._plans = {}

    def use(self, j, loop):
        """The products at grid flow ``j``.

        Parameters
        ----------
        j : int
            Grid index.
        loop : tuple
            ``model(j)``: ``(Phi, Gc, Gw, Cof, Cy, base, (residual, n_servo))``.

        Returns
        -------
        tuple
            ``(Gc, residual, (Cof', x'), (Cy', x'), transition, noise)``: ``Cof' @ x'`` and ``Cy' @ x'`` the outputs
            and sensors; ``transition`` ``(Phi', x', xn)``: ``Phi' @ x'`` is ``Phi x`` (written into ``xn``);
            ``noise`` ``[(B, w[c0:c1], scratch, x[r0:r1])]`` the blocks of ``Gw w`` (the servos' zero rows left out).
        """
        if j not in self._plans:
            Phi, Gc, Gw, Cof, Cy, _, (residual, n_s) = loop
            x, xn, w = self.x, self.xn, self.w
            noise = [
                (B, w[c0:c1], np.empty(r1 - r0), x[r0:r1])
                for r0, r1, c0, c1, B in gemv_blocks(Gw, [(0, n_s), (n_s, x.size)], zero_blocks=False)
            ]
            (_, _, p0, p1, Pb), (_, _, o0, o1, Co), (_, _, s0, s1, Cs) = (
                gemv_blocks(Phi) + gemv_blocks(Cof) + gemv_blocks(Cy)
            )
            transition = (Pb, x[p0:p1], xn)
            self._plans[j] = (np.ascontiguousarray(Gc), residual, (Co, x[o0:o1]), (Cs, x[s0:s1]), transition, noise)
        return self._plans[j]


def linear_loop_stall_point(sim, model, ctrl, grid, n_visited):
    """The sampled linear loop's neutral flow: bisection on the grid flows, linear in between.

    Parameters
    ----------
    sim : RigSetup
        The simulator (``decim``, ``h``).
    model : callable
        ``model(j)`` the loop at grid flow ``j`` (``(Phi, Gc, Gw, Cof, Cy, base)``, :func:`ramp_closed_loop`).
    ctrl : analysis.control.loop.DiscreteController
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing).
    n_visited : int
        Grid flows the ramp reached; the search goes further down (8 at a time) if the loop is still stable there.

    Returns
    -------
    phi_lin : float
        Flow coefficient where the least-stable eigenvalue of the sampled loop (:func:`sampled_loop_eigenvalues`)
        crosses zero (NaN if it does not on the grid).
    growth : dict
        Growth rate (omega_r) per grid index evaluated.
    """
    growth = {}

    def rate(j):
        if j not in growth:
            Phi, Gc, _, _, Cy = model(j)[:5]
            growth[j] = float(sampled_loop_eigenvalues(sim, Phi, Gc, ctrl, Cy)[1][0].real)
        return growth[j]

    lo, hi = 0, n_visited - 1
    while rate(hi) < 0 and hi < len(grid) - 1:  # stalled before the linear loop: look further down
        hi = min(len(grid) - 1, hi + 8)
    phi_lin = float("nan")
    if rate(lo) < 0 < rate(hi):
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if rate(mid) < 0 else (lo, mid)
        g0, g1 = growth[lo], growth[hi]
        phi_lin = float(grid[lo] + (grid[hi] - grid[lo]) * g0 / (g0 - g1))
    return phi_lin, growth


def write_record(sim, ctx, run_dir, sp, grid, steps, ops, phis_sensors, phi_sensors, truth_ctrl):
    """Write the stall run's hot-wire log; its truth and summary (``(files, truth, extra)``).

    Parameters
    ----------
    sim : RigSetup
        The simulator (``simulation.stall_model`` for the truth's characteristic).
    ctx : RunContext
        The run.
    run_dir : pathlib.Path
        The run's raw folder (``hotwire.h5``).
    sp : analysis.model.StallPoint
        The model's stall point (truth).
    grid : ndarray, shape (n_grid,)
        Grid mean flows (decreasing).
    steps : Ramp
        The ramp as the loop took it (:meth:`Ramp.n_recorded` steps of it recorded).
    ops : list of SteadyState
        The grid's operating points (throttle constants, steady flow).
    phis_sensors : ndarray, shape (n_grid, 16)
        Steady flow at the hot-wires per grid flow.
    phi_sensors : ndarray, shape (n_sim, 16)
        Flow coefficient at the hot-wires.
    truth_ctrl : dict
        The controller's truth group (empty in open loop).

    Returns
    -------
    files : list of dict
        The hot-wire log's manifest entry.
    truth : dict
        Groups ``stall`` (model stall point, detection, set point and face mean flow per DAQ sample, the grid),
        ``characteristic`` (the stalled branch) and, in closed loop, ``controller``.
    extra : dict
        The manifest's summary: model stall point, ``stalled``, set point at stall, stall time (s), controller
        (and the linear loop's stall point in closed loop).
    """
    n_sim = steps.n_recorded(sim.decim)
    Y, target, j_of, stall_k = steps.Y[:n_sim], steps.target[:n_sim], steps.j_of[:n_sim], steps.stall_k
    n_pre = steps.n_pre
    row = ctx.row
    sc = sim.s["stall_model"]
    phi0, phi1, settle, ramp = steps.spec
    u_w0 = float(sim.rig["nominal"]["wheel_speed_m_s"])
    speed = np.full(n_sim, u_w0)
    rec0 = n_pre // sim.decim
    n_rec = n_sim // sim.decim - rec0
    throttle = throttle_position(np.array([op.throttle_constant for op in ops])[j_of])
    files = [
        hotwire_record(
            sim,
            ctx,
            run_dir / "hotwire.h5",
            phi_sensors,
            speed,
            rec0,
            n_rec,
            throttle=throttle,
            screen_angle_deg=float(row["screen_angle_deg"]),
            daq_t0=30.0,
            trigger_id=1,
        )
    ]
    stalled = stall_k is not None
    t_stall = (stall_k - n_pre) / sim.fs if stalled else float("nan")
    phi_at_stall = float(target[stall_k]) if stalled else float("nan")
    # the onset: last time the first-harmonic amplitude was below 3x its pre-ramp level
    truth = {
        "stall": {
            "model_stall_point": (sp.mean_flow, "1"),
            "model_stall_eigenvalue": (complex(sp.eigenvalue), "omega_r"),
            "stalled": (int(stalled), "1"),
            "stall_time": (t_stall, "s since record start"),
            "mean_flow_setpoint_at_stall": (phi_at_stall, "1"),
            "setpoint": (target[:: sim.decim][rec0:], "1"),
            "face_mean_flow": (target[:: sim.decim][rec0:] + Y[:: sim.decim, 0][rec0:], "1"),
            "ramp": ([phi0, phi1, settle, ramp], "phi, phi, s, s"),
            "grid_mean_flow": (grid[: len(ops)], "1"),
            "grid_flow_at_hotwires": (phis_sensors, "1"),
        },
        "characteristic": {
            "phi_branch": (sc["phi_branch"], "1"),
            "phi_valley": (sc["phi_valley"], "1"),
            "psi_valley": (sc["psi_valley"], "1"),
            "reverse_curvature": (sc["reverse_curvature"], "1"),
        },
    }
    extra = {
        "model_stall_point": sp.mean_flow,
        "stalled": stalled,
        "mean_flow_setpoint_at_stall": phi_at_stall,
        "stall_time_s": t_stall,
        "controller": str(row["controller"]),
    }
    if truth_ctrl:
        truth["controller"] = truth_ctrl
        extra["linear_loop_stall_point"] = truth_ctrl["linear_loop_stall_point"][0]
    return files, truth, extra
