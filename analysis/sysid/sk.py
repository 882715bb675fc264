"""Levy's start and the Sanathanan-Koerner iteration for the common denominator (thesis App. D.2, D.3).

Each iteration solves the linearised problem ``min sum |w (b - a g)|^2 / |a_{k-1}|^2`` (Eq. D.4; Levy's
Eq. D.2 is the first step with ``a_0 = 1``) for the common denominator ``a`` of all channels (Eq. D.9):
the numerator blocks are eliminated by orthogonal projection and ``a`` is the smallest right singular
vector of the stacked MIMO system, so no normalisation of ``a`` is imposed. The polynomials are expressed
in the basis chosen by ``basis`` (:mod:`analysis.sysid.bases`); the poles are the comrade-matrix
eigenvalues. For real systems with the orthonormal basis the iteration runs in real arithmetic on the
non-negative half of the data (:class:`_RealHalfDenominator`: same iterates, exactly conjugate poles).
After every iteration the residues for the current poles follow from linear least squares
(:mod:`analysis.sysid.residues`) and the true criterion is evaluated; the best iterate is returned.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from analysis.sysid.bases import arnoldi, arnoldi_real, arnoldi_rows, basis_values, comrade_roots, fixed_roots
from analysis.sysid.kernels import r_factor, svd, svd_thin_complex
from analysis.sysid.problem import FitProblem
from analysis.sysid.residues import conjugate_pairs_exact, residues_complex, residues_real
from analysis.sysid.settings import FitSettings

__all__ = ["SKResult", "SK_HANDOFF", "starting_poles", "first_poles", "sk_iterate"]

log = logging.getLogger(__name__)

#: With a refinement to follow, SK hands over once the relative changes of the true cost and of the poles
#: are below this (or the cost change below 1e-2 times this), or the cost is within ~1e-10 relative RMS of
#: the data (Gauss-Newton then converges in a step or two).
SK_HANDOFF = 1e-2


@dataclass
class SKResult:
    """Best iterate of :func:`sk_iterate` (scaled coordinates).

    Attributes
    ----------
    poles : ndarray, shape (order,), complex, or None
        Poles of the iterate with the lowest true cost (None if no iterate gave ``order`` finite poles).
    R, D : ndarray, shape (order, m) and (m,), or None
        Its residues and feedthrough (half-data solve for the real-arithmetic iteration).
    history : list of dict
        Per iteration: ``cost``, ``pole_change``, ``condition``.
    converged : bool
    iterations : int
        Index of the last iteration (0 = the first, Levy / starting-pole step).
    """

    poles: np.ndarray | None
    R: np.ndarray | None
    D: np.ndarray | None
    history: list = field(default_factory=list)
    converged: bool = False
    iterations: int = 0


def starting_poles(x: np.ndarray, order: int, real: bool) -> np.ndarray:
    """Lightly damped poles log-spaced over the band of the scaled frequencies ``x`` (|x| <= 1).

    Parameters
    ----------
    x : ndarray, shape (N,)
        Scaled frequencies of the data (not all zero).
    order : int
    real : bool
        Conjugate pairs (and one real pole for odd orders) if True; else alternating signs of frequency
        (only the sign present in ``x`` if the data are one-sided).

    Returns
    -------
    ndarray, shape (order,), complex
    """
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


def first_poles(problem: FitProblem, order: int, settings: FitSettings, initial_poles=None) -> np.ndarray | None:
    """Poles of the first SK weight, scaled: ``initial_poles / scale``, the :func:`starting_poles`, or
    None for Levy's ``a_0 = 1`` (``start="levy"``, Eq. D.2).

    Parameters
    ----------
    problem : FitProblem
        The scaled data (:func:`analysis.sysid.problem.build_problem`); its ``scale`` and ``wz`` are read.
    order : int
        Number of poles.
    settings : FitSettings
        Its ``start`` (``"poles"`` or ``"levy"``) and ``real`` are read.
    initial_poles : array_like, shape (order,), complex, optional
        Poles given by the caller, rotor frequencies (not scaled).

    Returns
    -------
    ndarray, shape (order,), complex, or None
        Scaled poles defining the first SK weight ``1/|a_0|`` (Eq. D.4), or None for ``a_0 = 1``.

    Raises
    ------
    ValueError
        ``initial_poles`` with another count than ``order``.
    """
    if initial_poles is not None:
        ip = np.asarray(initial_poles, complex).reshape(-1) / problem.scale
        if ip.size != order:
            raise ValueError(f"initial_poles: expected {order} poles (the order), got {ip.size}")
        return ip
    if settings.start == "poles":
        return starting_poles(problem.wz / problem.scale, order, settings.real)
    return None


class _ComplexDenominator:
    """One SK denominator solve in complex arithmetic (any basis) on the points ``z`` (N,)."""

    def __init__(self, z, G, W, order, n_num, basis):
        self.z, self.G, self.W, self.order, self.n_num, self.basis = z, G, W, order, n_num, basis
        self.rho = _row_norms(W, G)
        self.wgr = [W[:, c] * G[:, c] / self.rho for c in range(G.shape[1])]  # the data rows, the same every solve
        if basis != "orthonormal":  # a fixed basis: its values on the points are the same every solve
            self.Pa = basis_values(z, order, basis)
            self.Pb = self.Pa if n_num == order else basis_values(z, n_num, basis)

    def solve(self, d):
        """``(poles, a_values, condition)`` for the SK weights ``d`` (N,)."""
        z, G, W, order, n_num, basis, rho = self.z, self.G, self.W, self.order, self.n_num, self.basis, self.rho
        blocks = []
        if basis == "orthonormal":
            Qa, Ha = arnoldi(z, d * rho, order)
        else:
            Pa = self.Pa
            Qa = (d * rho)[:, None] * Pa
        for c in range(G.shape[1]):
            wc = d * W[:, c]
            if basis == "orthonormal":
                Qr, Qbh, _ = arnoldi_rows(z, wc, n_num)
                Qb = Qr.T  # arnoldi's Q; Qbh its conjugate transpose, as Qb.conj().T lays it out (C order)
            else:
                Qb = np.linalg.qr(wc[:, None] * self.Pb)[0]
                Qbh = Qb.conj().T
            Ac = self.wgr[c][:, None] * Qa
            blocks.append(Ac - Qb @ (Qbh @ Ac))  # numerator eliminated by projection
        M = np.vstack(blocks) if len(blocks) > 1 else blocks[0]
        _, S, Vh = svd_thin_complex(M)  # numpy.linalg.svd(M, full_matrices=False)
        cvec = Vh[-1].conj()  # Eq. D.9: the common denominator, smallest right singular vector
        cond = float(S[0] / max(S[-2], 1e-300))  # excluding the (near-)null direction that is the solution
        if basis == "orthonormal":
            return comrade_roots(Ha, cvec), (Qa @ cvec) / (d * rho), cond
        return fixed_roots(cvec, basis), Pa @ cvec, cond

    def residues(self, poles, proper):
        """Residues and feedthrough for ``poles`` (complex weighted least squares)."""
        return residues_complex(self.z, self.G, self.W, poles, proper)


class _RealHalfDenominator:
    """One SK denominator solve in real arithmetic on the non-negative half ``z = i x`` (orthonormal basis)."""

    def __init__(self, x, G, W, order, n_num):
        self.x, self.z, self.G, self.W, self.order, self.n_num = x, 1j * x, G, W, order, n_num
        self.rho = _row_norms(W, G)
        m = G.shape[1]
        self.same_w = m == 1 or bool(np.all(W == W[:, :1]))
        self.wcols = W[:, :1].T if self.same_w else W.T  # distinct numerator weights
        self.GWr = (W * G / self.rho[:, None]).T  # (m, N)

    def solve(self, d):
        """``(poles, a_values, condition)`` for the SK weights ``d`` (N,)."""
        N, m = self.G.shape
        rho, n_num = self.rho, self.n_num
        Qs, Hs = arnoldi_real(self.x, np.vstack([d * rho, d * self.wcols]), self.order)
        Ha = Hs[0]
        Qa = Qs[0, :, :N] + 1j * Qs[0, :, N:]  # (order+1, N), weighted values
        blocks = []
        for c in range(m):
            Qb = Qs[1 if self.same_w else 1 + c, : n_num + 1]  # (n_num+1, 2N)
            Ac = (self.GWr[c][None, :] * Qa).T
            Ac = np.vstack([Ac.real, Ac.imag])
            blocks.append(Ac - Qb.T @ (Qb @ Ac))  # numerator eliminated by projection
        M = np.vstack(blocks) if m > 1 else blocks[0]
        _, S, Vh = svd(r_factor(M))
        cvec = Vh[-1]  # Eq. D.9: the common denominator, smallest right singular vector
        cond = float(S[0] / max(S[-2], 1e-300))
        return comrade_roots(Ha, cvec), (cvec @ Qa) / (d * rho), cond

    def residues(self, poles, proper):
        """Residues and feedthrough for ``poles`` (real solve), or None if they are not exactly paired."""
        pairs = conjugate_pairs_exact(poles)
        if pairs is None:  # pragma: no cover - eigenvalues of a real matrix come in exact pairs
            return None
        return residues_real(self.z, self.G, self.W, poles, proper, pairs)


def _row_norms(W, G):
    """``sqrt(sum_c |W G|^2)`` per point (N,), floored away from 0: the common scaling of the rows."""
    rho = np.sqrt(np.sum(np.abs(W * G) ** 2, axis=1))
    return np.maximum(rho, 1e-300 + 1e-14 * rho.max())


def _settled(cost, prev_cost, change, small_cost):
    """SK has settled enough for the refinement (see :data:`SK_HANDOFF`)."""
    if cost <= small_cost:
        return True
    if not np.isfinite(prev_cost):
        return False
    dc = abs(cost - prev_cost)
    return dc <= 1e-2 * SK_HANDOFF * prev_cost or (dc <= SK_HANDOFF * prev_cost and change <= SK_HANDOFF)


def sk_iterate(problem: FitProblem, order: int, settings: FitSettings, initial_poles=None) -> SKResult:
    """Levy step (Eq. D.2) and SK iterations (Eqs. D.3-D.4); the iterate with the lowest true cost.

    Stops when the relative pole change is below ``settings.sk_tol`` or the true cost is at round-off;
    with ``settings.refine`` also once SK has settled (:data:`SK_HANDOFF`).

    Parameters
    ----------
    problem : FitProblem
    order : int
    settings : FitSettings
    initial_poles : ndarray, shape (order,), complex, optional
        Scaled poles of the first weight ``|a_0| = prod |z - q_j|`` (:func:`first_poles`); None: ``a_0 = 1``.

    Returns
    -------
    SKResult
    """
    proper = problem.proper
    n_num = order if proper else order - 1
    if problem.half_sk:
        den = _RealHalfDenominator(problem.wz[problem.wz >= 0] / problem.scale, problem.Gn, problem.Wh, order, n_num)
    else:
        den = _ComplexDenominator(problem.z, problem.Gc, problem.Wc, order, n_num, settings.basis)
    roundoff = problem.roundoff
    small_cost = 1e6 * roundoff
    a_vals = np.ones(den.z.size, complex)
    if initial_poles is not None:  # only |a_0| enters (the first weight): a real product suffices
        a_vals = np.prod(np.abs(den.z[:, None] - np.asarray(initial_poles)[None, :]), axis=1)
        a_vals /= np.sqrt(np.mean(a_vals**2))
    out = SKResult(None, None, None)
    best_cost = np.inf
    prev_poles, prev_cost = None, np.nan
    it = 0
    for it in range(settings.max_iter + 1):  # it = 0 is Levy's step (a_0 = 1), Eq. D.2
        d = 1.0 / np.maximum(np.abs(a_vals), 1e-300)  # Eq. D.4: weight 1/|a_{k-1}|
        poles, a_vals, cond = den.solve(d)
        a_vals = a_vals / np.sqrt(np.add.reduce(np.abs(a_vals) ** 2) / a_vals.size)  # (numpy.mean's arithmetic)
        res = den.residues(poles, proper) if poles.size == order and np.all(np.isfinite(poles)) else None
        if res is None:
            out.history.append({"cost": np.inf, "pole_change": np.nan, "condition": cond})
            continue
        R, D = res
        cost = problem.sk_cost(poles, R, D)
        change = np.nan
        if prev_poles is not None:
            dist = np.abs(poles[:, None] - prev_poles[None, :]).min(axis=1)
            change = float(np.max(dist / np.maximum(np.abs(poles), 1e-300)))
        out.history.append({"cost": float(cost), "pole_change": change, "condition": cond})
        log.debug("SK iteration %d: cost %.3e, pole change %.2e, cond %.2e", it, cost, change, cond)
        if cost < best_cost:
            best_cost, out.poles, out.R, out.D = cost, poles, R, D
        prev_poles = poles
        if (it > 0 and np.isfinite(change) and change < settings.sk_tol) or cost <= roundoff:
            out.converged = True  # poles settled, or residual at round-off: SK has nothing left to improve
            break
        if settings.refine and it > 0 and _settled(cost, prev_cost, change, small_cost):
            out.converged = True  # SK has settled; the refinement minimises the true criterion from here
            break
        prev_cost = cost
    out.iterations = it
    return out
