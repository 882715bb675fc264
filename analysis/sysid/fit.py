"""Fitting common-denominator rational models to frequency-response data (thesis App. D).

The fit proceeds as the thesis describes (App. D.1-D.3):

1. **Levy's linearised start** (Eq. D.2): minimise ``sum |w (b - a g)|^2`` with ``a_0 = 1``.
2. **Sanathanan-Koerner iteration** (Eqs. D.3-D.4): re-weight by ``1/|a_{k-1}(s)|`` and solve again.
   Frequencies are scaled to ``|omega| <= 1`` and the polynomials are expressed in a basis chosen by
   ``basis``: ``"orthonormal"`` (default) builds, at every iteration, the polynomials that are orthonormal
   for the *current* SK weights (weighted Arnoldi / Stieltjes process on the data points - the vector
   orthogonal polynomials that re-orthonormalise the Chebyshev basis of App. D.2 against the changing
   weights), ``"chebyshev"`` uses fixed Chebyshev polynomials ``T_j(omega/omega_max)`` and ``"monomial"``
   the standard powers of Fig. D.1 (both kept for comparison; their condition numbers are reported).
   The numerator blocks are eliminated by orthogonal projection and the common denominator (Eq. D.9)
   is the smallest right singular vector of the stacked MIMO system, so no normalisation of ``a`` is
   imposed. Poles are the eigenvalues of the comrade (confederate) matrix of the basis, never the roots of
   an expanded polynomial.
3. The residues for the current poles follow from linear least squares in the partial-fraction basis.
4. **Nonlinear least-squares refinement** of the true criterion (Eq. D.1/D.5, or the log criterion of
   Eq. D.6) over poles, residues and feedthrough, started from the best SK iterate
   (``scipy.optimize.least_squares``, analytic Jacobian), because SK does not converge to the least-squares
   optimum (Whitfield 1987).
5. Optional stability enforcement (poles reflected into the left half plane, residues refitted); every
   change is reported.

Complex-harmonic transfer functions (thesis Eq. 3.75/C.4) have no conjugate symmetry; by default the
fitter uses complex coefficients and accepts negative frequencies. ``real=True`` fits an ordinary real
system (conjugate-symmetric poles and residues, data mirrored to negative frequencies if only
non-negative ones are given).

Noise convention: ``std`` is the standard deviation of the complex estimate, ``E|g_meas - g|^2 = std^2``
(each quadrature then has ``std/sqrt(2)``), so ``chi2 = sum 2 |g_hat - g|^2 / std^2`` has
``2 * n_points - n_parameters`` degrees of freedom.
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg
import scipy.optimize
from numpy.polynomial import chebyshev as npcheb

from analysis.sysid import _validate as V
from analysis.sysid.model import RationalModel

log = logging.getLogger(__name__)

BASES = ("orthonormal", "chebyshev", "monomial")
CRITERIA = ("linear", "log")


class FitWarning(UserWarning):
    """A fit step did not do what was asked (non-convergence, ill-conditioning, poor residual)."""


@dataclass
class FitResult:
    """Outcome of :func:`fit_frd`.

    Attributes
    ----------
    model : RationalModel
        Identified model (poles in rotor frequencies).
    order : int
        Number of poles.
    cost : float
        Final value of the criterion, ``sum |r|^2`` with the residual ``r`` of the chosen criterion and
        weights (for ``std`` given: ``r = sqrt(2) e / std``, so ``cost`` is chi^2).
    chi2, dof, chi2_per_dof : float or None
        chi^2 of the linear criterion against ``std`` and its degrees of freedom (``None`` without ``std``).
    rms_relative : float
        ``sqrt(sum |e|^2 / sum |g|^2)`` of the unweighted error ``e = g_hat - g``.
    sk_iterations : int
        SK iterations performed (the Levy step not counted).
    sk_converged : bool
    sk_history : list of dict
        Per iteration: ``cost`` (true criterion with the SK poles), ``pole_change``, ``condition``
        (condition number of the stacked denominator matrix).
    refined : bool
        Whether the nonlinear refinement improved the SK result and was kept.
    nls_message : str
    pole_std : ndarray, shape (n,), complex or None
        One-sigma uncertainty of each pole (real and imaginary parts separately), from the Jacobian.
    stability_changes : list of (complex, complex)
        ``(old_pole, new_pole)`` for every pole moved by stability enforcement.
    messages : list of str
        Every warning issued during the fit, in order.
    """

    model: RationalModel
    order: int
    cost: float
    chi2: float | None
    dof: int
    chi2_per_dof: float | None
    rms_relative: float
    sk_iterations: int
    sk_converged: bool
    sk_history: list = field(default_factory=list)
    refined: bool = False
    nls_message: str = ""
    pole_std: np.ndarray | None = None
    stability_changes: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    basis: str = "orthonormal"
    criterion: str = "linear"

    def summary(self) -> dict:
        """JSON-friendly summary: poles, residues, zeros per channel and fit diagnostics."""
        m = self.model
        n_out, n_in = m.shape
        zeros = {f"{o},{i}": _c(m.zeros(o, i)) for o in range(n_out) for i in range(n_in)}
        return {
            "order": self.order,
            "poles": _c(m.poles),
            "pole_std": None if self.pole_std is None else _c(self.pole_std),
            "residues": _c(m.residues),
            "feedthrough": _c(m.feedthrough),
            "zeros": zeros,
            "cost": self.cost,
            "chi2": self.chi2,
            "dof": self.dof,
            "chi2_per_dof": self.chi2_per_dof,
            "rms_relative": self.rms_relative,
            "sk_iterations": self.sk_iterations,
            "sk_converged": self.sk_converged,
            "refined": self.refined,
            "nls_message": self.nls_message,
            "basis": self.basis,
            "criterion": self.criterion,
            "stability_changes": [[_c(a), _c(b)] for a, b in self.stability_changes],
            "messages": list(self.messages),
        }


def _c(a):
    a = np.asarray(a)
    return np.stack([a.real, a.imag], axis=-1).tolist()


# ====================================================================== polynomial bases
def arnoldi(z: np.ndarray, d: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted Arnoldi (Stieltjes) process on the nodes ``z``.

    Builds polynomials ``q_0..q_degree`` orthonormal for the discrete inner product
    ``<p, q> = sum_k d_k^2 p(z_k) conj(q(z_k))``.

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Nodes (scaled Laplace variable on the data).
    d : ndarray, shape (N,), positive
        Weights.
    degree : int

    Returns
    -------
    Q : ndarray, shape (N, degree + 1)
        Weighted values ``d_k q_j(z_k)``; orthonormal columns.
    H : ndarray, shape (degree + 1, degree)
        Hessenberg recurrence ``z q_j = sum_i H[i, j] q_i``.
    """
    N = z.size
    Qr = np.empty((degree + 1, N), complex)  # rows = basis vectors (contiguous)
    Qc = np.empty((degree + 1, N), complex)  # their conjugates
    H = np.zeros((degree + 1, degree), complex)
    Qr[0] = d / np.linalg.norm(d)
    Qc[0] = Qr[0].conj()
    for j in range(degree):
        v = z * Qr[j]
        for _ in range(2):  # classical Gram-Schmidt twice is enough
            h = Qc[: j + 1] @ v
            v -= h @ Qr[: j + 1]
            H[: j + 1, j] += h
        nv = np.sqrt(np.real(np.vdot(v, v)))
        H[j + 1, j] = nv
        Qr[j + 1] = v / nv
        Qc[j + 1] = Qr[j + 1].conj()
    Q = Qr.T
    return Q, H


def comrade_roots(H: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Roots of ``p = sum_j c_j q_j`` for polynomials ``q_j`` with Arnoldi recurrence ``H``.

    ``z [q_0..q_{n-1}] = [q_0..q_{n-1}] H_n + h_{n,n-1} q_n e_n^T`` and ``q_n = -(1/c_n) sum c_j q_j`` at a
    root, so the roots are the eigenvalues of ``H_n - (h_{n,n-1}/c_n) c_{0:n} e_n^T``.
    """
    n = H.shape[1]
    M = H[:n, :n].copy()
    M[:, n - 1] -= (H[n, n - 1] / c[n]) * c[:n]
    return np.linalg.eigvals(M)


def basis_values(z: np.ndarray, degree: int, basis: str) -> np.ndarray:
    """Unweighted values of the fixed bases, shape (N, degree + 1): ``z^j`` or ``T_j(z / i)``."""
    if basis == "monomial":
        return np.vander(z, degree + 1, increasing=True)
    x = z / 1j
    return npcheb.chebvander(x, degree)


def _fixed_roots(c: np.ndarray, basis: str) -> np.ndarray:
    c = np.trim_zeros(c, "b")
    if basis == "monomial":
        return np.roots(c[::-1])
    return 1j * npcheb.chebroots(c)


# ====================================================================== linear pieces
def _residues_ls(z, G, W, poles, proper):
    """Residues (n, m) and feedthrough (m,) for fixed poles, weighted linear LS per channel."""
    N, m = G.shape
    C = 1.0 / (z[:, None] - poles[None, :])
    if proper:
        C = np.hstack([C, np.ones((N, 1))])
    R = np.zeros((poles.size, m), complex)
    D = np.zeros(m, complex)
    for c in range(m):
        A = W[:, c, None] * C
        sc = np.linalg.norm(A, axis=0)
        sc[sc == 0] = 1.0
        x = scipy.linalg.lstsq(A / sc, W[:, c] * G[:, c], lapack_driver="gelsy", check_finite=False)[0] / sc
        R[:, c] = x[: poles.size]
        if proper:
            D[c] = x[-1]
    return R, D


def _model_values(z, poles, R, D):
    return (1.0 / (z[:, None] - poles[None, :])) @ R + D[None, :]


def _sk(z, G, W, order, n_num, basis, max_iter, tol, proper, criterion_cost, initial_poles=None, roundoff=0.0):
    """SK iteration; returns best poles, history, converged flag, iterations.

    Stops when the relative pole change is below ``tol`` or the true cost is below ``roundoff``.
    """
    N, m = G.shape
    a_vals = np.ones(N, complex)
    if initial_poles is not None:
        a_vals = np.prod(z[:, None] - np.asarray(initial_poles)[None, :], axis=1)
        a_vals /= np.sqrt(np.mean(np.abs(a_vals) ** 2))
    history = []
    best = (np.inf, None)
    prev_poles = None
    converged = False
    it = 0
    rho_full = np.sqrt(np.sum(np.abs(W * G) ** 2, axis=1))
    rho_full = np.maximum(rho_full, 1e-300 + 1e-14 * rho_full.max())
    for it in range(max_iter + 1):  # it = 0 is Levy's step (a_0 = 1), Eq. D.2
        d = 1.0 / np.maximum(np.abs(a_vals), 1e-300)
        blocks = []
        if basis == "orthonormal":
            Qa, Ha = arnoldi(z, d * rho_full, order)
        else:
            Pa = basis_values(z, order, basis)
            Qa = (d * rho_full)[:, None] * Pa
        for c in range(m):
            wc = d * W[:, c]
            if basis == "orthonormal":
                Qb = arnoldi(z, wc, n_num)[0]
            else:
                Qb = np.linalg.qr(wc[:, None] * basis_values(z, n_num, basis))[0]
            Ac = (W[:, c] * G[:, c] / rho_full)[:, None] * Qa
            blocks.append(Ac - Qb @ (Qb.conj().T @ Ac))
        M = np.vstack(blocks)
        _, S, Vh = np.linalg.svd(M, full_matrices=False)
        cvec = Vh[-1].conj()
        cond = float(S[0] / max(S[-2], 1e-300))  # excluding the (near-)null direction that is the solution
        if basis == "orthonormal":
            poles = comrade_roots(Ha, cvec)
            a_vals = (Qa @ cvec) / (d * rho_full)
        else:
            poles = _fixed_roots(cvec, basis)
            a_vals = Pa @ cvec
        a_vals = a_vals / np.sqrt(np.mean(np.abs(a_vals) ** 2))
        if poles.size != order or not np.all(np.isfinite(poles)):
            history.append({"cost": np.inf, "pole_change": np.nan, "condition": cond})
            continue
        R, D = _residues_ls(z, G, W, poles, proper)
        cost = criterion_cost(poles, R, D)
        change = np.nan
        if prev_poles is not None:
            dist = np.abs(poles[:, None] - prev_poles[None, :]).min(axis=1)
            change = float(np.max(dist / np.maximum(np.abs(poles), 1e-300)))
        history.append({"cost": float(cost), "pole_change": change, "condition": cond})
        log.debug("SK iteration %d: cost %.3e, pole change %.2e, cond %.2e", it, cost, change, cond)
        if cost < best[0]:
            best = (cost, poles)
        prev_poles = poles
        if it > 0 and np.isfinite(change) and change < tol:
            converged = True
            break
        if cost <= roundoff:  # residual at round-off: SK has nothing left to improve
            converged = True
            break
    return best[1], history, converged, it


# ====================================================================== NLS refinement
class _Param:
    """Map between real parameter vector theta and (poles, residues, feedthrough).

    The full real vector is ``v = [Re p, Im p, Re R, Im R, Re D, Im D]``; ``v = M theta`` with ``M`` the
    identity for complex models and the conjugate-pair structure for real ones.
    """

    def __init__(self, poles, m, proper, real):
        n = poles.size
        self.n, self.m, self.proper, self.real = n, m, proper, real
        self.nv = 2 * n + 2 * n * m + 2 * m
        if not real:
            self.M = None
            self.nt = self.nv if proper else self.nv - 2 * m
            if not proper:
                self.M = np.eye(self.nv)[:, : 2 * n + 2 * n * m]
            return
        # pair poles: (j, k) conjugates, or singletons (real poles)
        groups = _pair_conjugates(poles)
        cols = []
        nv = self.nv

        def ip(j):  # indices in v
            return j, n + j

        def ir(j, c):
            return 2 * n + j * m + c, 2 * n + n * m + j * m + c

        for g in groups:
            if len(g) == 1:
                j = g[0]
                col = np.zeros(nv); col[ip(j)[0]] = 1; cols.append(col)
                for c in range(m):
                    col = np.zeros(nv); col[ir(j, c)[0]] = 1; cols.append(col)
            else:
                j, k = g
                col = np.zeros(nv); col[ip(j)[0]] = 1; col[ip(k)[0]] = 1; cols.append(col)
                col = np.zeros(nv); col[ip(j)[1]] = 1; col[ip(k)[1]] = -1; cols.append(col)
                for c in range(m):
                    col = np.zeros(nv); col[ir(j, c)[0]] = 1; col[ir(k, c)[0]] = 1; cols.append(col)
                    col = np.zeros(nv); col[ir(j, c)[1]] = 1; col[ir(k, c)[1]] = -1; cols.append(col)
        if proper:
            for c in range(m):
                col = np.zeros(nv); col[2 * n + 2 * n * m + c] = 1; cols.append(col)
        self.M = np.array(cols).T
        self.nt = self.M.shape[1]
        self.groups = groups

    def v_from(self, poles, R, D):
        return np.concatenate([poles.real, poles.imag, R.real.ravel(), R.imag.ravel(), D.real, D.imag])

    def theta_from(self, poles, R, D):
        v = self.v_from(poles, R, D)
        if self.M is None:
            return v
        return np.linalg.lstsq(self.M, v, rcond=None)[0]

    def unpack(self, theta):
        v = theta if self.M is None else self.M @ theta
        n, m = self.n, self.m
        p = v[:n] + 1j * v[n : 2 * n]
        o = 2 * n
        R = (v[o : o + n * m] + 1j * v[o + n * m : o + 2 * n * m]).reshape(n, m)
        o += 2 * n * m
        D = v[o : o + m] + 1j * v[o + m : o + 2 * m]
        return p, R, D


def _pair_conjugates(poles, rtol=1e-3):
    """Group poles into conjugate pairs (j, k) and real singletons (j,)."""
    n = poles.size
    used = np.zeros(n, bool)
    groups = []
    scale = np.maximum(np.abs(poles), 1e-300)
    order = np.argsort(-np.abs(poles.imag) / scale)
    for j in order:
        if used[j]:
            continue
        used[j] = True
        if abs(poles[j].imag) <= 1e-9 * scale[j]:
            groups.append((j,))
            continue
        cand = np.abs(poles - np.conj(poles[j])) / scale[j]
        cand[used] = np.inf
        k = int(np.argmin(cand)) if n > 1 else j
        if n > 1 and cand[k] < rtol and poles[k].imag * poles[j].imag < 0:
            used[k] = True
            groups.append((j, k))
        else:
            groups.append((j,))
    return groups


def _symmetrize(poles, groups):
    p = poles.copy()
    for g in groups:
        if len(g) == 1:
            p[g[0]] = p[g[0]].real
        else:
            j, k = g
            mid = 0.5 * (p[j] + np.conj(p[k]))
            p[j], p[k] = mid, np.conj(mid)
    return p


def _residual_and_jac(z, G, W, par: _Param, theta, criterion, want_jac=True):
    p, R, D = par.unpack(theta)
    N, m = G.shape
    n = p.size
    Cz = 1.0 / (z[:, None] - p[None, :])  # (N, n)
    H = Cz @ R + D[None, :]  # (N, m)
    if criterion == "linear":
        e = W * (H - G)
        scale = W
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            e = W * np.log(H / G)
            scale = W / H
    e = np.where(np.isfinite(e), e, 1e150)
    r = np.concatenate([e.real.ravel(), e.imag.ravel()])
    if not want_jac:
        return r, None
    # complex derivatives, rows ordered (k, c)
    Jp = (Cz**2)[:, None, :] * R.T[None, :, :] * scale[:, :, None]  # (N, m, n)
    JR = np.zeros((N, m, n, m), complex)
    for c in range(m):
        JR[:, c, :, c] = Cz * scale[:, c, None]
    JR = JR.reshape(N, m, n * m)
    JD = np.zeros((N, m, m), complex)
    for c in range(m):
        JD[:, c, c] = scale[:, c]
    Jc = np.concatenate([Jp, 1j * Jp, JR, 1j * JR, JD, 1j * JD], axis=2).reshape(N * m, -1)
    Jv = np.vstack([Jc.real, Jc.imag])
    J = Jv if par.M is None else Jv @ par.M
    return r, J


def _starting_poles(x, order, real):
    """Lightly damped poles log-spaced over the band of the scaled frequencies ``x`` (|x| <= 1)."""
    ax = np.abs(x[x != 0])
    lo, hi = ax.min(), ax.max()
    if real:
        k = order // 2
        wk = np.geomspace(lo, hi, max(k, 1))[:k]
        q = np.concatenate([-wk / 100 + 1j * wk, -wk / 100 - 1j * wk])
        if order % 2:
            q = np.append(q, -np.sqrt(lo * hi))
        return q
    wk = np.geomspace(lo, hi, order)
    sign = np.where(np.arange(order) % 2 == 0, 1.0, -1.0)
    if not np.any(x < 0):
        sign[:] = 1.0
    elif not np.any(x > 0):
        sign[:] = -1.0
    return -wk / 100 + 1j * sign * wk


def levenberg_marquardt(fun_jac, theta0, *, max_iter: int = 200, rtol: float = 1e-14, cost_floor: float = 0.0):
    """Levenberg-Marquardt minimisation of ``|r(theta)|^2`` with Jacobian scaling (Marquardt's D = column norms).

    Parameters
    ----------
    fun_jac : callable
        ``fun_jac(theta, want_jac=True) -> (r, J)`` with ``r`` shape (n_res,), ``J`` shape (n_res, n_par).
    theta0 : ndarray, shape (n_par,)
    max_iter, rtol : int, float
        Iteration limit; stop when the relative cost decrease or the scaled step is below ``rtol``.
    cost_floor : float
        Stop once the cost is at or below this value (round-off level of the data).

    Returns
    -------
    theta, cost, ok, message
        ``ok`` is False only if the iteration limit was reached or no step could lower the cost at all.
    """
    theta = np.asarray(theta0, float).copy()
    r, J = fun_jac(theta)
    cost = float(r @ r)
    lam = 1e-6
    msg = "iteration limit reached"
    improved_once = False
    for _ in range(max_iter):
        Dn = np.linalg.norm(J, axis=0)
        Dn[Dn == 0] = 1.0
        Js = J / Dn
        # one QR of the scaled Jacobian per iteration; each damping value then costs a small solve
        Qj, Rj = scipy.linalg.qr(Js, mode="economic", check_finite=False)
        qtr = Qj.T @ r
        accepted = False
        while lam < 1e12:
            A = np.vstack([Rj, np.sqrt(lam) * np.eye(theta.size)])
            b = np.concatenate([-qtr, np.zeros(theta.size)])
            step = scipy.linalg.lstsq(A, b, lapack_driver="gelsy", check_finite=False)[0] / Dn
            t_new = theta + step
            r_new = fun_jac(t_new, want_jac=False)[0]
            c_new = float(r_new @ r_new)
            if np.isfinite(c_new) and c_new < cost:
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            msg = "converged: no step lowers the cost further" if improved_once else "no step lowers the cost"
            return theta, cost, improved_once or cost == 0, msg
        rel_dec = (cost - c_new) / max(cost, 1e-300)
        small_step = np.linalg.norm(step * Dn) <= rtol * max(np.linalg.norm(theta * Dn), 1e-300)
        theta, r, cost = t_new, r_new, c_new
        improved_once = True
        lam = max(lam / 10.0, 1e-12)
        n_it = _ + 1
        if rel_dec < rtol or small_step or cost <= cost_floor:
            log.debug("LM: %d iterations, cost %.3e", n_it, cost)
            msg = "converged: relative cost decrease or step below tolerance"
            return theta, cost, True, msg
        J = fun_jac(theta)[1]
    return theta, cost, False, msg


# ====================================================================== public API
def prepare_data(frequency, response, *, weights=None, std=None, real=False):
    """Validate frequency-response data; return ``(omega, g, W, siso, has_std)``.

    ``W`` is the per-point residual weight of shape (n_out, n_in, n_freq): ``sqrt(2)/std`` when ``std`` is
    given (so that the weighted linear residual is chi^2-normalised), else ``weights`` (default 1).
    """
    w = V.frequency_vector(frequency, "frequency")
    g, siso = V.response_array(response, w.size, "response")
    wt = V.positive_like(weights, g.shape, "weights")
    sd = V.positive_like(std, g.shape, "std")
    if wt is not None and sd is not None:
        raise ValueError("weights/std: expected at most one of them, got both")
    W = np.sqrt(2.0) / sd if sd is not None else (wt if wt is not None else np.ones(g.shape))
    if real and np.any(w < 0):
        raise ValueError("frequency: expected non-negative frequencies with real=True (the negative half is mirrored), got negative values")
    return w, g, W, siso, sd is not None


def n_parameters(order: int, n_out: int, n_in: int, *, proper: bool = True, real: bool = False) -> int:
    """Real parameters of a pole-residue model: poles, residues and (if ``proper``) feedthrough."""
    m = n_out * n_in
    k = order * (1 + m) + (m if proper else 0)
    return k if real else 2 * k


def fit_frd(
    frequency,
    response,
    order: int,
    *,
    weights=None,
    std=None,
    proper: bool = True,
    basis: str = "orthonormal",
    criterion: str = "linear",
    known_dynamics: Callable | None = None,
    weighting: Callable | None = None,
    real: bool = False,
    refine: bool = True,
    enforce_stability: bool = False,
    max_iter: int = 40,
    sk_tol: float = 1e-8,
    initial_poles=None,
    start: str = "poles",
    nls_method: str = "lm",
) -> FitResult:
    """Fit ``G(s) = g_k(s) B(s)/a(s)`` (common denominator, Eq. D.9) to frequency-response data.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies ``omega`` in rotor frequencies, strictly increasing; may be negative (complex-harmonic
        transfer functions, Eq. 3.75). ``s = i*omega``.
    response : array_like, shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq), complex
        Measured ``g(i omega)``, indexed ``[output, input, frequency]``.
    order : int
        Number of poles (degree of ``a``).
    weights : array_like, optional, broadcastable to response
        Per-point weights multiplying the residual (e.g. ``1/std``). Exclusive with ``std``.
    std : array_like, optional, broadcastable to response
        Standard deviation of the complex estimate (``E|g_meas - g|^2 = std^2``); weights become
        ``sqrt(2)/std`` and chi^2 diagnostics are reported.
    proper : bool
        Numerator degree equal to ``order`` (feedthrough ``D``) if True, ``order - 1`` if False.
    basis : {"orthonormal", "chebyshev", "monomial"}
        Polynomial basis of the SK iteration (see module docstring).
    criterion : {"linear", "log"}
        True criterion refined by NLS: Eq. D.1/D.5 (linear) or the log criterion Eq. D.6. The log
        residual is ``log(g_hat/g)``, whose imaginary part is the phase difference taken on the principal
        branch of the *ratio*: it equals the unwrapped phase difference wherever the model is within pi of
        the data, so no separate phase unwrapping of ``g`` is needed (points beyond pi/2 are reported).
        With ``std`` the log weights are ``sqrt(2)|g|/std``.
    known_dynamics : callable, optional
        ``g_k(s)`` of Eq. D.5 (sensors, actuators, delays, fixed poles/zeros), called with the complex
        array ``s`` and returning (n_freq,) or the response shape. The rational part is fitted to
        ``g/g_k`` with weights ``|g_k| w`` - identical to Eq. D.5.
    weighting : callable, optional
        Positive frequency weighting ``w(s)`` of Eq. D.5, multiplying the *squared* residual.
    real : bool
        Fit an ordinary real (conjugate-symmetric) system; frequencies must be non-negative and are
        mirrored.
    refine : bool
        Run the nonlinear least-squares refinement.
    enforce_stability : bool
        Reflect right-half-plane poles ``p -> -conj(p)`` and refit the residues; the changes are listed in
        ``stability_changes`` and a :class:`FitWarning` says what was changed.
    max_iter, sk_tol : int, float
        SK iteration limit and relative pole-change tolerance.
    start : {"poles", "levy"}
        First denominator of the SK iteration. ``"levy"``: ``a_0 = 1``, i.e. Levy's linearised problem
        (Eq. D.2), as in the thesis. ``"poles"`` (default): ``a_0 = prod (s - q_j)`` with lightly damped
        starting poles ``q_j`` log-spaced over the measured band (conjugate pairs for ``real=True``,
        alternating signs of frequency otherwise) - the same iteration (Eq. D.4) from a better first
        weight; on wide-band data it needs 2-3 instead of 5-6 iterations.
    initial_poles : array_like, optional
        Start SK from these poles (overrides ``start``).
    nls_method : {"lm", "trf", "dogbox"}
        ``"lm"``: the Levenberg-Marquardt loop :func:`levenberg_marquardt` (LAPACK least squares per step,
        several times faster than MINPACK on these dense Jacobians); ``"trf"``/``"dogbox"``:
        ``scipy.optimize.least_squares`` with that method.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Bad shapes, non-increasing or duplicate frequencies, NaN/inf, non-positive weights, or an
        ``order`` whose parameter count the data cannot support.

    Warns
    -----
    FitWarning
        SK did not converge, the refinement failed, the residual is inconsistent with ``std``, or
        stability enforcement moved poles.
    """
    order = V.positive_int(order, "order")
    V.choice(basis, "basis", BASES)
    V.choice(criterion, "criterion", CRITERIA)
    w, g, W, siso, has_std = prepare_data(frequency, response, weights=weights, std=std, real=real)
    n_out, n_in, N = g.shape
    m = n_out * n_in
    n_par = n_parameters(order, n_out, n_in, proper=proper, real=real)
    n_data = 2 * N * m
    if n_par >= n_data or order + 1 > (2 * N if real else N):
        raise ValueError(
            f"order: expected a model the data can support (fewer real parameters than the {n_data} real "
            f"data values, and order < n_freq = {N}), got order {order} with {n_par} parameters"
        )
    messages: list[str] = []

    def warn(msg):
        messages.append(msg)
        warnings.warn(msg, FitWarning, stacklevel=3)

    s = 1j * w
    # ---- known dynamics and frequency weighting (Eq. D.5)
    gk = None
    if known_dynamics is not None:
        gk = np.broadcast_to(np.asarray(known_dynamics(s), dtype=complex), g.shape)
        if not np.all(np.isfinite(gk)) or np.any(gk == 0):
            raise ValueError("known_dynamics: expected finite non-zero values at every data frequency, got zeros or NaN")
        g_fit = g / gk
        W = W * np.abs(gk)
    else:
        g_fit = g
    if weighting is not None:
        ww = np.broadcast_to(np.asarray(weighting(s), dtype=float), g.shape)
        if not np.all(np.isfinite(ww)) or np.any(ww <= 0):
            raise ValueError("weighting: expected positive finite values of w(s) at every data frequency, got others")
        W = W * np.sqrt(ww)

    # ---- channels as columns, mirror for real systems
    Gc = g_fit.reshape(m, N).T.copy()
    Wc = W.reshape(m, N).T.copy()
    wz = w.copy()
    if real:
        pos = w > 0
        wz = np.concatenate([-w[pos][::-1], w])
        Gc = np.vstack([np.conj(Gc[pos][::-1]), Gc])
        # each mirrored pair represents one measured point: weight 1/sqrt(2) on both halves
        Wc = np.vstack([Wc[pos][::-1], Wc])
        Wc[np.abs(wz) > 0] /= np.sqrt(2.0)
    scale = float(np.max(np.abs(wz)))
    if scale == 0:
        raise ValueError("frequency: expected at least one non-zero frequency, got all zeros")
    z = 1j * wz / scale
    W_crit = Wc if criterion == "linear" else Wc * np.abs(Gc)
    # NLS data: for a real (conjugate-symmetric) parametrisation the mirrored half of the residual is the
    # exact conjugate of the other half, so the refinement uses the non-negative frequencies only, with
    # the weight of each point restored (half the work, identical criterion)
    if real:
        keep = wz >= 0
        zn, Gn = z[keep], Gc[keep]
        Wn = W_crit[keep] * np.where(wz[keep] > 0, np.sqrt(2.0), 1.0)[:, None]
    else:
        zn, Gn, Wn = z, Gc, W_crit
    half = 1.0

    def cost_of(poles, R, D):
        par = _Param(poles, m, proper, False)
        r, _ = _residual_and_jac(z, Gc, W_crit, par, par.theta_from(poles, R, D), criterion, want_jac=False)
        return half * float(r @ r)

    V.choice(start, "start", ("poles", "levy"))
    V.choice(nls_method, "nls_method", ("lm", "trf", "dogbox"))
    if initial_poles is not None:
        ip = np.asarray(initial_poles, complex).reshape(-1) / scale
        if ip.size != order:
            raise ValueError(f"initial_poles: expected {order} poles (the order), got {ip.size}")
    elif start == "poles":
        ip = _starting_poles(wz / scale, order, real)
    else:
        ip = None
    n_num = order if proper else order - 1
    # cost of a model that is exact up to round-off in every data value (relative 1e-13)
    roundoff = float(np.sum(np.abs(W_crit * (Gc if criterion == "linear" else 1.0)) ** 2)) * 1e-26
    poles, history, converged, its = _sk(z, Gc, Wc, order, n_num, basis, max_iter, sk_tol, proper, cost_of, ip,
                                         roundoff)
    if poles is None:
        raise ValueError(f"order: SK iteration produced no finite set of {order} poles; try a lower order")
    if not converged:
        last = history[-1]["pole_change"] if history else np.nan
        warn(f"SK iteration did not converge in {max_iter} iterations (last relative pole change {last:.2e}); "
             "continuing from the iterate with the lowest true cost")
    if history and max(h["condition"] for h in history) > 1e13 and basis != "orthonormal":
        warn(f"SK matrix ill-conditioned with the {basis} basis (condition {max(h['condition'] for h in history):.1e})")
    par = _Param(poles, m, proper, real)
    if real:
        poles = _symmetrize(poles, par.groups)
    R, D = _residues_ls(z, Gc, Wc, poles, proper)
    if not proper:
        D = np.zeros(m, complex)
    theta0 = par.theta_from(poles, R, D)
    r0, _ = _residual_and_jac(zn, Gn, Wn, par, theta0, criterion, want_jac=False)
    cost0 = half * float(r0 @ r0)
    theta, cost, refined, nls_msg = theta0, cost0, False, "not run"
    J = None
    if refine and cost0 <= 1e-4 * roundoff:
        nls_msg = "skipped: the SK residual is already at round-off (relative RMS < 1e-15)"
    elif refine:
        fj = lambda t, want_jac=True: _residual_and_jac(zn, Gn, Wn, par, t, criterion, want_jac=want_jac)  # noqa: E731
        try:
            if nls_method == "lm":
                x1, c1, ok, nls_msg = levenberg_marquardt(fj, theta0, cost_floor=1e-4 * roundoff)
                c1 *= half
            else:
                sol = scipy.optimize.least_squares(
                    lambda t: fj(t, False)[0], theta0, jac=lambda t: fj(t)[1], method=nls_method, x_scale="jac",
                    xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100 * (par.nt + 1))
                x1, c1, ok, nls_msg = sol.x, half * float(sol.fun @ sol.fun), sol.status > 0, str(sol.message)
            if not ok:
                warn(f"nonlinear refinement failed: {nls_msg}")
            if np.isfinite(c1) and c1 <= cost0:
                theta, cost, refined = x1, c1, True
            else:
                warn(f"nonlinear refinement did not lower the cost ({c1:.3e} vs SK {cost0:.3e}); SK result kept")
        except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - defensive
            warn(f"nonlinear refinement failed: {exc}")
    poles, R, D = par.unpack(theta)
    _, J = _residual_and_jac(zn, Gn, Wn, par, theta, criterion)

    if criterion == "log":
        Hm = _model_values(z, poles, R, D)
        dphi = np.abs(np.angle(Hm / Gc))
        if np.any(dphi > np.pi / 2):
            warn(f"log criterion: model phase differs from the data by more than pi/2 at {int(np.sum(dphi > np.pi / 2))} "
                 "points; the phase difference there is ambiguous (wrapped)")

    # ---- stability enforcement
    changes = []
    if enforce_stability and np.any(poles.real > 0):
        bad = poles.real > 0
        new = poles.copy()
        new[bad] = -np.conj(poles[bad])
        changes = [(complex(a * scale), complex(b * scale)) for a, b in zip(poles[bad], new[bad])]
        R, D = _residues_ls(z, Gc, Wc, new, proper)
        if not proper:
            D = np.zeros(m, complex)
        if real:
            parr = _Param(new, m, proper, True)
            R = (parr.unpack(parr.theta_from(new, R, D))[1])
        poles = new
        cost_new = cost_of(poles, R, D)
        warn(f"stability enforcement reflected {len(changes)} right-half-plane pole(s) "
             + ", ".join(f"{a:.6g} -> {b:.6g}" for a, b in changes)
             + f"; residues refitted, cost rose from {cost:.4e} to {cost_new:.4e}")
        cost = cost_new
        J = None

    # ---- back to unscaled s: G(s) = D + sum R/(s/scale - p) = D + sum (scale R)/(s - scale p)
    poles_s = poles * scale
    R_s = (R * scale).reshape(order, n_out, n_in)
    D_s = D.reshape(n_out, n_in)
    model = RationalModel(poles_s, R_s, D_s, known_dynamics=known_dynamics)

    # ---- diagnostics on the original (unmirrored) data
    ghat = model.frequency_response(w)
    e = ghat - g
    rms_rel = float(np.sqrt(np.sum(np.abs(e) ** 2) / max(np.sum(np.abs(g) ** 2), 1e-300)))
    dof = n_data - n_par
    chi2 = chi2_nu = None
    if has_std:
        Wlin = prepare_data(w, g, std=std)[2]
        if weighting is not None:
            Wlin = Wlin * np.sqrt(np.broadcast_to(np.asarray(weighting(s), float), g.shape))
        chi2 = float(np.sum(np.abs(Wlin * e) ** 2))
        chi2_nu = chi2 / dof
        if chi2_nu > 1 + 5 * np.sqrt(2.0 / dof):
            warn(f"weighted residual inconsistent with the data's std: chi2/dof = {chi2_nu:.3g} "
                 f"(dof {dof}); the order {order} may be too low or the std too small")
    pole_std = None
    if J is not None:
        try:
            JtJ = J.T @ J
            cov = np.linalg.pinv(JtJ, rcond=1e-13, hermitian=True)
            if not has_std:
                cov = cov * (2 * cost / max(dof, 1))
            v_std = np.sqrt(np.abs(np.diag(par.M @ cov @ par.M.T))) if par.M is not None else np.sqrt(np.abs(np.diag(cov)))
            pole_std = (v_std[:order] + 1j * v_std[order : 2 * order]) * scale
        except np.linalg.LinAlgError:  # pragma: no cover
            pole_std = None
    return FitResult(
        model=model, order=order, cost=float(cost), chi2=chi2, dof=int(dof), chi2_per_dof=chi2_nu,
        rms_relative=rms_rel, sk_iterations=max(its, 0), sk_converged=converged, sk_history=history,
        refined=refined, nls_message=nls_msg, pole_std=pole_std, stability_changes=changes,
        messages=messages, basis=basis, criterion=criterion,
    )
