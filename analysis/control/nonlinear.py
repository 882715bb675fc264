"""§5.4.1 (a): the critical initial amplitude of the homogeneous model with the second-order term of psi (Eq. 5.10).

The XHG model at an operating point, homogeneous (no AGV forcing, no noise), with the pressure rise across the
compressor expanded to second order::

    delta(p_s4 - p_t3) = [d psi_i/d phi - mu_r d/dtheta] dphi + 1/2 d^2 psi_i/d phi^2 (phi_s(theta)) dphi^2 - mu_c dphi'

i.e. ``x' = A x + e_phi A_phidot^-1 q(dphi)`` with ``q`` the Fourier coefficients of ``1/2 psi_i''(phi_s) dphi^2``
(pseudo-spectral, alias-free grid). As Eq. 5.10 writes it, the curvature is that of the total-to-static ``psi``
(default ``characteristic="psi"``); the loss states stay linear. The alternative ``"psi_i"`` (the
characteristic of the XHG momentum row, Table 3.1 with errata 4) has a curvature of the opposite sign and gives
a much larger critical amplitude (about 0.17 peak at 0.8 dynamic heads, phi_stall + 1 %).

The initial state is the least-stable mode's eigenvector (real part at the phase that makes the largest flow
perturbation real), scaled so that ``max_theta |dphi(theta, 0)|`` at the compressor face is the amplitude; the
critical amplitude is the smallest one from which the state does not return (bisection).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import LSODA

from analysis import fourier
from analysis.model.linear import LinearModel

__all__ = ["QuadraticModel", "critical_amplitude", "CriticalAmplitude", "lsoda_steps"]

_CHUNK = 64  # solver steps between the checks of the peak flow perturbation


class QuadraticModel:
    """``x' = A x + B_q q(dphi)`` for the XHG (or basic) linear model of ``lin`` plus the quadratic term."""

    def __init__(self, lin: LinearModel, characteristic: str = "psi"):
        if characteristic not in ("psi_i", "psi"):
            raise ValueError(f"characteristic must be 'psi_i' or 'psi'; got {characteristic!r}")
        self.lin = lin
        N = lin.n_harmonics
        self.m = fourier.n_coefficients(N)
        M = fourier._fft_size(3 * N + 2)
        th = fourier.grid(M)
        self.S = fourier.synthesis_matrix(N, th)  # (M, m)
        self.P = fourier.analysis_matrix(N, M)  # (m, M)
        comp, steady = lin.steady.compressor, lin.steady
        phi_s = steady.flow_at(th)
        coeffs = comp.psi_i_coeffs if (lin.model == "xhg" and characteristic == "psi_i") else comp.psi_coeffs
        curv = np.polyval(np.polyder(coeffs, 2), phi_s)
        self.half_curv = 0.5 * curv
        # A[:m, :m] = Ainv (F(dpsi) - mu_r D): recover Ainv from the plenum column (A[:m, p] = -Ainv e0) is not
        # enough; use G[:m, :m] = Ainv (process-noise input on dp_t1)
        self.Ainv = lin.G[: self.m, : self.m]
        self.A = lin.A
        # the quadratic term's map from dphi^2 on the grid to x' (m, M): Ainv P diag(psi''/2), formed once so that
        # a right-hand side is two products (the same map as Ainv @ (P @ (half_curv * dphi^2)), to round-off)
        self.quadratic = np.ascontiguousarray(self.Ainv @ (self.P * self.half_curv))

    def rhs(self, t, x):
        """Right-hand side ``x' = A x + B_q q(dphi)`` (for :class:`scipy.integrate.LSODA`), the quadratic term as
        one product ``Ainv P diag(psi''/2) dphi^2`` (:attr:`quadratic`, formed once).

        Parameters
        ----------
        t : float
            Time (rotor time units; the model is autonomous, unused).
        x : ndarray, shape (n_states,)
            State of the linear model; its first m = 2N+1 entries are the face flow coefficients of dphi.

        Returns
        -------
        ndarray, shape (n_states,)
            The time derivative (per rotor time unit).
        """
        dphi = self.S @ x[: self.m]
        out = self.A @ x
        out[: self.m] += self.quadratic @ (dphi * dphi)
        return out

    def jacobian(self, t, x):
        """Jacobian ``d x' / d x`` of :meth:`rhs`: ``A`` plus ``Ainv P diag(psi'' dphi) S`` on the face flow
        coefficients (for LSODA: its stiff steps then need no finite-difference Jacobian, n_states + 1 right-hand
        sides each).

        Parameters
        ----------
        t : float
            Time (rotor time units; unused, the model is autonomous).
        x : ndarray, shape (n_states,)
            State of the linear model.

        Returns
        -------
        ndarray, shape (n_states, n_states)
            ``J[i, j] = d x'_i / d x_j`` (per rotor time unit).
        """
        dphi = self.S @ x[: self.m]
        J = self.A.copy()
        J[: self.m, : self.m] += (self.quadratic * (2.0 * dphi)) @ self.S
        return J

    def initial_state(self, amplitude: float, mode=None) -> np.ndarray:
        """The least-stable mode's shape, largest compressor-face flow perturbation = ``amplitude``.

        Parameters
        ----------
        amplitude : float
            Peak ``max_theta |dphi(theta, 0)|`` at the compressor face (flow coefficient).
        mode : Mode or None
            The mode whose eigenvector is the shape; None = the linear model's least-stable one.

        Returns
        -------
        ndarray, shape (n_states,)
            Real initial state: the eigenvector at the phase that makes the largest flow perturbation real.
        """
        mode = self.lin.least_stable() if mode is None else mode
        v = mode.eigenvector
        f = self.S @ v[: self.m]
        j = int(np.argmax(np.abs(f)))
        v = v * np.conj(f[j]) / abs(f[j])
        x = v.real
        return amplitude * x / np.abs(self.S @ x[: self.m]).max()

    def returns(self, amplitude: float, t_end: float = 300.0, blowup: float = 0.5) -> bool:
        """True if the state from ``amplitude`` decays (peak flow perturbation below 5 % of the start by
        ``t_end``) without the flow perturbation ever exceeding ``blowup``.

        Parameters
        ----------
        amplitude : float
            Initial peak face flow perturbation (flow coefficient, :meth:`initial_state`).
        t_end : float
            Simulated time (rotor time units).
        blowup : float
            Peak flow perturbation (flow coefficient) at which the integration stops: no return.

        Returns
        -------
        bool
            The state returns.
        """
        # the steps of solve_ivp(method="LSODA", jac=self.jacobian) with a terminal event at the blow-up, without
        # its event and output machinery: the same solver, the same steps; the peak of every step's state is
        # checked, per chunk of steps in one product. With the analytic Jacobian the stiff steps cost one
        # right-hand side less than n_states + 1 (finite differences): the steps move within the tolerances,
        # the return decisions of the ci and thesis bisections are the same
        face = np.empty((self.m, _CHUNK))  # the face flow coefficients of the chunk's steps
        k, y = 0, None
        x0 = self.initial_state(amplitude)
        for y in lsoda_steps(self.rhs, x0, float(t_end), rtol=1e-6, atol=1e-9, jac=self.jacobian):
            if y is None:  # the step failed
                return False
            face[:, k] = y[: self.m]
            k += 1
            if k == _CHUNK:
                if np.abs(self.S @ face[:, :k]).max() >= blowup:
                    return False
                k = 0
        if k and np.abs(self.S @ face[:, :k]).max() >= blowup:
            return False
        return self.peak(y) < 0.05 * amplitude

    def peak(self, x: np.ndarray) -> float:
        """Peak compressor-face flow perturbation ``max_theta |dphi(theta)|`` of a state.

        Parameters
        ----------
        x : ndarray, shape (n_states,)
            State of the linear model (its first m = 2N+1 entries: the face flow coefficients).

        Returns
        -------
        float
            The peak on the pseudo-spectral grid (flow coefficient).
        """
        return np.abs(self.S @ x[: self.m]).max()


def lsoda_steps(fun, y0: np.ndarray, t_end: float, *, rtol: float, atol: float, jac=None):
    """The state after each step of :class:`scipy.integrate.LSODA` from ``t = 0`` to ``t_end``: the steps of
    ``LSODA(fun, 0, y0, t_end, rtol=rtol, atol=atol).step()``, the same solver calls without the per-step
    bookkeeping of :class:`scipy.integrate.OdeSolver` (its status, the copy of the state and the wrapper of ``fun``
    that counts its calls: ~20 % of a trial of :meth:`QuadraticModel.returns`).

    The solver is set up by :class:`~scipy.integrate.LSODA` itself (tolerances, work arrays, ``t_end`` as the
    critical time); each step is the call its ``_step_impl`` makes (ODEPACK's ``itask = 5``: one step, never past
    ``t_end``), with ``fun`` itself as the right-hand side (the wrapper's ``np.asarray(fun(t, y), float)`` returns
    ``fun``'s float array as it is).

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> ndarray`` (float64, shape (n,)): the right-hand side.
    y0 : ndarray, shape (n,)
        Initial state (float).
    t_end : float
        End of the integration (> 0, the time unit of ``fun``).
    rtol, atol : float
        Relative and absolute tolerances of the solver.
    jac : callable or None
        ``jac(t, y) -> ndarray`` (n, n), ``d fun_i / d y_j``: LSODA's full user Jacobian (``jt = 1``); None = its
        finite differences (``jt = 2``).

    Yields
    ------
    ndarray or None
        The state after each step, shape (n,) (the solver's array: read it before the next step); None once if a
        step fails (the iteration then ends).
    """
    solver = LSODA(fun, 0.0, y0, t_end, rtol=rtol, atol=atol, jac=jac)
    ode = solver._lsoda_solver
    integrator = ode._integrator
    integrator.call_args[2] = 5  # itask: one step, not past the critical time t_end (as LSODA._step_impl)
    y, t = ode._y, ode.t
    jac = _no_jacobian if jac is None else jac
    while t < t_end:
        y, t = integrator.run(fun, jac, y, t, t_end, (), ())
        if not integrator.success:
            yield None
            return
        yield y


def _no_jacobian():
    """The Jacobian callback LSODA is given without a Jacobian (``jt = 2``: finite differences; never called)."""


@dataclass
class CriticalAmplitude:
    """Result of :func:`critical_amplitude`: amplitude (peak |dphi(theta)| at the face), the first harmonic's
    magnitude ``|c1 + i s1|`` of that initial state, the bisection bracket, the operating point."""

    amplitude: float
    first_harmonic: float
    bracket: tuple
    mean_flow: float
    eigenvalue: complex
    method: str


def critical_amplitude(
    lin: LinearModel,
    lo: float = 1e-3,
    hi: float = 0.3,
    rtol: float = 0.02,
    t_end: float = 300.0,
    characteristic: str = "psi",
) -> CriticalAmplitude:
    """Smallest initial amplitude (least-stable mode shape) from which the quadratic model does not return.

    Parameters
    ----------
    lin : LinearModel
        The plant at a linearly stable operating point (above the stall point).
    lo, hi : float
        Bisection bracket of the amplitude (peak face flow perturbation, flow coefficient): the state must
        return from ``lo`` and not from ``hi``.
    rtol : float
        Relative width of the final bracket (dimensionless; geometric bisection).
    t_end : float
        Simulated time of each trial (rotor time units).
    characteristic : {"psi", "psi_i"}
        Whose curvature the quadratic term takes (Eq. 5.10: ``psi``).

    Returns
    -------
    CriticalAmplitude
        The geometric mean of the final bracket, its first harmonic, the bracket, the operating point's mean
        flow and least-stable eigenvalue (rotor frequencies), and a description of the method.

    Raises
    ------
    ValueError
        If the linear model is unstable (no return at any amplitude) or the state returns from ``hi``.
    """
    qm = QuadraticModel(lin, characteristic)
    mode = lin.least_stable()
    if mode.growth_rate >= 0:
        raise ValueError(
            f"the operating point phi = {lin.steady.mean_flow:.4f} is linearly unstable "
            f"(growth {mode.growth_rate:.3g}); choose a flow above the stall point"
        )
    if not qm.returns(lo, t_end):
        raise ValueError(f"no return even from amplitude {lo}: lower the search's low end")
    if qm.returns(hi, t_end):
        raise ValueError(f"the state returns from amplitude {hi}: raise the search's high end")
    a, b = lo, hi
    while b / a - 1 > rtol:
        mid = np.sqrt(a * b)
        if qm.returns(mid, t_end):
            a = mid
        else:
            b = mid
    method = (
        f"homogeneous {lin.model} model + 1/2 {characteristic}''(phi_s) dphi^2 (Eq. 5.10), initial state = least-stable mode, "
        f"amplitude = max |dphi(theta, 0)| at the face, LSODA to tau = {t_end:g}, bisection to {rtol:.0%}"
    )
    amp = float(np.sqrt(a * b))
    x = qm.initial_state(amp)
    h1 = float(np.hypot(x[1], x[2]))  # |c1 + i s1| of the initial face flow
    return CriticalAmplitude(
        amp, h1, (float(a), float(b)), float(lin.steady.mean_flow), complex(mode.eigenvalue), method
    )
