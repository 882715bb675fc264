"""Steady, circumferentially nonuniform flow of the basic (Eq. 3.52) and extended (Eqs. 3.65–3.66) models.

Unknowns (mean flow ``phi_0`` given):

* basic: the harmonics ``n >= 1`` of ``phi_s`` and the plenum pressure ``p_s5``;
* extended (XHG): also the lagged rotor loss ``l_r(theta)``; the stator loss is quasi-steady,
  ``l_s = l_ss(phi_s)`` (Eq. 3.60 in steady state).

Equations, projected exactly onto harmonics ``0..n`` (Galerkin with alias-free quadrature on an
oversampled grid — the pseudo-spectral form of "least squares with truncation" of §3.3.3)::

    momentum:  -psi_i(phi) + l_r + l_ss(phi) + mu_r dphi/dtheta + p_s5 - p_t1 = 0      (3.65, p_s6 = 0)
    rotor:     tau_f b_r dl_r/dtheta - phi (l_rs(phi) - l_r) = 0                         (3.66 x phi)
    basic:     -psi(phi) + mu_r dphi/dtheta + p_s5 - p_t1 = 0                              (3.52)

with ``l_rs = r (psi_i - psi)``, ``l_ss = (1 - r)(psi_i - psi)`` and ``tau_r = tau_f b_r / phi`` (3.61).
They are solved by Newton's method with the analytic Jacobian; a failed solve raises
:class:`SteadyStateError`, it never returns an unconverged operating point.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg.lapack import dgesv as _gesv

from analysis import fourier
from analysis.model import memo
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion

__all__ = ["SteadyState", "SteadyStateError", "solve_steady_state", "MODELS"]

MODELS = ("basic", "xhg")


class SteadyStateError(ValueError):
    """The steady-state equations could not be solved to the requested tolerance."""


@dataclass
class SteadyState:
    """A converged steady operating point.

    Attributes
    ----------
    compressor, distortion : the inputs
    model : ``"basic"`` or ``"xhg"``
    mean_flow : float, ``phi_s0``
    phi : ndarray (2n+1,), steady flow coefficient at the compressor face (Eq. 3.2 layout)
    loss_rotor, loss_stator : ndarray (2n+1,), steady losses ``l_r``, ``l_s`` (zeros for ``basic``)
    plenum_pressure : float, ``p_s5`` over ``rho u_w^2`` (atmosphere = 0 = ``p_s6``)
    inlet_total_pressure : ndarray (2n+1,), ``p_t1`` coefficients
    reference_flow : float, flow used to convert dynamic heads (Eq. 2.2)
    residual_norm : float, max-norm of the projected residual
    iterations : int
    """

    compressor: Compressor
    distortion: Distortion
    model: str
    mean_flow: float
    phi: np.ndarray
    loss_rotor: np.ndarray
    loss_stator: np.ndarray
    plenum_pressure: float
    inlet_total_pressure: np.ndarray
    reference_flow: float
    residual_norm: float
    iterations: int
    options: dict = field(default_factory=dict)

    @property
    def n_steady(self) -> int:
        return fourier.n_harmonics(self.phi)

    @property
    def throttle_constant(self) -> float:
        """``k_t`` of Eq. 3.34 with ``p_s6 = 0``: ``p_s5 = k_t phi_0^2 / 2``."""
        return 2.0 * self.plenum_pressure / self.mean_flow**2

    # ------------------------------------------------------------------ profiles
    def flow_at(self, theta, x: float = 0.0) -> np.ndarray:
        """Steady axial flow coefficient at angles ``theta`` (rad) and axial station ``x`` (<= 0).

        Upstream of the compressor the flow is the far-upstream (rotational) part set by the inlet
        total pressure, ``phi_inf,n = p_t1,n / phi_0`` (linearized, uniform far-field static pressure),
        plus the irrotational part that decays as ``e^{n x}`` (§4.1.1).

        Parameters
        ----------
        theta : array_like
            Annulus angles, rad, positive with the rotor.
        x : float
            Axial station over the mean radius, ``<= 0`` (0 = compressor face).

        Returns
        -------
        ndarray, shape of ``theta``
            ``phi_s(theta, x)``.
        """
        return fourier.synthesize(self.flow_coefficients_at(x), theta)

    def flow_on_grid(self, n_points: int) -> np.ndarray:
        """Steady flow coefficient at the compressor face on the equally spaced grid of ``n_points`` angles.

        The values of ``flow_at(fourier.grid(n_points))``, bit for bit, with the grid's synthesis matrix built
        once per process (every linearization and mass-averaged pressure rise samples the flow on a grid).

        Parameters
        ----------
        n_points : int
            Points ``M`` of :func:`analysis.fourier.grid` (angles ``2 pi j / M``, rad).

        Returns
        -------
        ndarray, shape (n_points,)
            ``phi_s(theta_j)`` at the face.
        """
        return _on_grid(self.phi, n_points)

    def flow_coefficients_at(self, x: float = 0.0) -> np.ndarray:
        """Coefficients of the steady flow at station ``x`` (see :meth:`flow_at`).

        Parameters
        ----------
        x : float
            Axial station over the mean radius, ``<= 0``.

        Returns
        -------
        ndarray, shape (2 n_steady + 1,)
            Real layout of Eq. 3.2 (a copy).

        Raises
        ------
        ValueError
            If ``x > 0``.
        """
        x = float(x)
        if x > 0:
            raise ValueError(f"axial station x must be <= 0 (upstream of the compressor face); got {x}")
        if x == 0.0:
            return self.phi.copy()
        far = self.inlet_total_pressure / self.mean_flow
        far[0] = self.mean_flow
        decay = np.exp(fourier.harmonic_index(self.n_steady) * x)
        return far + (self.phi - far) * decay

    def static_pressure_at(self, theta, x: float = 0.0) -> np.ndarray:
        """Steady static pressure (over ``rho u_w^2``, relative to atmosphere) at station ``x``.

        Linearized about the mean flow: harmonics ``n >= 1`` are ``-phi_0 (phi_n(0) - phi_inf,n) e^{n x}``
        (they decay upstream, §4.1.1); the mean is ``p_t1,0 - phi_0^2 / 2``.

        Parameters
        ----------
        theta : array_like
            Annulus angles, rad.
        x : float
            Axial station over the mean radius, ``<= 0``.

        Returns
        -------
        ndarray, shape of ``theta``
            Static pressure over ``rho u_w^2``.
        """
        coeffs = self.static_pressure_coefficients_at(x)
        return fourier.synthesize(coeffs, theta)

    def static_pressure_coefficients_at(self, x: float = 0.0) -> np.ndarray:
        """Coefficients of the steady static pressure at station ``x`` (see :meth:`static_pressure_at`).

        Parameters
        ----------
        x : float
            Axial station, ``<= 0``: the harmonics ``n >= 1`` decay as ``e^{n x}`` upstream of the face.

        Returns
        -------
        ndarray, shape (2 n_steady + 1,)
            Real layout of Eq. 3.2, over ``rho u_w^2``.
        """
        phi_x = self.flow_coefficients_at(x)
        far = self.inlet_total_pressure / self.mean_flow
        far[0] = self.mean_flow
        ps = -self.mean_flow * (phi_x - far)
        ps[0] = self.inlet_total_pressure[0] - 0.5 * self.mean_flow**2
        return ps

    def inlet_total_pressure_at(self, theta) -> np.ndarray:
        """Far-upstream total pressure ``p_t1(theta)`` (truncated series used by the model).

        Parameters
        ----------
        theta : array_like
            Annulus angles, rad.

        Returns
        -------
        ndarray, shape of ``theta``
            ``p_t1`` over ``rho u_w^2``, relative to atmosphere.
        """
        return fourier.synthesize(self.inlet_total_pressure, theta)

    def slope_at(self, theta) -> np.ndarray:
        """Local characteristic slope ``d psi / d phi`` at ``phi_s(theta)`` (Fig. 4.11).

        Parameters
        ----------
        theta : array_like
            Annulus angles, rad (flow at the compressor face).

        Returns
        -------
        ndarray, shape of ``theta``
            The slope, dimensionless.
        """
        return self.compressor.dpsi_dphi(self.flow_at(theta))

    def pressure_rise(self, average: str = "area") -> float:
        """Inlet-total to plenum-static pressure rise ``p_s5 - <p_t1>``.

        ``average='area'`` uses the area-averaged inlet total pressure, ``'mass'`` the mass-averaged
        (weighted by ``phi_s``) one. The thesis does not say which it used (see errata notes).

        Parameters
        ----------
        average : {"area", "mass"}
            How ``p_t1`` is averaged around the annulus.

        Returns
        -------
        float
            The pressure rise over ``rho u_w^2``.

        Raises
        ------
        ValueError
            For another ``average``.
        """
        if average == "area":
            return float(self.plenum_pressure - self.inlet_total_pressure[0])
        if average == "mass":  # flow_at and inlet_total_pressure_at on grid(1024), the grid's matrix built once
            w = self.flow_on_grid(1024)
            return float(self.plenum_pressure - np.sum(w * _on_grid(self.inlet_total_pressure, 1024)) / np.sum(w))
        raise ValueError(f"average must be 'area' or 'mass'; got {average!r}")


# ---------------------------------------------------------------------------- solver
# shape: eleven parameters - the physical inputs (compressor, distortion, mean flow or throttle constant), then the
# keyword-only numerics of ModelSettings and the Newton controls; ModelSettings.steady passes them from the config.
@memo.memoise("steady")  # inside a fat job, an exact repeat (same inputs, same warm start) is solved once
def solve_steady_state(
    compressor: Compressor,
    distortion: Distortion,
    mean_flow: float | None = None,
    *,
    throttle: float | None = None,
    model: str = "xhg",
    n_steady: int = 32,
    tol: float = 1e-11,
    max_iter: int = 40,
    dynamic_head_reference: str | float = "operating",
    initial: SteadyState | None = None,
    steady_losses: str = "lagged",
) -> SteadyState:
    """Solve the steady nonuniform flow at a mean flow coefficient or a throttle constant.

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    mean_flow : float, optional
        Mean flow coefficient ``phi_s0`` (> 0). Give exactly one of ``mean_flow`` and ``throttle``.
    throttle : float, optional
        Throttle constant ``k_t`` (> 0) of Eq. 3.34.
    model : {"xhg", "basic"}
        Extended (Table 3.1) or basic (Eq. 3.52) Hynes–Greitzer model.
    n_steady : int
        Harmonics of the steady flow (§3.3.3; >= 1).
    tol : float
        Convergence tolerance on the max-norm of the projected residual.
    max_iter : int
        Newton iterations allowed.
    dynamic_head_reference : "operating" or float
        Flow coefficient converting dynamic heads (Eq. 2.2): the operating mean flow, or a fixed value.
    initial : SteadyState, optional
        Warm start (e.g. the neighbouring point of a sweep).
    steady_losses : {"lagged", "quasi-steady"}
        XHG only. ``"lagged"`` (default, reproduces the thesis) solves Eq. 3.66 for the rotor loss
        around the annulus; ``"quasi-steady"`` uses ``l_r = l_rs(phi_s)``, i.e. the steady flow of the
        basic model (an open choice of the thesis, see errata notes).

    Returns
    -------
    SteadyState

    Raises
    ------
    ValueError
        For a non-positive mean flow or throttle, an unknown model, too few harmonics.
    SteadyStateError
        If Newton's method does not converge or the flow reverses somewhere on the annulus.
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}; got {model!r}")
    if steady_losses not in ("lagged", "quasi-steady"):
        raise ValueError(f"steady_losses must be 'lagged' or 'quasi-steady'; got {steady_losses!r}")
    n_steady = int(n_steady)
    if n_steady < 1:
        raise ValueError(f"n_steady must be >= 1 harmonic; got {n_steady}")
    if (mean_flow is None) == (throttle is None):
        raise ValueError("give exactly one of mean_flow (phi_s0 > 0) and throttle (k_t > 0)")
    if throttle is not None:
        return _solve_at_throttle(
            compressor,
            distortion,
            float(throttle),
            model=model,
            n_steady=n_steady,
            tol=tol,
            max_iter=max_iter,
            dynamic_head_reference=dynamic_head_reference,
        )
    mean_flow = float(mean_flow)
    if not np.isfinite(mean_flow) or mean_flow <= 0:
        raise ValueError(f"mean_flow must be a positive flow coefficient (0 < phi_s0); got {mean_flow!r}")
    ref = _reference_flow(dynamic_head_reference, mean_flow)
    pt1 = distortion.coefficients(n_steady, ref)
    solve_model = "basic" if (model == "xhg" and steady_losses == "quasi-steady") else model
    problem = _Problem(compressor, solve_model, n_steady, mean_flow, pt1)

    u0 = problem.initial_guess(initial)
    try:
        u, res, it = problem.newton(u0, tol, max_iter)
    except SteadyStateError:
        # continuation in the distortion depth from the uniform solution
        u = problem.initial_guess(None)
        for frac in np.linspace(0.25, 1.0, 4):
            sub = _Problem(compressor, solve_model, n_steady, mean_flow, pt1 * frac)
            u, res, it = sub.newton(u, tol, max_iter)
    phi, p5, lr = problem.unpack(u)
    th = fourier.grid(problem.M)
    phi_grid = problem.S @ phi
    if phi_grid.min() <= 0:
        raise SteadyStateError(
            f"steady flow reverses on the annulus (min phi_s = {phi_grid.min():.4f} at mean flow "
            f"{mean_flow:.4f}); the model needs phi_s > 0 everywhere"
        )
    if model == "xhg":
        ls = problem.P @ ((1.0 - compressor.reaction) * compressor.loss(phi_grid))
        if lr is None:  # quasi-steady rotor loss
            lr = problem.P @ (compressor.reaction * compressor.loss(phi_grid))
    else:
        ls = lr = np.zeros_like(phi)
    return SteadyState(
        compressor=compressor,
        distortion=distortion,
        model=model,
        mean_flow=mean_flow,
        phi=phi,
        loss_rotor=lr,
        loss_stator=ls,
        plenum_pressure=float(p5),
        inlet_total_pressure=pt1,
        reference_flow=ref,
        residual_norm=float(res),
        iterations=int(it),
        options={
            "tol": tol,
            "dynamic_head_reference": dynamic_head_reference,
            "grid": int(th.size),
            "steady_losses": steady_losses if model == "xhg" else None,
        },
    )


def _reference_flow(spec, mean_flow: float) -> float:
    if isinstance(spec, str):
        if spec != "operating":
            raise ValueError(f"dynamic_head_reference must be 'operating' or a positive number; got {spec!r}")
        return mean_flow
    value = float(spec)
    if not value > 0:
        raise ValueError(f"dynamic_head_reference must be positive; got {value!r}")
    return value


class _Problem:
    """Residual and Jacobian of the projected steady equations (internal)."""

    def __init__(self, comp: Compressor, model: str, n: int, mean_flow: float, pt1: np.ndarray):
        self.comp, self.model, self.n, self.mean_flow, self.pt1 = comp, model, n, mean_flow, pt1
        self.m = fourier.n_coefficients(n)
        degree = max(len(comp.psi_coeffs), len(comp.psi_i_coeffs)) - 1
        self.M, self.S, self.P, self.D = _collocation(n, degree)
        r = comp.reaction
        if model == "xhg":
            self.rise = comp.psi_i
            self.rise_slope = comp.dpsi_i_dphi
        else:
            self.rise = comp.psi
            self.rise_slope = comp.dpsi_dphi
        self.l_rs = lambda p: r * comp.loss(p)
        self.l_rs_slope = lambda p: r * comp.loss_slope(p)
        self.l_ss = lambda p: (1.0 - r) * comp.loss(p)
        self.l_ss_slope = lambda p: (1.0 - r) * comp.loss_slope(p)
        self.tb = comp.tau_f * comp.b_r

    # unknown vector u = [phi_1.. (m-1), p5, (l_r (m) for xhg)]
    def unpack(self, u):
        m = self.m
        phi = np.concatenate([[self.mean_flow], u[: m - 1]])
        p5 = u[m - 1]
        lr = u[m:] if self.model == "xhg" else None
        return phi, p5, lr

    def initial_guess(self, initial: SteadyState | None):
        comp, m = self.comp, self.m
        if initial is not None:
            phi = fourier.pad(initial.phi, self.n).copy()
            phi[0] = self.mean_flow
            p5 = initial.plenum_pressure + (comp.psi(self.mean_flow) - comp.psi(initial.mean_flow))
            parts = [phi[1:], [p5]]
            if self.model == "xhg":
                lr = fourier.pad(initial.loss_rotor, self.n).copy()
                if not np.any(lr):  # warm start from a basic-model point: quasi-steady loss
                    lr[0] = self.l_rs(initial.mean_flow)
                lr[0] += self.l_rs(self.mean_flow) - self.l_rs(initial.mean_flow)
                parts.append(lr)
            return np.concatenate(parts)
        phi = np.zeros(m)
        phi[0] = self.mean_flow
        p5 = comp.psi(self.mean_flow) + self.pt1[0]
        parts = [phi[1:], [p5]]
        if self.model == "xhg":
            lr = np.zeros(m)
            lr[0] = self.l_rs(self.mean_flow)
            parts.append(lr)
        return np.concatenate(parts)

    def residual(self, u):
        """Projected residual at ``u`` and the grid values the Jacobian reuses (:meth:`jacobian`).

        The loss ``psi_i - psi`` on the grid is evaluated once and shared by the stator and rotor loss terms (and
        the Jacobian's rotor-loss row): the numbers of evaluating it for each term.
        """
        comp, m, S, P, D = self.comp, self.m, self.S, self.P, self.D
        phi, p5, lr = self.unpack(u)
        pg = S @ phi
        e0 = np.zeros(m)
        e0[0] = 1.0
        if self.model == "basic":
            R = P @ (-self.rise(pg)) + comp.mu_r * (D @ phi) + p5 * e0 - self.pt1
            return R, (pg, None, e0, None)
        lrg = S @ lr
        rise, loss = comp.rise_and_loss(pg)
        r = comp.reaction
        Rm = P @ (-rise + (1.0 - r) * loss) + lr + comp.mu_r * (D @ phi) + p5 * e0 - self.pt1  # l_ss
        Rl = self.tb * (D @ lr) - P @ (pg * (r * loss - lrg))  # l_rs = r loss
        return np.concatenate([Rm, Rl]), (pg, lrg, e0, loss)

    def jacobian(self, grid_values):
        """Analytic Jacobian of :meth:`residual` from its grid values ``(phi_s, l_r, e0, loss)``.

        Assembled in place (the blocks of ``np.block``); the loss slope on the grid is evaluated once for the
        stator and rotor rows.
        """
        comp, m, S, P, D = self.comp, self.m, self.S, self.P, self.D
        pg, lrg, e0, loss = grid_values
        if self.model == "basic":
            J_phi = P @ (-self.rise_slope(pg)[:, None] * S) + comp.mu_r * D
            return np.column_stack([J_phi[:, 1:], e0])
        r = comp.reaction
        rise_slope, slope = comp.rise_and_loss_slopes(pg)
        Jm_phi = P @ ((-rise_slope + (1.0 - r) * slope)[:, None] * S) + comp.mu_r * D  # l_ss slope
        Jl_phi = -P @ ((r * loss + pg * (r * slope) - lrg)[:, None] * S)  # l_rs, l_rs slope
        Jl_lr = self.tb * D + P @ (pg[:, None] * S)
        J = np.zeros((2 * m, 2 * m))
        J[:m, : m - 1] = Jm_phi[:, 1:]
        J[:m, m - 1] = e0
        J[:m, m:] = np.eye(m)
        J[m:, : m - 1] = Jl_phi[:, 1:]
        J[m:, m:] = Jl_lr
        return J

    def step(self, J, R):
        """The Newton step ``J^-1 (-R)``: LAPACK ``gesv`` (LU with partial pivoting), the factorization and solve of
        ``scipy.linalg.solve`` for a general matrix without its structure detection and condition estimate."""
        if not (np.isfinite(J).all() and np.isfinite(R).all()):
            raise SteadyStateError(
                f"steady-state Jacobian is singular at mean flow {self.mean_flow:.4f}: array must not contain infs or NaNs"
            )
        _, _, step, info = _gesv(J, -R)
        if info != 0:
            raise SteadyStateError(
                f"steady-state Jacobian is singular at mean flow {self.mean_flow:.4f}: Matrix is singular."
            )
        return step

    def newton(self, u, tol, max_iter):
        """Damped Newton iteration from ``u``; the Jacobian is formed only where a step is taken from."""
        R, grid_values = self.residual(u)
        norm = np.max(np.abs(R))
        for it in range(1, max_iter + 1):
            if norm < tol:
                return u, norm, it - 1
            step = self.step(self.jacobian(grid_values), R)
            lam = 1.0
            while True:
                u_new = u + lam * step
                R_new, values_new = self.residual(u_new)
                norm_new = np.max(np.abs(R_new))
                if np.isfinite(norm_new) and norm_new < (1.0 - 0.25 * lam) * norm or lam < 1e-3:
                    break
                lam *= 0.5
            if not np.isfinite(norm_new):
                break
            u, R, grid_values, norm = u_new, R_new, values_new, norm_new
        if norm < tol:
            return u, norm, max_iter
        raise SteadyStateError(
            f"steady state did not converge at mean flow {self.mean_flow:.4f} ({self.model}, "
            f"{self.n} harmonics): residual {norm:.3e} > tolerance {tol:.1e} after {max_iter} Newton steps"
        )


@functools.lru_cache(maxsize=32)
def _collocation(n: int, degree: int):
    """Grid size ``M`` and the read-only ``S`` (M, 2n+1), ``P`` (2n+1, M), ``D_theta`` of the steady problem.

    ``phi * l_rs(phi)`` has degree ``degree + 1`` in ``phi`` for characteristics of degree ``degree``: the
    alias-free projection of ``n`` harmonics needs ``M > (degree + 2) n``. The matrices depend on ``(n, degree)``
    only, so every solve of a sweep shares them (built once per process).
    """
    M = fourier._fft_size((degree + 2) * n + 2)
    S = _grid_synthesis(n, M)
    P = fourier.analysis_matrix(n, M)
    D = fourier.d_theta(n)
    for a in (P, D):
        a.flags.writeable = False
    return M, S, P, D


@functools.lru_cache(maxsize=32)
def _grid_synthesis(n: int, n_points: int) -> np.ndarray:
    """The read-only synthesis matrix (n_points, 2n+1) of ``n`` harmonics on :func:`analysis.fourier.grid`."""
    S = fourier.synthesis_matrix(n, fourier.grid(n_points))
    S.flags.writeable = False
    return S


def _on_grid(coeffs: np.ndarray, n_points: int) -> np.ndarray:
    """``fourier.synthesize(coeffs, fourier.grid(n_points))`` of a coefficient vector: the same product with the
    grid's matrix cached (:func:`_grid_synthesis`)."""
    coeffs = np.asarray(coeffs, dtype=float)
    return coeffs @ _grid_synthesis(fourier.n_harmonics(coeffs), n_points).T


def _solve_at_throttle(comp, dist, k_t, *, model, n_steady, tol, max_iter, dynamic_head_reference):
    """Operating point at throttle constant ``k_t``: find phi_0 with ``p_s5(phi_0) = k_t phi_0^2 / 2``."""
    if not np.isfinite(k_t) or k_t <= 0:
        raise ValueError(f"throttle constant k_t must be positive; got {k_t!r}")
    from scipy.optimize import brentq

    cache = {}

    def mismatch(phi0):
        op = solve_steady_state(
            comp,
            dist,
            phi0,
            model=model,
            n_steady=n_steady,
            tol=tol,
            max_iter=max_iter,
            dynamic_head_reference=dynamic_head_reference,
            initial=cache.get("last"),
        )
        cache["last"] = op
        cache[phi0] = op
        return op.plenum_pressure - 0.5 * k_t * phi0**2

    grid_phi = np.linspace(0.9, 0.2, 36)
    prev = None
    for phi0 in grid_phi:  # from high flow (throttle line above characteristic) downwards
        try:
            val = mismatch(phi0)
        except SteadyStateError:
            continue
        if prev is not None and np.sign(val) != np.sign(prev[1]):
            root = brentq(mismatch, phi0, prev[0], xtol=1e-12)
            return solve_steady_state(
                comp,
                dist,
                root,
                model=model,
                n_steady=n_steady,
                tol=tol,
                max_iter=max_iter,
                dynamic_head_reference=dynamic_head_reference,
                initial=cache.get("last"),
            )
        prev = (phi0, val)
    raise SteadyStateError(f"no operating point found for throttle constant k_t = {k_t:g} in 0.2 <= phi_0 <= 0.9")
