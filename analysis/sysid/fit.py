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
   an expanded polynomial. For real systems (orthonormal basis) the same iteration runs in real arithmetic
   on the non-negative half of the data (:func:`arnoldi_real`: real recurrence, exactly conjugate poles).
   When the refinement follows, SK hands over as soon as it has settled (relative cost and pole changes
   below 1 %, or cost change below 1e-4) or its residual is already within ~1e-10 relative RMS of the data.
3. The residues for the current poles follow from linear least squares in the partial-fraction basis.
4. **Nonlinear least-squares refinement** of the true criterion (Eq. D.1/D.5, or the log criterion of
   Eq. D.6) over poles, residues and feedthrough, started from the best SK iterate
   (:func:`levenberg_marquardt`, analytic Jacobian; its QR exploits the per-channel block structure of the
   residues), because SK does not converge to the least-squares optimum (Whitfield 1987).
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

import functools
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
    Ht = np.zeros((degree, degree + 1), complex)  # H transposed (contiguous coefficients of each step)
    Qr[0] = d / np.linalg.norm(d)
    Qc[0] = Qr[0].conj()
    v = np.empty(N, complex)
    for j in range(degree):
        np.multiply(z, Qr[j], out=v)
        nv = _orthogonalize(Qr[: j + 1], Qc[: j + 1], v, Ht[j, : j + 1])
        Ht[j, j + 1] = nv
        np.multiply(v, 1.0 / nv, out=Qr[j + 1])
        np.conjugate(Qr[j + 1], out=Qc[j + 1])
    return Qr.T, Ht.T


_DGKS = 0.5  # squared Daniel-Gragg-Kaufman-Stewart threshold (eta = 1/sqrt(2)) for a second Gram-Schmidt pass


def _orthogonalize(Qj, Qh, v, h):
    """Orthogonalise ``v`` in place against the orthonormal rows of ``Qj`` (``Qh``: their conjugates, or
    ``Qj`` itself if real); the coefficients go into ``h``.

    Classical Gram-Schmidt with a conditional second pass (DGKS criterion): the pass is repeated only
    if it removed more than half of ``|v|^2``, i.e. when cancellation may have left ``v`` with a
    component along ``Qj`` above round-off ("twice is enough"). Returns the norm of the result.
    """
    np.matmul(Qh, v, out=h)
    v -= h @ Qj
    n1 = np.vdot(v, v).real
    if n1 * (1.0 - _DGKS) < _DGKS * np.vdot(h, h).real:
        # |v|^2 fell below _DGKS times its value before the pass (|v_before|^2 = |h|^2 + |v_after|^2)
        c = Qh @ v
        v -= c @ Qj
        h += c
        n1 = np.vdot(v, v).real
    return np.sqrt(n1)


def comrade_roots(H: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Roots of ``p = sum_j c_j q_j`` for polynomials ``q_j`` with Arnoldi recurrence ``H``.

    ``z [q_0..q_{n-1}] = [q_0..q_{n-1}] H_n + h_{n,n-1} q_n e_n^T`` and ``q_n = -(1/c_n) sum c_j q_j`` at a
    root, so the roots are the eigenvalues of ``H_n - (h_{n,n-1}/c_n) c_{0:n} e_n^T``.
    """
    n = H.shape[1]
    M = np.array(H[:n, :n], order="F")
    M[:, n - 1] -= (H[n, n - 1] / c[n]) * c[:n]
    if np.iscomplexobj(M):
        return np.linalg.eigvals(M)
    wr, wi, _, _, info = scipy.linalg.lapack.dgeev(M, compute_vl=0, compute_vr=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"eigenvalues did not converge (geev info {info})")
    return wr + 1j * wi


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
        x = _lstsq(A / sc, W[:, c] * G[:, c]) / sc
        R[:, c] = x[: poles.size]
        if proper:
            D[c] = x[-1]
    return R, D


def arnoldi_real(x: np.ndarray, d: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted Arnoldi for a conjugate-symmetric node set ``z = +-i x``, in real arithmetic on ``x >= 0``.

    For real-coefficient polynomials the inner product over the mirrored nodes is
    ``sum_k d_k^2 Re(p(z_k) conj(q(z_k)))`` over the non-negative half, i.e. the real dot product of the
    stacked ``[Re; Im]`` values, so the recurrence ``H`` is real and the work is a quarter of the complex
    process on the mirrored nodes. Several weight vectors are processed in one call (Gram-Schmidt with
    the conditional second pass of :func:`_orthogonalize`).

    Parameters
    ----------
    x : ndarray, shape (N,)
        Non-negative scaled frequencies (``z = i x``).
    d : ndarray, shape (k, N)
        ``k`` positive weight vectors.
    degree : int

    Returns
    -------
    Q : ndarray, shape (k, degree + 1, 2 N), real
        Stacked weighted values ``[Re(d q_j(z)), Im(d q_j(z))]``, orthonormal rows for each weight vector.
    H : ndarray, shape (k, degree + 1, degree), real
        Hessenberg recurrences ``z q_j = sum_i H[i, j] q_i``.
    """
    k, N = d.shape
    Q = np.zeros((k, degree + 1, 2 * N))
    Ht = np.zeros((k, degree, degree + 1))  # H transposed: the coefficients of one step are contiguous
    Q[:, 0, :N] = d / np.sqrt(np.einsum("ij,ij->i", d, d))[:, None]
    v = np.empty(2 * N)
    v2 = v.reshape(2, N)
    xs = np.stack([-x, x])  # z (a + i b) = -x b + i x a: rows [Re, Im] swapped, times [-x, x]
    for Qi, Hi in zip(Q, Ht):  # one weight vector at a time: 2-D BLAS calls, least overhead
        for j in range(degree):
            np.multiply(Qi[j].reshape(2, N)[::-1], xs, out=v2)
            nv = _orthogonalize(Qi[: j + 1], Qi[: j + 1], v, Hi[j, : j + 1])
            Hi[j, j + 1] = nv
            np.multiply(v, 1.0 / nv, out=Qi[j + 1])
    return Q, Ht.transpose(0, 2, 1)


def _pairs_exact(poles):
    """Conjugate structure of an exactly conjugate-symmetric pole set (eigenvalues of a real matrix):
    indices of real poles, of poles with positive imaginary part and of their partners."""
    ir = np.flatnonzero(poles.imag == 0)
    ip = np.flatnonzero(poles.imag > 0)
    # LAPACK returns the eigenvalues of a real matrix as adjacent pairs (positive imaginary part first)
    if ip.size and ip[-1] + 1 < poles.size and np.all(poles[ip + 1] == np.conj(poles[ip])):
        return ir, ip, ip + 1
    ineg = np.flatnonzero(poles.imag < 0)
    if ip.size != ineg.size:
        return None
    partner = ineg[np.argmin(np.abs(poles[ineg][None, :] - np.conj(poles[ip])[:, None]), axis=1)] if ip.size else ip
    if np.unique(partner).size != partner.size or (
            partner.size and np.max(np.abs(poles[partner] - np.conj(poles[ip]))) > 1e-12 * np.max(np.abs(poles))):
        return None
    return ir, ip, partner


def _lstsq(A, B):
    """Least-squares solution of ``A X = B`` (``A`` tall with full column rank, real or complex).

    Householder QR (LAPACK ``geqrf``/``ormqr``/``trtrs``); if the triangular factor is ill-conditioned
    (estimated reciprocal condition below ``_RCOND_QR``) the rank-revealing ``gelsy`` with rank tolerance
    machine epsilon is used instead - the solver of ``scipy.linalg.lstsq(..., lapack_driver="gelsy")``.
    Both are called directly (these systems are small, so wrapper overhead matters). ``A`` and ``B`` may be
    overwritten.
    """
    m, n = A.shape
    vec = B.ndim == 1
    if vec:
        B = B[:, None]
    cplx = np.iscomplexobj(A) or np.iscomplexobj(B)
    dt = complex if cplx else float
    lp = scipy.linalg.lapack
    pre = "z" if cplx else "d"
    A0 = np.array(A, dtype=dt, order="F")
    qr, tau, _, info = getattr(lp, pre + "geqrf")(A0, lwork=max(64 * n, 1), overwrite_a=True)
    x = None
    if info == 0 and m >= n and getattr(lp, pre + "trcon")(qr[:n, :n], norm="1")[0] > _RCOND_QR:
        mult = lp.zunmqr if cplx else lp.dormqr
        qtb, _, info = mult("L", "C" if cplx else "T", qr, tau, np.array(B, dtype=dt, order="F"),
                            max(64 * B.shape[1], 1), overwrite_c=True)
        if info == 0:
            x, info = getattr(lp, pre + "trtrs")(qr[:n, :n], qtb[:n], overwrite_b=True)
            if info != 0:
                x = None
    if x is None:  # (near) rank-deficient: column-pivoted QR with rank determination
        x = _lstsq_gelsy(np.array(A, dtype=dt, order="F"), np.array(B, dtype=dt, order="F"))
    return x[:, 0] if vec else x


def _lstsq_gelsy(A, B):
    """``gelsy`` least squares with rank tolerance machine epsilon (``A``, ``B`` overwritten, 2-D)."""
    m, n = A.shape
    nrhs = B.shape[1]
    cplx = np.iscomplexobj(A)
    key = (m, n, nrhs, cplx)
    lwork = _GELSY_LWORK.get(key)
    lp = scipy.linalg.lapack
    if lwork is None:
        fn = lp.zgelsy_lwork if cplx else lp.dgelsy_lwork
        lwork = _GELSY_LWORK[key] = int(np.real(fn(m, n, nrhs, _EPS)[0]))
    out = (lp.zgelsy if cplx else lp.dgelsy)(A, B, np.zeros(n, np.int32), _EPS, lwork, True, True)
    if out[-1] != 0:  # pragma: no cover - LAPACK argument errors only
        raise np.linalg.LinAlgError(f"gelsy failed (info {out[-1]})")
    return out[1][:n]


_RCOND_QR = 1e-12  # below this estimated reciprocal condition the pivoted (rank-revealing) solver is used
_GELSY_LWORK: dict = {}
_EPS = float(np.finfo(float).eps)


def _residues_real(z, G, W, poles, proper, pairs):
    """Residues (n, m) and feedthrough (m,) of a real model for conjugate-symmetric ``poles``.

    Weighted linear LS on the non-negative half of the data with real coefficients (stacked real and
    imaginary parts): the same solution as the complex LS on the mirrored data, at a quarter of the work.
    """
    ir, ip, partner = pairs
    N, m = G.shape
    n = poles.size
    nr, npair = ir.size, ip.size
    ncol = nr + 2 * npair + (1 if proper else 0)
    # partial fractions of the real poles, then for each pair Cp + Cn and i (Cp - Cn) (real coefficients)
    C = 1.0 / (z[:, None] - poles[None, np.concatenate([ir, ip, partner])])
    Cp, Cn = C[:, nr : nr + npair], C[:, nr + npair :]
    B = np.empty((N, ncol), complex)
    B[:, :nr] = C[:, :nr]
    np.add(Cp, Cn, out=B[:, nr : nr + npair])
    np.subtract(Cn, Cp, out=Cn)
    B[:, nr + npair : nr + 2 * npair].real = Cn.imag  # i (Cp - Cn) = i * (-(Cn - Cp))
    B[:, nr + npair : nr + 2 * npair].imag = -Cn.real
    if proper:
        B[:, -1] = 1.0
    R = np.zeros((n, m), complex)
    D = np.zeros(m, complex)
    same_w = m == 1 or np.all(W == W[:, :1])
    groups = [slice(None)] if same_w else [slice(c, c + 1) for c in range(m)]
    A = np.empty((2 * N, ncol), order="F")
    rhs = np.empty((2 * N, m if same_w else 1), order="F")
    for cs in groups:
        wc = W[:, cs][:, :1]
        np.multiply(B.real, wc, out=A[:N])
        np.multiply(B.imag, wc, out=A[N:])
        sc = np.sqrt(np.einsum("ij,ij->j", A, A))
        sc[sc == 0] = 1.0
        A /= sc
        wg = wc * G[:, cs]
        rhs[:N], rhs[N:] = wg.real, wg.imag
        x = _lstsq(A, rhs) / sc[:, None]
        al, be = x[nr : nr + npair], x[nr + npair : nr + 2 * npair]
        R[ir, cs] = x[:nr]
        R[ip, cs] = al + 1j * be
        R[partner, cs] = al - 1j * be
        if proper:
            D[cs] = x[-1]
    return R, D


def _model_values(z, poles, R, D):
    return (1.0 / (z[:, None] - poles[None, :])) @ R + D[None, :]


def _sk(z, G, W, order, n_num, basis, max_iter, tol, proper, criterion_cost, initial_poles=None, roundoff=0.0,
        half=None, stagnation=0.0, small_cost=0.0):
    """SK iteration; returns best poles, history, converged flag, iterations and the best (R, D).

    Stops when the relative pole change is below ``tol`` or the true cost is below ``roundoff``; with
    ``stagnation > 0`` (a refinement follows) also when the true cost changed by less than that fraction
    since the previous iteration, or is below ``small_cost`` (the residual is then small enough for the
    Gauss-Newton refinement to converge in a step or two).

    ``half = (x, G_half, W_half)``: real system (orthonormal basis only); the iteration runs in real
    arithmetic on the non-negative half of the data (:func:`arnoldi_real`) instead of complex arithmetic on
    the mirrored data - the same iterates, with exactly conjugate-symmetric poles. ``criterion_cost`` and
    the returned residues then refer to the half data.
    """
    if half is not None:
        x, G, W = half
        z = 1j * x
    N, m = G.shape
    a_vals = np.ones(N, complex)
    if initial_poles is not None:  # only |a_0| enters (the first weight): a real product suffices
        a_vals = np.prod(np.abs(z[:, None] - np.asarray(initial_poles)[None, :]), axis=1)
        a_vals /= np.sqrt(np.mean(a_vals**2))
    history = []
    best = (np.inf, None, None, None)
    prev_poles = None
    prev_cost = np.nan
    converged = False
    it = 0
    rho_full = np.sqrt(np.sum(np.abs(W * G) ** 2, axis=1))
    rho_full = np.maximum(rho_full, 1e-300 + 1e-14 * rho_full.max())
    if half is not None:
        same_w = m == 1 or bool(np.all(W == W[:, :1]))
        wcols = W[:, :1].T if same_w else W.T  # distinct numerator weights
        GWr = (W * G / rho_full[:, None]).T  # (m, N)
    for it in range(max_iter + 1):  # it = 0 is Levy's step (a_0 = 1), Eq. D.2
        d = 1.0 / np.maximum(np.abs(a_vals), 1e-300)
        if half is not None:
            Qs, Hs = arnoldi_real(x, np.vstack([d * rho_full, d * wcols]), order)
            Ha = Hs[0]
            Qa = Qs[0, :, :N] + 1j * Qs[0, :, N:]  # (order+1, N), weighted values
            blocks = []
            for c in range(m):
                Qb = Qs[1 if same_w else 1 + c, : n_num + 1]  # (n_num+1, 2N)
                Ac = (GWr[c][None, :] * Qa).T
                Ac = np.vstack([Ac.real, Ac.imag])
                blocks.append(Ac - Qb.T @ (Qb @ Ac))
            M = np.vstack(blocks) if m > 1 else blocks[0]
            _, S, Vh = _svd(_r_factor(M))
            cvec = Vh[-1]
            cond = float(S[0] / max(S[-2], 1e-300))
            poles = comrade_roots(Ha, cvec)
            a_vals = (cvec @ Qa) / (d * rho_full)
        else:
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
        if half is not None:
            pairs = _pairs_exact(poles)
            if pairs is None:  # pragma: no cover - eigenvalues of a real matrix come in exact pairs
                history.append({"cost": np.inf, "pole_change": np.nan, "condition": cond})
                continue
            R, D = _residues_real(z, G, W, poles, proper, pairs)
        else:
            R, D = _residues_ls(z, G, W, poles, proper)
        cost = criterion_cost(poles, R, D)
        change = np.nan
        if prev_poles is not None:
            dist = np.abs(poles[:, None] - prev_poles[None, :]).min(axis=1)
            change = float(np.max(dist / np.maximum(np.abs(poles), 1e-300)))
        history.append({"cost": float(cost), "pole_change": change, "condition": cond})
        log.debug("SK iteration %d: cost %.3e, pole change %.2e, cond %.2e", it, cost, change, cond)
        if cost < best[0]:
            best = (cost, poles, R, D)
        prev_poles = poles
        if it > 0 and np.isfinite(change) and change < tol:
            converged = True
            break
        if cost <= roundoff:  # residual at round-off: SK has nothing left to improve
            converged = True
            break
        if stagnation > 0 and it > 0 and (
                cost <= small_cost
                or (np.isfinite(prev_cost) and (abs(cost - prev_cost) <= 1e-2 * stagnation * prev_cost
                                                or (abs(cost - prev_cost) <= stagnation * prev_cost and change <= stagnation)))):
            converged = True  # SK has settled; the refinement minimises the true criterion from here
            break
        prev_cost = cost
    return best[1], history, converged, it, (best[2], best[3])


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
            self._set_mtm()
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
        self._set_mtm()

    def _set_mtm(self):
        """Diagonal of ``M^T M`` if the columns of ``M`` are orthogonal (disjoint supports), else None."""
        self._mtm = None
        if self.M is not None:
            G = self.M.T @ self.M
            d = np.diag(G).copy()
            if np.array_equal(G, np.diag(d)) and np.all(d > 0):
                self._mtm = d

    def jac_structure(self):
        """Theta columns as combinations of the complex base derivatives (built once, lazily).

        Every column of ``M`` has at most two entries (+-1) in ``v``; a ``v`` entry is the real or the
        imaginary part of a pole, residue or feedthrough, whose complex derivative is the base column times
        1 or i. Returns index/coefficient arrays for the pole, residue and feedthrough columns.
        """
        if getattr(self, "_js", None) is not None:
            return self._js
        n, m = self.n, self.m
        M = self.M if self.M is not None else np.eye(self.nv)
        nt = M.shape[1]
        t_all, v_all = np.nonzero(M.T)  # sorted by theta column
        s_all = M[v_all, t_all]
        first = np.searchsorted(t_all, np.arange(nt))
        cnt = np.diff(np.append(first, t_all.size))
        second = np.where(cnt > 1, first + 1, first)
        kind = np.where(v_all < 2 * n, 0, np.where(v_all < 2 * n + 2 * n * m, 1, 2))
        idx = np.where(kind == 0, v_all % n, 0)
        k_r = (v_all - 2 * n) % (n * m)
        k_d = v_all - 2 * n - 2 * n * m
        idx = np.where(kind == 1, k_r // m, idx)
        chan = np.where(kind == 1, k_r % m, np.where(kind == 2, k_d % m, 0))
        imag = np.where(kind == 0, v_all >= n, np.where(kind == 1, v_all >= 2 * n + n * m, k_d >= m))
        coef = s_all * np.where(imag, 1j, 1.0)
        g2 = np.where(cnt > 1, coef[second], 0.0)
        out = []
        for kd in range(3):
            t = np.flatnonzero(kind[first] == kd)
            f, s2 = first[t], second[t]
            out.append((t, idx[f], chan[f], coef[f], idx[s2], g2[t]))
        self._js = (out[0], out[1], out[2], nt)
        return self._js

    def channel_blocks(self, n_freq):
        """Block structure of the Jacobian for :func:`levenberg_marquardt` (None for one channel).

        Residual rows ``(k, c)`` (real parts, then imaginary parts) of channel ``c`` depend on the poles and
        on that channel's residues and feedthrough only.
        """
        m = self.m
        if m == 1:
            return None
        (tp, *_), (tr, _, rc, *_), (td, _, dc, *_), nt = self.jac_structure()
        k = np.arange(n_freq) * m
        parts = []
        for c in range(m):
            rows = np.concatenate([k + c, n_freq * m + k + c])
            parts.append((rows, np.sort(np.concatenate([tr[rc == c], td[dc == c]]))))
        return tp, parts

    def v_from(self, poles, R, D):
        return np.concatenate([poles.real, poles.imag, R.real.ravel(), R.imag.ravel(), D.real, D.imag])

    def theta_from(self, poles, R, D):
        v = self.v_from(poles, R, D)
        if self.M is None:
            return v
        if self._mtm is not None:  # orthogonal columns: the least-squares solution is a scaled projection
            return (self.M.T @ v) / self._mtm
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
    """Group poles into conjugate pairs (j, k) and real singletons (j,).

    Poles are visited in order of decreasing ``|Im p| / |p|``; each one is paired with the nearest
    unvisited pole to its conjugate (relative distance below ``rtol``, opposite sign of imaginary part).
    """
    n = poles.size
    scale = np.maximum(np.abs(poles), 1e-300)
    order = np.argsort(-np.abs(poles.imag) / scale).tolist()
    # relative distances of every pole to every conjugate, as Python lists (the loop below is scalar)
    dist = (np.abs(poles[None, :] - np.conj(poles)[:, None]) / scale[:, None]).tolist()
    real_like = (np.abs(poles.imag) <= 1e-9 * scale).tolist()
    im_pos = (poles.imag > 0).tolist()
    im_neg = (poles.imag < 0).tolist()
    used = [False] * n
    groups = []
    for j in order:
        if used[j]:
            continue
        used[j] = True
        if real_like[j]:
            groups.append((j,))
            continue
        dj = dist[j]
        k, best = -1, np.inf
        for i in range(n):  # first index of the smallest distance among the unused poles
            if not used[i] and dj[i] < best:
                k, best = i, dj[i]
        if k >= 0 and best < rtol and ((im_pos[j] and im_neg[k]) or (im_neg[j] and im_pos[k])):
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
    # complex derivatives in theta coordinates, rows ordered (k, c); built column-group-wise (no dense M)
    (tp, pj1, _, pg1, pj2, pg2), (tr, rj1, rc, rg1, rj2, rg2), (td, _, dc, dg, _, _), nt = par.jac_structure()
    Jc = np.zeros((N, m, nt), complex)
    if tp.size:
        Cz2 = Cz**2
        Jp = (Cz2[:, None, :] * R.T[None, :, :]) * scale[:, :, None]  # (N, m, n)
        Jc[:, :, tp] = Jp[:, :, pj1] * pg1 + Jp[:, :, pj2] * pg2
    if tr.size:
        Jc[:, rc, tr] = scale[:, rc] * (Cz[:, rj1] * rg1 + Cz[:, rj2] * rg2)
    if td.size:
        Jc[:, dc, td] = scale[:, dc] * dg
    Jc = Jc.reshape(N * m, nt)
    J = np.empty((2 * N * m, nt))
    J[: N * m] = Jc.real
    J[N * m :] = Jc.imag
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


_LAM0 = 1e-12
_SK_HANDOFF = 1e-2


def _unpermute(x, perm):
    y = np.empty_like(x)
    y[perm] = x
    return y


def _householder(A, C):
    """Householder QR of the real ``A`` (overwritten); returns ``R`` (upper, ``min(m, n)`` rows) and ``Q_full^T C``.

    ``Q`` is never formed: LAPACK ``geqrf`` factorises and ``ormqr`` applies the reflectors to ``C``
    (shape (m, k), also overwritten), whose rows beyond ``n = A.shape[1]`` are the part of ``C`` orthogonal
    to the range of ``A``, in an orthonormal basis.
    """
    n = A.shape[1]
    qr, tau, _, info = scipy.linalg.lapack.dgeqrf(A, lwork=max(64 * n, 1), overwrite_a=True)
    if info != 0:  # pragma: no cover - LAPACK argument errors only
        raise np.linalg.LinAlgError(f"geqrf failed (info {info})")
    qtc, _, info = scipy.linalg.lapack.dormqr("L", "T", qr, tau, C, max(64 * C.shape[1], 1), overwrite_c=True)
    if info != 0:  # pragma: no cover
        raise np.linalg.LinAlgError(f"ormqr failed (info {info})")
    k = min(n, A.shape[0])
    return qr[:k] * _upper(n)[:k], qtc


@functools.lru_cache(maxsize=64)
def _upper(n):
    """Mask (n, n) of the upper triangle including the diagonal (cached; cheaper than ``np.triu``)."""
    m = np.triu(np.ones((n, n)))
    m.flags.writeable = False
    return m


def _r_factor(A):
    """Upper-triangular factor ``R`` (``min(m, n)`` rows) of the Householder QR of the real ``A`` (``geqrf``)."""
    n = A.shape[1]
    qr, _, _, info = scipy.linalg.lapack.dgeqrf(A, lwork=max(64 * n, 1))
    if info != 0:  # pragma: no cover - LAPACK argument errors only
        raise np.linalg.LinAlgError(f"geqrf failed (info {info})")
    k = min(n, A.shape[0])
    return qr[:k] * _upper(n)[:k]


def _svd(A):
    """Thin SVD ``U, S, Vh`` of a small real matrix by LAPACK ``gesdd`` (as numpy.linalg.svd, less overhead)."""
    u, s, vt, info = scipy.linalg.lapack.dgesdd(A, compute_uv=1, full_matrices=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"SVD did not converge (gesdd info {info})")
    return u, s, vt


def _qr_blocks(Js, r, blocks):
    """Triangular factor ``R`` and ``Q^T r`` of ``Js`` (columns permuted to ``perm``), using block structure.

    ``Js`` may be overwritten.

    ``blocks = (shared, [(rows_c, cols_c), ...])``: the row sets ``rows_c`` partition the rows and
    ``Js[rows_c, cols_d] = 0`` for ``d != c`` (per-channel residues), ``shared`` are the remaining (pole)
    columns. Each channel block is factorised on its own; applying its reflectors to the shared columns
    and the residual gives their coupling rows and, below them, the shared columns reduced to the
    orthogonal complement of the block (in an orthonormal basis). The stack of the reduced parts is
    factorised last: an exact QR of the permuted ``Js`` at a fraction of the work.
    """
    if blocks is None:  # (Js is overwritten)
        nt = Js.shape[1]
        Rj, qtr = _householder(np.asfortranarray(Js), np.array(r[:, None], order="F"))
        return Rj, qtr[:nt, 0], None
    shared, parts = blocks
    nt = Js.shape[1]
    ns = shared.size
    Rf = np.zeros((nt, nt))
    u = np.zeros(nt)
    S_red, r_red = [], []
    o = 0
    for rows, cols in parts:
        Jr = Js[rows]
        k = cols.size
        C = np.empty((rows.size, ns + 1), order="F")
        C[:, :ns] = Jr[:, shared]
        C[:, ns] = r[rows]
        Rc, QtC = _householder(np.asfortranarray(Jr[:, cols]), C)
        Rf[o : o + k, o : o + k] = Rc
        Rf[o : o + k, nt - ns :] = QtC[:k, :ns]
        u[o : o + k] = QtC[:k, ns]
        S_red.append(QtC[k:])
        o += k
    red = np.vstack(S_red)
    Rs, qtr = _householder(np.asfortranarray(red[:, :ns]), np.asfortranarray(red[:, ns:]))
    Rf[o:, o:] = Rs
    u[o:] = qtr[:ns, 0]
    perm = np.concatenate([c for _, c in parts] + [shared])
    return Rf, u, perm


def levenberg_marquardt(fun_jac, theta0, *, max_iter: int = 200, rtol: float = 1e-14, cost_floor: float = 0.0,
                        blocks=None):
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
    blocks : tuple, optional
        ``(shared_columns, [(rows_c, columns_c), ...])``: block structure of ``J`` (columns ``columns_c``
        nonzero only in rows ``rows_c``), exploited in the QR factorisation (same steps, less work).

    Returns
    -------
    theta, cost, ok, message
        ``ok`` is False only if the iteration limit was reached or no step could lower the cost at all.
    """
    theta = np.asarray(theta0, float).copy()
    r, J = fun_jac(theta)
    cost = float(r @ r)
    lam = _LAM0
    msg = "iteration limit reached"
    improved_once = False
    nt = theta.size
    diag = np.arange(nt)
    for _ in range(max_iter):
        Dn = np.sqrt(np.einsum("ij,ij->j", J, J))
        Dn[Dn == 0] = 1.0
        Js = np.empty(J.shape, order="F")  # Fortran order: LAPACK factorises it in place
        np.divide(J, Dn, out=Js)
        # one QR of the scaled Jacobian per iteration; each damping value then costs a small solve
        Rj, qtr, perm = _qr_blocks(Js, r, blocks)
        accepted = False
        while lam < 1e12:
            A = np.zeros((2 * nt, nt), order="F")
            A[:nt] = Rj
            A[nt + diag, diag] = np.sqrt(lam)
            b = np.zeros(2 * nt)
            np.negative(qtr, out=b[:nt])
            step = _lstsq(A, b)
            pred = float(qtr @ qtr - np.sum((qtr + Rj @ step) ** 2))  # decrease predicted by the linear model
            if improved_once and pred <= rtol * cost:
                # no relative decrease above rtol is possible to first order: the cost is at its floor
                return theta, cost, True, "converged: predicted relative cost decrease below tolerance"
            if perm is not None:
                step = _unpermute(step, perm)
            step = step / Dn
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
        SK iteration limit and relative pole-change tolerance. With ``refine`` SK also stops (converged) once
        it has settled enough for the refinement: relative changes of the true cost and of the poles below
        1 % (or of the cost below 1e-4), or a cost within ~1e-10 relative RMS of the data.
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
    W_std = W  # sqrt(2)/std when std is given (chi^2 weights, before known dynamics and weighting)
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
    sk_cost, half_data = cost_of, None
    if real and basis == "orthonormal":
        # real-arithmetic SK on the non-negative half (same iterates; each point with its full weight)
        half_data = (wz[keep] / scale, Gn, Wc[keep] * np.where(wz[keep] > 0, np.sqrt(2.0), 1.0)[:, None])

        def sk_cost(poles, R, D):
            Hm = _model_values(zn, poles, R, D)
            if criterion == "linear":
                e = Wn * (Hm - Gn)
            else:
                with np.errstate(divide="ignore", invalid="ignore"):
                    e = Wn * np.log(Hm / Gn)
                e = np.where(np.isfinite(e), e, 1e150)
            return half * float(np.sum(e.real**2 + e.imag**2))
    # with a refinement to follow, SK hands over once it has settled (relative cost and pole changes below
    # 1 %, or cost change below 1e-4) or its residual is already within ~1e-10 relative RMS of the data
    # (Gauss-Newton then converges in a step or two)
    small_cost = 1e6 * roundoff
    poles, history, converged, its, sk_res = _sk(z, Gc, Wc, order, n_num, basis, max_iter, sk_tol, proper, sk_cost, ip,
                                         roundoff, half=half_data, stagnation=_SK_HANDOFF if refine else 0.0,
                                         small_cost=small_cost)
    if poles is None:
        raise ValueError(f"order: SK iteration produced no finite set of {order} poles; try a lower order")
    if not converged:
        last = history[-1]["pole_change"] if history else np.nan
        warn(f"SK iteration did not converge in {max_iter} iterations (last relative pole change {last:.2e}); "
             "continuing from the iterate with the lowest true cost")
    if history and max(h["condition"] for h in history) > 1e13 and basis != "orthonormal":
        warn(f"SK matrix ill-conditioned with the {basis} basis (condition {max(h['condition'] for h in history):.1e})")
    par = _Param(poles, m, proper, real)
    pairs = None
    if real:
        sym = _symmetrize(poles, par.groups)
        unchanged = half_data is not None and np.array_equal(sym, poles)
        poles = sym
        pairs = _pairs_exact(poles)
    if real and unchanged:  # the residues of the best SK iterate (same poles, same half-data LS)
        R, D = sk_res
    elif pairs is not None:
        R, D = _residues_real(zn, Gn, Wc[keep] * np.where(wz[keep] > 0, np.sqrt(2.0), 1.0)[:, None], poles, proper,
                              pairs)
    else:
        R, D = _residues_ls(z, Gc, Wc, poles, proper)
    if not proper:
        D = np.zeros(m, complex)
    theta0 = par.theta_from(poles, R, D)
    r0, _ = _residual_and_jac(zn, Gn, Wn, par, theta0, criterion, want_jac=False)
    cost0 = half * float(r0 @ r0)
    theta, cost, refined, nls_msg = theta0, cost0, False, "not run"
    J = None
    last_jac = [None, None]
    if refine and cost0 <= 1e-4 * roundoff:
        nls_msg = "skipped: the SK residual is already at round-off (relative RMS < 1e-15)"
    elif refine:
        last_jac = [None, None]  # (theta, J) of the last Jacobian evaluation, reused if LM ends there

        def fj(t, want_jac=True):
            out = _residual_and_jac(zn, Gn, Wn, par, t, criterion, want_jac=want_jac)
            if want_jac:
                last_jac[:] = [np.array(t, copy=True), out[1]]
            return out
        try:
            if nls_method == "lm":
                x1, c1, ok, nls_msg = levenberg_marquardt(fj, theta0, cost_floor=1e-4 * roundoff,
                                                          blocks=par.channel_blocks(zn.size))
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
    if refine and last_jac[0] is not None and np.array_equal(last_jac[0], theta):
        J = last_jac[1]
    else:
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
        Wlin = W_std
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
            # covariance (J^T J)^+ (pseudo-inverse, relative cutoff 1e-13 on the eigenvalues); only the
            # diagonal of M cov M^T is needed: sum_k (M U)_ik^2 / lambda_k
            lam, U = np.linalg.eigh(J.T @ J)
            alam = np.abs(lam)
            keep = alam > 1e-13 * alam.max()
            inv = np.zeros_like(lam)
            inv[keep] = 1.0 / lam[keep]
            MU = par.M @ U if par.M is not None else U
            var = (MU * MU) @ inv
            if not has_std:
                var = var * (2 * cost / max(dof, 1))
            v_std = np.sqrt(np.abs(var))
            pole_std = (v_std[:order] + 1j * v_std[order : 2 * order]) * scale
        except np.linalg.LinAlgError:  # pragma: no cover
            pole_std = None
    return FitResult(
        model=model, order=order, cost=float(cost), chi2=chi2, dof=int(dof), chi2_per_dof=chi2_nu,
        rms_relative=rms_rel, sk_iterations=max(its, 0), sk_converged=converged, sk_history=history,
        refined=refined, nls_message=nls_msg, pole_std=pole_std, stability_changes=changes,
        messages=messages, basis=basis, criterion=criterion,
    )
