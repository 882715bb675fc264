"""Small dense LAPACK kernels of the fitter (least squares, Householder QR, SVD).

The systems of the SK iteration and of the Levenberg-Marquardt refinement are small (tens to a few
hundred columns), so the LAPACK routines are called directly through :mod:`scipy.linalg.lapack` rather
than through the ``numpy.linalg`` / ``scipy.linalg`` wrappers, whose argument checking costs more than
the factorisation itself at these sizes.

* :func:`lstsq` - Householder QR least squares, falling back to the rank-revealing ``gelsy``; :func:`qr_solve`
  its QR path alone, for systems known to be well conditioned;
* :func:`householder`, :func:`r_factor` - QR without forming ``Q``;
* :func:`svd` - thin SVD by ``gesdd``;
* :func:`qr_blocks` - QR of a Jacobian with per-channel block structure (used by the refinement);
* :func:`damped_blocks`, :func:`damped_solve` - the damped (Levenberg-Marquardt) least-squares step on that
  block structure: one small QR per channel block and one for the pole columns instead of a dense QR.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg

try:  # the gufuncs behind numpy.linalg (a private module; where it is missing the public functions are used)
    from numpy.linalg import _umath_linalg
except ImportError:  # pragma: no cover - numpy without it
    _umath_linalg = None

__all__ = [
    "lstsq",
    "qr_solve",
    "householder",
    "r_factor",
    "svd",
    "svd_thin_complex",
    "eigvals_complex",
    "qr_blocks",
    "unpermute",
    "damped_blocks",
    "damped_solve",
]


def lstsq(A, B):
    """Least-squares solution of ``A X = B`` (``A`` tall with full column rank, real or complex).

    Householder QR (LAPACK ``geqrf``/``ormqr``/``trtrs``); if the triangular factor is ill-conditioned
    (estimated reciprocal condition below ``_RCOND_QR``) the rank-revealing ``gelsy`` with rank tolerance
    machine epsilon is used instead - the solver of ``scipy.linalg.lstsq(..., lapack_driver="gelsy")``.
    Both are called directly (these systems are small, so wrapper overhead matters). ``A`` and ``B`` may be
    overwritten.

    Parameters
    ----------
    A : ndarray, shape (M, n), real or complex
        Coefficient matrix, ``M >= n`` (a weighted partial-fraction or SK system).
    B : ndarray, shape (M,) or (M, k)
        Right-hand side(s).

    Returns
    -------
    ndarray, shape (n,) or (n, k)
        The least-squares solution ``X`` (the shape of ``B`` with ``n`` rows).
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
        qtb, _, info = mult(
            "L",
            "C" if cplx else "T",
            qr,
            tau,
            np.array(B, dtype=dt, order="F"),
            max(64 * B.shape[1], 1),
            overwrite_c=True,
        )
        if info == 0:
            x, info = getattr(lp, pre + "trtrs")(qr[:n, :n], qtb[:n], overwrite_b=True)
            if info != 0:
                x = None
    if x is None:  # (near) rank-deficient: column-pivoted QR with rank determination
        x = lstsq_gelsy(np.array(A, dtype=dt, order="F"), np.array(B, dtype=dt, order="F"))
    return x[:, 0] if vec else x


def qr_solve(A, b):
    """Least-squares solution of ``A x = b`` by Householder QR alone (``A`` real, tall, of full column rank).

    The QR path of :func:`lstsq` (LAPACK ``geqrf``/``ormqr``/``trtrs``, the same calls and so the same numbers)
    without its condition estimate and fallback: for systems whose conditioning is known to be far from the
    threshold :data:`_RCOND_QR` (the damped Levenberg-Marquardt system of
    :func:`analysis.sysid.refine.levenberg_marquardt`), and without copying ``A``.

    Parameters
    ----------
    A : ndarray, shape (M, n), float, Fortran order
        Coefficient matrix, ``M >= n`` (overwritten).
    b : ndarray, shape (M,), float
        Right-hand side (overwritten).

    Returns
    -------
    ndarray, shape (n,) or None
        The solution; None if LAPACK reports an error (the caller then uses :func:`lstsq`).
    """
    n = A.shape[1]
    lp = scipy.linalg.lapack
    qr, tau, _, info = lp.dgeqrf(A, lwork=max(64 * n, 1), overwrite_a=True)
    if info != 0:
        return None
    qtb, _, info = lp.dormqr("L", "T", qr, tau, b[:, None], 64, overwrite_c=True)
    if info != 0:
        return None
    x, info = lp.dtrtrs(qr[:n, :n], qtb[:n], overwrite_b=True)
    return x[:, 0] if info == 0 else None


def lstsq_gelsy(A, B):
    """``gelsy`` least squares with rank tolerance machine epsilon (``A``, ``B`` overwritten, 2-D).

    Parameters
    ----------
    A : ndarray, shape (M, n), Fortran order, float or complex
        Coefficient matrix (may be rank-deficient).
    B : ndarray, shape (M, k), Fortran order, same dtype
        Right-hand sides.

    Returns
    -------
    ndarray, shape (n, k)
        The minimum-norm least-squares solution on the numerical rank.
    """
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


def unpermute(x, perm):
    """Inverse of the column permutation ``perm``: ``y[perm] = x`` (``x`` shape (n,)).

    Parameters
    ----------
    x : ndarray, shape (n,)
        Values in the permuted order (a solution of :func:`qr_blocks`' system).
    perm : ndarray of int, shape (n,)
        The permutation (original column index of each permuted position).

    Returns
    -------
    ndarray, shape (n,)
        ``x`` in the original order.
    """
    y = np.empty_like(x)
    y[perm] = x
    return y


def householder(A, C):
    """Householder QR of the real ``A`` (overwritten); returns ``R`` (upper, ``min(m, n)`` rows) and ``Q_full^T C``.

    ``Q`` is never formed: LAPACK ``geqrf`` factorises and ``ormqr`` applies the reflectors to ``C``
    (shape (m, k), also overwritten), whose rows beyond ``n = A.shape[1]`` are the part of ``C`` orthogonal
    to the range of ``A``, in an orthonormal basis.

    Parameters
    ----------
    A : ndarray, shape (m, n), float, Fortran order
        Matrix to factorise (overwritten).
    C : ndarray, shape (m, k), float, Fortran order
        Columns to transform (overwritten).

    Returns
    -------
    R : ndarray, shape (min(m, n), n)
        Upper-triangular factor.
    QtC : ndarray, shape (m, k)
        ``Q_full^T C``.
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


def r_factor(A):
    """Upper-triangular factor ``R`` (``min(m, n)`` rows) of the Householder QR of the real ``A`` (``geqrf``).

    Parameters
    ----------
    A : ndarray, shape (m, n), float
        Matrix to factorise (not overwritten).

    Returns
    -------
    ndarray, shape (min(m, n), n)
        The triangular factor ``R`` (``A = Q R``).
    """
    n = A.shape[1]
    qr, _, _, info = scipy.linalg.lapack.dgeqrf(A, lwork=max(64 * n, 1))
    if info != 0:  # pragma: no cover - LAPACK argument errors only
        raise np.linalg.LinAlgError(f"geqrf failed (info {info})")
    k = min(n, A.shape[0])
    return qr[:k] * _upper(n)[:k]


def svd(A):
    """Thin SVD ``U, S, Vh`` of a small real matrix by LAPACK ``gesdd`` (as numpy.linalg.svd, less overhead).

    Parameters
    ----------
    A : ndarray, shape (m, n), float
        Matrix to decompose (overwritten).

    Returns
    -------
    U : ndarray, shape (m, k)
        Left singular vectors, ``k = min(m, n)``.
    S : ndarray, shape (k,)
        Singular values, descending.
    Vh : ndarray, shape (k, n)
        Right singular vectors (rows).

    Raises
    ------
    numpy.linalg.LinAlgError
        The SVD did not converge.
    """
    u, s, vt, info = scipy.linalg.lapack.dgesdd(A, compute_uv=1, full_matrices=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"SVD did not converge (gesdd info {info})")
    return u, s, vt


def svd_thin_complex(A):
    """Thin SVD ``U, S, Vh`` of a complex matrix: ``numpy.linalg.svd(A, full_matrices=False)`` without its wrapper.

    The gufunc that ``numpy.linalg.svd`` calls for a complex matrix (numpy's own LAPACK ``zgesdd``, the same
    signature), so the same numbers; what the wrapper adds (argument checks, type resolution, the error state that
    turns a non-convergence into an exception) costs a tenth of the decomposition at the SK iteration's sizes.

    Parameters
    ----------
    A : ndarray, shape (M, n), complex128
        Matrix to decompose (not overwritten).

    Returns
    -------
    U : ndarray, shape (M, k), complex
        Left singular vectors, ``k = min(M, n)``.
    S : ndarray, shape (k,), float
        Singular values, descending.
    Vh : ndarray, shape (k, n), complex
        Right singular vectors (rows).

    Raises
    ------
    numpy.linalg.LinAlgError
        The SVD did not converge (numpy fills the result with NaN), as ``numpy.linalg.svd`` raises it.
    """
    if _umath_linalg is None:
        return np.linalg.svd(A, full_matrices=False)
    with np.errstate(invalid="ignore"):  # a failure is reported by the NaN fill below, not as a warning
        u, s, vh = _umath_linalg.svd_s(A, signature="D->DdD")
    if np.isnan(s).any():
        raise np.linalg.LinAlgError("SVD did not converge")
    return u, s, vh


def eigvals_complex(M):
    """Eigenvalues of a complex square matrix: ``numpy.linalg.eigvals(M)`` without its wrapper.

    The gufunc that ``numpy.linalg.eigvals`` calls for a complex matrix (numpy's own LAPACK ``zgeev``, the same
    signature), so the same numbers, and the same two checks: finite entries first, then convergence.

    Parameters
    ----------
    M : ndarray, shape (n, n), complex128
        The matrix (the comrade matrix of the SK denominator; not overwritten).

    Returns
    -------
    ndarray, shape (n,), complex
        The eigenvalues, in LAPACK's order.

    Raises
    ------
    numpy.linalg.LinAlgError
        ``M`` has an infinite or NaN entry, or the eigenvalue iteration did not converge.
    """
    if not np.isfinite(_add(M, axis=None)) and not np.isfinite(M).all():
        raise np.linalg.LinAlgError("Array must not contain infs or NaNs")
    if _umath_linalg is None:
        return np.linalg.eigvals(M)
    with np.errstate(invalid="ignore"):  # a failure is reported by the NaN fill below, not as a warning
        w = _umath_linalg.eigvals(M, signature="D->D")
    if np.isnan(w).any():
        raise np.linalg.LinAlgError("Eigenvalues did not converge")
    return w


_add = np.add.reduce


def qr_blocks(Js, r, blocks, scale=None):
    """Triangular factor ``R`` and ``Q^T r`` of ``Js`` (columns permuted to ``perm``), using block structure.

    ``Js`` may be overwritten. With ``scale`` the matrix factorised is ``Js / scale`` (each column divided by its
    scale): with ``blocks`` only the blocks are divided, as they are gathered (the same numbers as dividing the
    whole matrix first, without the dense copy).

    ``blocks = (shared, [(rows_c, cols_c), ...])``: the row sets ``rows_c`` partition the rows and
    ``Js[rows_c, cols_d] = 0`` for ``d != c`` (per-channel residues), ``shared`` are the remaining (pole)
    columns. Each channel block is factorised on its own; applying its reflectors to the shared columns
    and the residual gives their coupling rows and, below them, the shared columns reduced to the
    orthogonal complement of the block (in an orthonormal basis). The stack of the reduced parts is
    factorised last: an exact QR of the permuted ``Js`` at a fraction of the work.

    Parameters
    ----------
    Js : ndarray, shape (n_rows, nt), float
        Scaled Jacobian of the refinement residual (overwritten).
    r : ndarray, shape (n_rows,), float
        The residual.
    blocks : tuple or None
        ``(shared, [(rows_c, cols_c), ...])`` as above (index arrays), or None for a plain QR of ``Js``.
    scale : ndarray, shape (nt,), optional
        Positive column scales (Marquardt's column norms); default 1.

    Returns
    -------
    R : ndarray, shape (nt, nt)
        Upper-triangular factor of the permuted ``Js``.
    qtr : ndarray, shape (nt,)
        The first ``nt`` entries of ``Q^T r``.
    perm : ndarray of int, shape (nt,), or None
        Column order of ``R`` (channel blocks, then the shared columns; :func:`unpermute` undoes it);
        None without ``blocks`` (no permutation).
    """
    if blocks is None:  # (Js is overwritten)
        nt = Js.shape[1]
        if scale is not None:
            A = np.empty(Js.shape, order="F")
            Js = np.divide(Js, scale, out=A)
        Rj, qtr = householder(np.asfortranarray(Js), np.array(r[:, None], order="F"))
        return Rj, qtr[:nt, 0], None
    shared, parts = blocks
    nt = Js.shape[1]
    ns = shared.size
    Rf = np.zeros((nt, nt))
    u = np.zeros(nt)
    S_red = []
    o = 0
    for A, C in _scaled_blocks(Js, r, shared, parts, scale):
        k = A.shape[1]
        Rc, QtC = householder(A, C)
        Rf[o : o + k, o : o + k] = Rc
        Rf[o : o + k, nt - ns :] = QtC[:k, :ns]
        u[o : o + k] = QtC[:k, ns]
        S_red.append(QtC[k:])
        o += k
    red = np.vstack(S_red)
    Rs, qtr = householder(np.asfortranarray(red[:, :ns]), np.asfortranarray(red[:, ns:]))
    Rf[o:, o:] = Rs
    u[o:] = qtr[:ns, 0]
    perm = np.concatenate([c for _, c in parts] + [shared])
    return Rf, u, perm


def _scaled_blocks(J, r, shared, parts, scale):
    """Per channel block ``(A_c, C_c)``: ``A_c = J[rows_c][:, cols_c] / scale[cols_c]`` and ``C_c = [J[rows_c][:,
    shared] / scale[shared], r[rows_c]]``, both Fortran-ordered (factorised in place); ``scale`` None: 1.

    Blocks of equal shape (every common-denominator fit) are gathered and divided together, each one a Fortran view
    of one array; the division is elementwise, so the numbers are those of dividing the whole matrix first.
    """
    rows_l, cols_l = [p[0] for p in parts], [p[1] for p in parts]
    if len({x.size for x in rows_l}) == 1 and len({x.size for x in cols_l}) == 1:
        rr, cc = np.stack(rows_l), np.stack(cols_l)  # (m, n_rows_c), (m, k)
        m, nr, k, ns = rr.shape[0], rr.shape[1], cc.shape[1], shared.size
        A = np.empty((m, k, nr))  # A[c].T: the (nr, k) block of channel c, Fortran-ordered
        C = np.empty((m, ns + 1, nr))
        _divide_into(J[rr[:, :, None], cc[:, None, :]], None if scale is None else scale[cc][:, None, :], A)
        _divide_into(J[rr[:, :, None], shared[None, None, :]], None if scale is None else scale[shared], C[:, :ns])
        C[:, ns] = r[rr]
        return [(A[c].T, C[c].T) for c in range(m)]
    out = []
    for rows, cols in parts:
        A = np.empty((rows.size, cols.size), order="F")
        C = np.empty((rows.size, shared.size + 1), order="F")
        _divide_into(J[rows[:, None], cols[None, :]], None if scale is None else scale[cols], A.T[None])
        _divide_into(J[rows[:, None], shared[None, :]], None if scale is None else scale[shared], C[:, :-1].T[None])
        C[:, -1] = r[rows]
        out.append((A, C))
    return out


def _divide_into(block, scale, out):
    """``out`` (m, ncols, nrows) ``= (block / scale)`` transposed per channel; ``block`` (m, nrows, ncols) or 2-D."""
    target = np.swapaxes(out, -1, -2)
    if block.ndim == 2:
        block = block[None]
    if scale is None:
        target[...] = block
    else:
        np.divide(block, scale, out=target)


def damped_blocks(R, qtr, sizes):
    """What :func:`damped_solve` needs of the block-arrow triangular factor of :func:`qr_blocks` (once per factor).

    Each channel block ``R_c`` is decomposed ``R_c = U_c S_c V_c^T`` (SVD), and its coupling to the shared
    columns and its right-hand side rotated by ``U_c^T``, so that every damping value then costs only a small
    least-squares problem in the shared columns.

    Parameters
    ----------
    R : ndarray, shape (nt, nt)
        Upper-triangular factor of :func:`qr_blocks` with ``blocks``: channel blocks of ``k`` columns each on the
        diagonal, their coupling to the last ``ns = nt - len(sizes) k`` (shared, pole) columns, and the
        triangular factor of the shared columns; zero elsewhere.
    qtr : ndarray, shape (nt,)
        The first ``nt`` entries of ``Q^T r``.
    sizes : sequence of int
        Columns of each channel block (all equal).

    Returns
    -------
    tuple or None
        ``(S, Vt, C, u, Rs, us)``: singular values (m, k) and right singular vectors (rows, (m, k, k)) of the
        channel blocks, the rotated couplings ``U_c^T C_c`` (m, k, ns) and right-hand sides ``U_c^T u_c`` (m, k),
        the shared factor (ns, ns) and its right-hand side (ns,); None if the block sizes differ or an SVD fails.
    """
    m = len(sizes)
    if m == 0 or any(k != sizes[0] for k in sizes):
        return None
    k = int(sizes[0])
    nt = R.shape[1]
    o = m * k
    ix = np.arange(m)[:, None] * k + np.arange(k)[None, :]  # (m, k): rows (= columns) of each block
    try:
        U, S, Vt = np.linalg.svd(R[ix[:, :, None], ix[:, None, :]])
    except np.linalg.LinAlgError:  # pragma: no cover - the caller falls back to the dense solve
        return None
    Ut = np.swapaxes(U, 1, 2)
    return S, Vt, Ut @ R[ix, o:], np.einsum("mij,mj->mi", Ut, qtr[ix]), R[o:nt, o:], qtr[o:]


def damped_solve(parts, lam):
    """Levenberg-Marquardt step ``x = argmin |R x + qtr|^2 + lam |x|^2`` on the block structure of :func:`qr_blocks`.

    The same least-squares problem as the dense ``[R; sqrt(lam) I] x = [-qtr; 0]``. A channel block's own
    unknowns ``y_c = V_c^T x_c`` minimise ``|S_c y_c + w_c|^2 + lam |y_c|^2`` with ``w_c = U_c^T (C_c x_s + u_c)``,
    so ``y_c = -S_c w_c / (S_c^2 + lam)`` and the block leaves ``|f_c w_c|^2``, ``f_c = sqrt(lam / (S_c^2 + lam))``,
    to the problem in the shared unknowns ``x_s``: one least-squares solve of ``[f_c U_c^T C_c; R_s;
    sqrt(lam) I] x_s = -[f_c U_c^T u_c; u_s; 0]``, then the blocks back-substituted. Equal to the dense solution to
    round-off, at a small fraction of the work for many channels.

    Parameters
    ----------
    parts : tuple
        ``(S, Vt, C, u, Rs, us)`` of :func:`damped_blocks`.
    lam : float
        Damping ``lam > 0`` (the Marquardt parameter of the scaled problem).

    Returns
    -------
    ndarray, shape (nt,)
        The step, in the column order of the triangular factor (channel blocks, then the shared columns).
    """
    S, Vt, C, u, Rs, us = parts
    m, k = S.shape
    ns = Rs.shape[0]
    d = S * S + lam
    f = np.sqrt(lam / d)
    A = np.zeros((m * k + 2 * ns, ns), order="F")
    A[: m * k] = (f[:, :, None] * C).reshape(m * k, ns)
    A[m * k : m * k + ns] = Rs
    A[m * k + ns + np.arange(ns), np.arange(ns)] = np.sqrt(lam)
    b = np.zeros(m * k + 2 * ns)
    b[: m * k] = -(f * u).ravel()
    b[m * k : m * k + ns] = -us
    xs = lstsq(A, b)
    y = -S * (C @ xs + u) / d  # (m, k)
    xb = np.einsum("mji,mj->mi", Vt, y)  # x_c = V_c y_c
    return np.concatenate([xb.ravel(), xs])
