"""§5.4.1 (b): the closed loop with the vane deflections limited (±15°, and 20 % less).

A linear loop with saturating actuators is stable for small perturbations whatever the limit (the limit is not
reached), so the limit moves the stall point only for perturbations of finite size. Here: the exact sampled-data
loop with the servos and the saturation on each of the n_a vanes (vane space, not harmonics: a clipped pattern
has content outside harmonics 0..H), the plant started in its least-stable mode with a given peak flow
perturbation ``A0`` at the compressor face; the *saturated stall point* is the highest mean flow at which the
loop does not return from ``A0`` within the simulated time (bisection between the linear closed-loop stall point
and the open-loop one). Constant-gain controllers.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from analysis import fourier
from analysis.control.controllers import Controller, actuator_synthesis
from analysis.control.loop import LoopStructure
from analysis.model import memo
from analysis.model.linear import LinearModel
from analysis.rigdata.description import vane_coefficient_matrix

__all__ = ["saturated_returns", "saturated_stall_point"]

_CHUNK = 50  # samples simulated between the checks of the peak face flow perturbation


@memo.memoise("sample")  # inside a fat job once per plant object and loop: a bisection's first points repeat plants
def _vane_space(lin: LinearModel, st: LoopStructure):
    """Continuous part with one servo per vane: state [z, servo (2 n_a), filters], input the vane commands."""
    na = len(st.layout.actuator_angles_deg)
    Mv = vane_coefficient_matrix(st.layout.actuator_angles_deg, st.N, st.layout.actuator_sector_deg)
    w, zeta = st.settings.servo_omega_n, st.settings.servo_damping
    As = np.kron(np.eye(na), np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]]))
    Bs = np.kron(np.eye(na), np.array([[0.0], [w * w]]))
    Cs = np.kron(np.eye(na), np.array([[1.0, 0.0]]))
    Cy, Dy = st.plant_io(lin)
    n, mc, nf = lin.n_states, st.mc, st.nf
    N = n + 2 * na + nf * mc
    ip, is_, if_ = slice(0, n), slice(n, n + 2 * na), slice(n + 2 * na, N)
    Ac, Bc, Cm = np.zeros((N, N)), np.zeros((N, na)), np.zeros((mc, N))
    act = Mv @ Cs
    Ac[ip, ip] = lin.A
    Ac[ip, is_] = lin.Bz @ act
    Ac[is_, is_] = As
    Bc[is_] = Bs
    Ac[if_, ip] = np.kron(st.measure @ Cy, st.Bf)
    Ac[if_, is_] = np.kron(st.measure @ Dy @ act, st.Bf)
    Ac[if_, if_] = np.kron(np.eye(mc), st.Af)
    Cm[:, if_] = np.kron(np.eye(mc), st.Cf)
    T = st.settings.sample_period
    M = np.zeros((N + na, N + na))
    M[:N, :N], M[:N, N:] = Ac * T, Bc * T
    E = scipy.linalg.expm(M)
    return E[:N, :N], E[:N, N:], Cm, n


def saturated_returns(
    lin: LinearModel,
    st: LoopStructure,
    controller: Controller,
    limit_rad: float,
    amplitude: float,
    n_samples: int = 600,
) -> bool:
    """True if the saturated loop returns from the plant's least-stable mode with peak face perturbation
    ``amplitude``: at the end its peak face flow perturbation is below half the start or below twice that of the
    same loop without the limit while that one decays (a slowly decaying linear loop near its own stall point
    counts as returning),
    and it never exceeds 1.

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    st : LoopStructure
        The loop (layout, servos, filters, sample period; one sample of computation delay is simulated).
    controller : Controller
        Constant-gain controller on harmonics 0..H.
    limit_rad : float
        Deflection limit of each vane (rad); the commands are clipped to ``[-limit_rad, limit_rad]``.
    amplitude : float
        Initial peak face flow perturbation (flow coefficient), in the least-stable mode's shape.
    n_samples : int
        Number of sample periods simulated.

    Returns
    -------
    bool
        The saturated loop returns.
    """
    Phi, Gam, Cm, n = _vane_space(lin, st)
    K = actuator_synthesis(st.layout.actuator_angles_deg, st.H) @ controller.real() @ Cm  # vane commands
    m = fourier.n_coefficients(lin.n_harmonics)
    S = fourier.synthesis_matrix(lin.n_harmonics, fourier.grid(4 * lin.n_harmonics + 4))
    v = lin.least_stable().eigenvector
    f = S @ v[:m]
    v = (v * np.conj(f[np.argmax(np.abs(f))])).real
    nx = Phi.shape[0]
    # one sample of both loops: w = [x; c] (c = the command applied now) -> [Phi x + Gam c; K x], the saturated
    # loop's new command clipped (column 0), the same loop without the limit beside it (column 1)
    M = np.block([[Phi, Gam], [K, np.zeros((K.shape[0], Gam.shape[1]))]])
    w = np.zeros((M.shape[0], 2))
    w[:n] = (amplitude * v / np.abs(S @ v[:m]).max())[:, None]
    face = np.empty((m, _CHUNK))  # the saturated loop's face flow coefficients over a chunk of samples
    for start in range(0, int(n_samples), _CHUNK):
        k = min(_CHUNK, int(n_samples) - start)
        for j in range(k):
            w = M @ w
            cmd = w[nx:, 0]
            np.minimum(np.maximum(cmd, -limit_rad, out=cmd), limit_rad, out=cmd)  # = np.clip, fewer calls
            face[:, j] = w[:m, 0]
        peak = np.abs(S @ face[:, :k]).max(axis=0)
        if not np.all(np.isfinite(peak) & (peak <= 1.0)):
            return False
    end, lin_end = np.abs(S @ w[:m]).max(axis=0)
    return bool(end < 0.5 * amplitude or (end < 2.0 * lin_end and lin_end < amplitude))


def saturated_stall_point(
    solver,
    st: LoopStructure,
    controller: Controller,
    limit_rad: float,
    amplitude: float,
    low: float,
    high: float,
    *,
    n_samples: int = 600,
    xtol: float = 2e-4,
) -> float:
    """Highest mean flow in ``[low, high]`` at which the saturated loop does not return from ``amplitude``.

    ``solver``: a warm-starting :class:`analysis.model.stall.OperatingPointSolver`. ``low`` should be the linear
    closed-loop stall point (unstable below), ``high`` the open-loop one (stable above without control).
    Returns ``low`` if the loop returns everywhere in the range.

    Parameters
    ----------
    solver : OperatingPointSolver
        Gives the plant at a mean flow (``solver.linear(phi)``).
    st : LoopStructure
        The loop.
    controller : Controller
        Constant-gain controller.
    limit_rad : float
        Vane deflection limit (rad).
    amplitude : float
        Initial peak face flow perturbation (flow coefficient).
    low, high : float
        The mean-flow range searched (flow coefficient).
    n_samples : int
        Sample periods simulated per trial (:func:`saturated_returns`).
    xtol : float
        Width of the final bisection bracket (flow coefficient).

    Returns
    -------
    float
        The saturated stall point (flow coefficient): ``low`` if the loop returns just above ``low``, ``high``
        if it does not return just below ``high``, else the midpoint of the final bracket.
    """

    def ok(phi):
        return saturated_returns(solver.linear(phi), st, controller, limit_rad, amplitude, n_samples)

    a, b = float(low) + 1e-4, float(high)
    if ok(a):
        return float(low)
    if not ok(b - 1e-4):
        return float(high)
    while b - a > xtol:  # a: does not return, b: returns
        mid = 0.5 * (a + b)
        if ok(mid):
            b = mid
        else:
            a = mid
    return 0.5 * (a + b)
