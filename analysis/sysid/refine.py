"""Nonlinear least-squares refinement of a pole-residue model (thesis App. D.1, D.3, step 4).

SK does not converge to the least-squares optimum of the true criterion (Whitfield 1987), so the fit
is refined over poles, residues and feedthrough: the residual of Eq. D.1/D.5 (``criterion="linear"``,
``r = W (G_hat - G)``) or of the log criterion Eq. D.6 (``r = W log(G_hat / G)``), minimised by
:func:`levenberg_marquardt` with the analytic Jacobian of :func:`residual_and_jacobian`.

:class:`PoleResidueParameters` maps the real parameter vector ``theta`` to (poles, residues,
feedthrough); for real systems it imposes the conjugate-pair structure found by :func:`pair_conjugates`.
"""

from __future__ import annotations

import functools
import logging
import math

import numpy as np

try:  # numpy >= 2: numpy.einsum without optimisation is this C function (its wrapper only forwards the operands)
    from numpy._core.multiarray import c_einsum as _c_einsum
except ImportError:  # numpy 1.x (pyproject allows >= 1.26): the public function, the same numbers
    _c_einsum = np.einsum

from analysis.sysid.kernels import _RCOND_QR, damped_blocks, damped_solve, lstsq, qr_blocks, qr_solve, unpermute

__all__ = [
    "PoleResidueParameters",
    "pair_conjugates",
    "symmetrize",
    "residual_and_jacobian",
    "residual_terms",
    "jacobian",
    "levenberg_marquardt",
]

log = logging.getLogger(__name__)

_LAM0 = 1e-12

#: largest pole magnitude (scaled Laplace variable: the data lie in ``|z| <= 1``) a refinement step may reach. A
#: superfluous pole can lower the cost all the way to infinity (its term tends to a constant, a second
#: feedthrough), the scaled steps then grow geometrically and the parameters overflow; beyond this bound the
#: pole's term is constant to 1e-8 over the band, so nothing is lost by stopping it there.
POLE_BOUND = 1e8


#: fewest parameters for which the damping trials of :func:`levenberg_marquardt` use the channel-block solve
#: (:func:`analysis.sysid.kernels.damped_solve`, one SVD per factorisation) rather than a dense QR of the damped
#: system per trial: below about this size the dense QR is the cheaper (measured, 1 thread, 2 trials per step)
BLOCK_SOLVE_MIN = 96


class PoleResidueParameters:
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
        groups = pair_conjugates(poles)
        cols = []
        nv = self.nv

        def ip(j):  # indices in v
            return j, n + j

        def ir(j, c):
            return 2 * n + j * m + c, 2 * n + n * m + j * m + c

        for g in groups:
            if len(g) == 1:
                j = g[0]
                col = np.zeros(nv)
                col[ip(j)[0]] = 1
                cols.append(col)
                for c in range(m):
                    col = np.zeros(nv)
                    col[ir(j, c)[0]] = 1
                    cols.append(col)
            else:
                j, k = g
                col = np.zeros(nv)
                col[ip(j)[0]] = 1
                col[ip(k)[0]] = 1
                cols.append(col)
                col = np.zeros(nv)
                col[ip(j)[1]] = 1
                col[ip(k)[1]] = -1
                cols.append(col)
                for c in range(m):
                    col = np.zeros(nv)
                    col[ir(j, c)[0]] = 1
                    col[ir(k, c)[0]] = 1
                    cols.append(col)
                    col = np.zeros(nv)
                    col[ir(j, c)[1]] = 1
                    col[ir(k, c)[1]] = -1
                    cols.append(col)
        if proper:
            for c in range(m):
                col = np.zeros(nv)
                col[2 * n + 2 * n * m + c] = 1
                cols.append(col)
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
        1 or i.

        Returns
        -------
        poles, residues, feedthrough : tuple of ndarray
            For the theta columns of each kind: ``(t, idx, chan, coef, idx2, coef2)`` - the column indices, the
            pole/residue index and channel of the first ``v`` entry, its complex coefficient (+-1 or +-i), and
            the index and coefficient of the second entry (coefficient 0 if there is none).
        nt : int
            Number of theta columns.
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

        Parameters
        ----------
        n_freq : int
            Number of data points ``N`` of the residual.

        Returns
        -------
        tuple or None
            ``(shared, [(rows_c, cols_c), ...])`` for :func:`analysis.sysid.kernels.qr_blocks`: the pole columns,
            and for each channel its residual rows and its residue and feedthrough columns; None for ``m = 1``.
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
        """Full real vector ``v = [Re p, Im p, Re R, Im R, Re D, Im D]`` of a model.

        Parameters
        ----------
        poles, R, D : ndarray, complex
            The model in the fitter's coordinates: poles ``(n,)``, residues ``(n, m)``, feedthrough ``(m,)``.

        Returns
        -------
        ndarray, shape (nv,), float
            ``nv = 2 n + 2 n m + 2 m``.
        """
        return np.concatenate([poles.real, poles.imag, R.real.ravel(), R.imag.ravel(), D.real, D.imag])

    def theta_from(self, poles, R, D):
        """Parameter vector ``theta`` of a model: the least-squares solution of ``M theta = v``.

        Parameters
        ----------
        poles, R, D : ndarray, complex
            As in :meth:`v_from`.

        Returns
        -------
        ndarray, shape (nt,), float
            ``v`` itself for a complex proper model; for a real model the conjugate-pair average.
        """
        v = self.v_from(poles, R, D)
        if self.M is None:
            return v
        if self._mtm is not None:  # orthogonal columns: the least-squares solution is a scaled projection
            return (self.M.T @ v) / self._mtm
        return np.linalg.lstsq(self.M, v, rcond=None)[0]

    def bounded(self, theta) -> bool:
        """True if every pole of ``theta`` is within :data:`POLE_BOUND` (the admissible set of the refinement).

        Parameters
        ----------
        theta : ndarray, shape (nt,)
            Parameters of a candidate refinement step.

        Returns
        -------
        bool
            Every ``|p| <= POLE_BOUND`` (scaled Laplace variable), ``p`` the poles of :meth:`unpack`.
        """
        n = self.n
        # the poles of unpack(theta) alone; the pole rows of M hold one entry +-1 each, so their products are exact
        v = theta[: 2 * n] if self.M is None else self.M[: 2 * n] @ theta
        return bool((np.abs(v[:n] + 1j * v[n : 2 * n]) <= POLE_BOUND).all())

    def unpack(self, theta):
        """Poles, residues and feedthrough of ``theta`` (``v = M theta``).

        Parameters
        ----------
        theta : ndarray, shape (nt,)
            Parameter vector.

        Returns
        -------
        poles, R, D : ndarray, complex
            Poles ``(n,)`` (scaled), residues ``(n, m)`` and feedthrough ``(m,)`` of the model.
        """
        v = theta if self.M is None else self.M @ theta
        n, m = self.n, self.m
        re, im = self._complex_parts()
        c = v[re] + 1j * v[im]  # the poles, residues and feedthrough at once (the same numbers, elementwise)
        return c[:n], c[n : n + n * m].reshape(n, m), c[n + n * m :]

    def _complex_parts(self):
        """Indices in ``v`` of the real and of the imaginary parts of ``[p, R.ravel(), D]`` (shared per shape)."""
        return _complex_parts(self.n, self.m)


@functools.lru_cache(maxsize=256)
def _complex_parts(n, m):
    """Read-only index arrays ``(re, im)`` of :meth:`PoleResidueParameters._complex_parts` for ``n`` poles and ``m``
    channels (built once per shape: the SK cost builds a new parametrisation at every iteration)."""
    o = 2 * n + 2 * n * m
    re = np.concatenate([np.arange(n), 2 * n + np.arange(n * m), o + np.arange(m)])
    im = np.concatenate([n + np.arange(n), 2 * n + n * m + np.arange(n * m), o + m + np.arange(m)])
    re.flags.writeable = False
    im.flags.writeable = False
    return re, im


def pair_conjugates(poles, rtol=1e-3):
    """Group poles into conjugate pairs (j, k) and real singletons (j,).

    Poles are visited in order of decreasing ``|Im p| / |p|``; each one is paired with the nearest
    unvisited pole to its conjugate (relative distance below ``rtol``, opposite sign of imaginary part).

    Parameters
    ----------
    poles : ndarray, shape (n,), complex
        Poles (any scaling).
    rtol : float
        Largest distance ``|p_k - conj(p_j)| / |p_j|`` of a pair.

    Returns
    -------
    list of tuple of int
        Index pairs ``(j, k)`` of conjugates and singletons ``(j,)`` (real or unpaired poles); each index once.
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


def symmetrize(poles, groups):
    """Poles made exactly conjugate-symmetric: pairs ``(j, k)`` of :func:`pair_conjugates` replaced by
    the mean of ``p_j`` and ``conj(p_k)`` and its conjugate, singletons by their real part (shape kept).

    Parameters
    ----------
    poles : ndarray, shape (n,), complex
        Poles, nearly conjugate-symmetric.
    groups : list of tuple of int
        Pairs and singletons of :func:`pair_conjugates`.

    Returns
    -------
    ndarray, shape (n,), complex
        A copy with exactly conjugate pairs and real singletons.
    """
    p = poles.copy()
    for g in groups:
        if len(g) == 1:
            p[g[0]] = p[g[0]].real
        else:
            j, k = g
            mid = 0.5 * (p[j] + np.conj(p[k]))
            p[j], p[k] = mid, np.conj(mid)
    return p


def residual_and_jacobian(z, G, W, par: PoleResidueParameters, theta, criterion, want_jac=True):
    """Real residual of the true criterion and its analytic Jacobian in ``theta``.

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Scaled Laplace variable of the data points.
    G, W : ndarray, shape (N, m)
        Data (complex) and residual weights (real, positive), channels as columns.
    par : PoleResidueParameters
    theta : ndarray, shape (par.nt,)
    criterion : {"linear", "log"}
        ``e = W (H - G)`` (Eq. D.1/D.5) or ``e = W log(H / G)`` (Eq. D.6); non-finite entries -> 1e150.
    want_jac : bool

    Returns
    -------
    r : ndarray, shape (2 N m,)
        ``[Re e, Im e]`` with rows ordered (point, channel).
    J : ndarray, shape (2 N m, par.nt) or None
    """
    r, terms = residual_terms(z, G, W, par, theta, criterion)
    return r, (jacobian(par, terms, criterion) if want_jac else None)


def residual_terms(z, G, W, par: PoleResidueParameters, theta, criterion):
    """The residual of :func:`residual_and_jacobian` and the terms its Jacobian is built from.

    Parameters
    ----------
    z, G, W, par, theta, criterion
        As in :func:`residual_and_jacobian`.

    Returns
    -------
    r : ndarray, shape (2 N m,)
        The residual ``[Re e, Im e]``.
    terms : tuple
        ``(R, Cz, scale)``: the residues (n, m), ``1 / (z - p_j)`` (N, n) and the derivative factor of the
        criterion (N, m) (``W``, or ``W / H`` for the log criterion), for :func:`jacobian`.
    """
    p, R, D = par.unpack(theta)
    Cz = 1.0 / (z[:, None] - p[None, :])  # (N, n)
    H = Cz @ R + D[None, :]  # (N, m)
    if criterion == "linear":
        e = W * (H - G)
        scale = W
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            e = W * np.log(H / G)
            scale = W / H
    finite = np.isfinite(e)
    if not finite.all():
        e = np.where(finite, e, 1e150)
    r = np.concatenate([e.real.ravel(), e.imag.ravel()])
    return r, (R, Cz, scale)


def jacobian(par: PoleResidueParameters, terms, criterion):
    """The Jacobian of :func:`residual_and_jacobian` from the terms of :func:`residual_terms`.

    Parameters
    ----------
    par : PoleResidueParameters
        The parametrisation.
    terms : tuple
        ``(R, Cz, scale)`` of :func:`residual_terms` at the same ``theta``.
    criterion : {"linear", "log"}
        The criterion.

    Returns
    -------
    ndarray, shape (2 N m, par.nt)
        Rows ``[Re, Im]`` of the derivatives, ordered (point, channel) as the residual.
    """
    R, Cz, scale = terms
    N, m = scale.shape
    if par.M is None and criterion == "linear":  # complex proper model: theta = v, the columns in closed form
        return _jacobian_complex_linear(Cz, R, scale)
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
    return J


def _jacobian_complex_linear(Cz, R, W):
    """Jacobian of the linear residual of a complex proper model (``theta = v``, no ``M``), shape (2 N m, nt).

    The derivatives of ``e = W (H - G)`` are ``W R_jc / (z - p_j)^2`` (pole ``j``), ``W / (z - p_j)`` (residue
    ``R_jc``) and ``W`` (feedthrough ``D_c``), times 1 for a real part of the parameter and ``i`` for an imaginary
    part; the real and imaginary parts of these products are written straight into the real Jacobian (the same
    numbers as the general construction of :func:`residual_and_jacobian`: a product with 1, i or 0 is exact).
    """
    N, n = Cz.shape
    m = W.shape[1]
    nt = 2 * n + 2 * n * m + 2 * m
    J = np.zeros((2, N, m, nt))
    Jp = ((Cz**2)[:, None, :] * R.T[None, :, :]) * W[:, :, None]  # (N, m, n): d e / d Re p_j
    J[0, :, :, :n] = Jp.real
    J[1, :, :, :n] = Jp.imag
    np.negative(Jp.imag, out=J[0, :, :, n : 2 * n])  # d e / d Im p_j = i Jp
    J[1, :, :, n : 2 * n] = Jp.real
    c = np.arange(m)
    cols = 2 * n + np.arange(n)[None, :] * m + c[:, None]  # (m, n): column of Re R_jc
    Cr = W[:, :, None] * Cz.real[:, None, :]  # (N, m, n): d e / d Re R_jc (channel c's rows only)
    Ci = W[:, :, None] * Cz.imag[:, None, :]
    Jr, Ji = J[0], J[1]  # (N, m, nt) each: the rows of the real and of the imaginary parts
    Jr[:, c[:, None], cols] = Cr
    Ji[:, c[:, None], cols] = Ci
    Jr[:, c[:, None], cols + n * m] = -Ci  # d e / d Im R_jc = i (Cr + i Ci)
    Ji[:, c[:, None], cols + n * m] = Cr
    o = 2 * n + 2 * n * m
    Jr[:, c, o + c] = W  # d e / d Re D_c
    Ji[:, c, o + m + c] = W  # d e / d Im D_c
    return J.reshape(2 * N * m, nt)


#: the sum of a 1-D array (``axis=None``: of every entry) as ``ndarray.sum`` forms it, without its Python wrapper
_add = np.add.reduce


def levenberg_marquardt(
    fun_jac, theta0, *, max_iter: int = 200, rtol: float = 1e-14, cost_floor: float = 0.0, blocks=None, admissible=None
):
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
        nonzero only in rows ``rows_c``), exploited in the QR factorisation (same steps, less work) and, from
        :data:`BLOCK_SOLVE_MIN` parameters on, in the damped solve of every trial
        (:func:`analysis.sysid.kernels.damped_solve`: the same step to round-off, a small fraction of the work).
    admissible : callable, optional
        ``admissible(theta) -> bool``; a trial step outside is rejected like one that raises the cost (the
        damping grows), e.g. :meth:`PoleResidueParameters.bounded`: no pole runs off to infinity.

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
        Dn = np.sqrt(_c_einsum("ij,ij->j", J, J))
        Dn[Dn == 0] = 1.0
        # one QR of the scaled Jacobian J / Dn per iteration (formed block by block with ``blocks``, else as one
        # Fortran-order copy LAPACK factorises in place); each damping value then costs a small solve
        Rj, qtr, perm = qr_blocks(J, r, blocks, scale=Dn)
        parts = None
        if blocks is not None and nt >= BLOCK_SOLVE_MIN:
            parts = damped_blocks(Rj, qtr, [c.size for _, c in blocks[1]])
        # (a sum is non-finite if an entry is; the entries of Rj are at most ~1, so a finite one never overflows)
        finite = parts is None and bool(np.isfinite(_add(Rj, axis=None) + _add(qtr)))
        accepted = False
        while lam < 1e12:
            step = _damped_step(Rj, qtr, lam, parts, diag, finite)
            pred = float(qtr @ qtr - _add((qtr + Rj @ step) ** 2))  # decrease predicted by the linear model
            if improved_once and pred <= rtol * cost:
                # no relative decrease above rtol is possible to first order: the cost is at its floor
                return theta, cost, True, "converged: predicted relative cost decrease below tolerance"
            if perm is not None:
                step = unpermute(step, perm)
            step = step / Dn
            t_new = theta + step
            r_new = fun_jac(t_new, want_jac=False)[0]
            c_new = float(r_new @ r_new)
            if np.isfinite(c_new) and c_new < cost and (admissible is None or admissible(t_new)):
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            msg = "converged: no step lowers the cost further" if improved_once else "no step lowers the cost"
            return theta, cost, improved_once or cost == 0, msg
        rel_dec = (cost - c_new) / max(cost, 1e-300)
        sd, td = step * Dn, theta * Dn  # (norms as numpy.linalg.norm forms them: sqrt(x . x))
        small_step = np.sqrt(sd.dot(sd)) <= rtol * max(np.sqrt(td.dot(td)), 1e-300)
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


def _damped_step(Rj, qtr, lam, parts, diag, finite=False):
    """The step ``argmin |Rj x + qtr|^2 + lam |x|^2`` of one damping trial (permuted columns).

    With the channel-block structure of :func:`analysis.sysid.kernels.qr_blocks` (``parts`` of
    :func:`analysis.sysid.kernels.damped_blocks`) the small per-block solve :func:`~analysis.sysid.kernels.damped_solve`;
    else the dense least-squares problem ``[Rj; sqrt(lam) I] x = [-qtr; 0]``.

    The dense problem's triangular factor ``R`` has ``R^T R = Rj^T Rj + lam I``: its smallest singular value is at
    least ``sqrt(lam)`` and, ``Rj`` being the factor of a Jacobian with unit column norms (Marquardt's scaling), its
    largest at most ``sqrt(nt + lam)``, so its 1-norm reciprocal condition (which LAPACK's estimate can only
    overrate) is at least ``sqrt(lam) / (nt sqrt(nt + lam))``. When that bound is 1000 times the threshold of
    :func:`analysis.sysid.kernels.lstsq` and ``Rj`` is finite (``finite``), :func:`lstsq` is certain to take its QR
    path, which :func:`~analysis.sysid.kernels.qr_solve` runs without the estimate (the same numbers).
    """
    if parts is not None:
        return damped_solve(parts, lam)
    nt = diag.size
    root = math.sqrt(lam)  # (correctly rounded, as numpy.sqrt)
    A, b = _damped_system(Rj, qtr, root)
    if finite and root / (nt * math.sqrt(nt + lam)) > 1e3 * _RCOND_QR:
        x = qr_solve(A, b)
        if x is not None:
            return x
        A, b = _damped_system(Rj, qtr, root)  # (LAPACK error: never seen) rebuilt for the checked solve
    return lstsq(A, b)


def _damped_system(Rj, qtr, root):
    """The dense damped system ``[Rj; root I] x = [-qtr; 0]`` of :func:`_damped_step`: ``A`` (2 nt, nt), Fortran order,
    and ``b`` (2 nt,); the diagonal ``root`` written through a strided view of ``A``'s memory (``A[nt + i, i]`` is the
    element ``nt + i (2 nt + 1)`` of the column-major buffer)."""
    nt = qtr.size
    A = np.zeros((2 * nt, nt), order="F")
    A[:nt] = Rj
    A.T.reshape(-1)[nt :: 2 * nt + 1] = root
    b = np.zeros(2 * nt)
    np.negative(qtr, out=b[:nt])
    return A, b
