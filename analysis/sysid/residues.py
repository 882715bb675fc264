"""Residues and feedthrough of a pole-residue model for fixed poles (thesis App. D.3, step 3).

For given poles ``p_j`` the model ``G_c(z) = D_c + sum_j R_jc / (z - p_j)`` is linear in the residues and
the feedthrough, which follow from weighted linear least squares per channel ``c`` (columns of ``G``):
:func:`residues_complex` for complex models, :func:`residues_real` for real (conjugate-symmetric) ones
on the non-negative half of the data in real arithmetic.

Shapes: ``z`` (N,) scaled Laplace variable, ``G`` and ``W`` (N, m) data and residual weights with the
``m = n_out * n_in`` channels as columns, ``poles`` (n,); residues (n, m), feedthrough (m,).
"""

from __future__ import annotations

import numpy as np

from analysis.sysid.kernels import lstsq

__all__ = ["residues_complex", "residues_real", "conjugate_pairs_exact", "model_values"]


def residues_complex(z, G, W, poles, proper):
    """Residues (n, m) and feedthrough (m,) for fixed poles, weighted linear LS per channel.

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Scaled Laplace variable of the data points.
    G, W : ndarray, shape (N, m)
        Data (complex) and residual weights (positive) of the ``m`` channels.
    poles : ndarray, shape (n,), complex
        Fixed poles, scaled.
    proper : bool
        Fit a feedthrough ``D`` too (else ``D = 0``).

    Returns
    -------
    R : ndarray, shape (n, m), complex
        Residues.
    D : ndarray, shape (m,), complex
        Feedthrough (zeros if not ``proper``).
    """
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
        x = lstsq(A / sc, W[:, c] * G[:, c]) / sc
        R[:, c] = x[: poles.size]
        if proper:
            D[c] = x[-1]
    return R, D


def conjugate_pairs_exact(poles):
    """Conjugate structure of an exactly conjugate-symmetric pole set (eigenvalues of a real matrix).

    Parameters
    ----------
    poles : ndarray, shape (n,), complex
        The poles (scaled Laplace variable).

    Returns
    -------
    (ir, ip, partner) or None
        Indices of the real poles, of the poles with positive imaginary part and of their conjugate
        partners; ``None`` if the set is not exactly conjugate-symmetric.
    """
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
        partner.size and np.max(np.abs(poles[partner] - np.conj(poles[ip]))) > 1e-12 * np.max(np.abs(poles))
    ):
        return None
    return ir, ip, partner


def residues_real(z, G, W, poles, proper, pairs):
    """Residues (n, m) and feedthrough (m,) of a real model for conjugate-symmetric ``poles``.

    Weighted linear LS on the non-negative half of the data with real coefficients (stacked real and
    imaginary parts): the same solution as the complex LS on the mirrored data, at a quarter of the work.

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Scaled Laplace variable of the non-negative half of the data (``z = i x``, ``x >= 0``).
    G, W : ndarray, shape (N, m)
        Data (complex) and residual weights (positive) on that half.
    poles : ndarray, shape (n,), complex
        Conjugate-symmetric poles, scaled.
    proper : bool
        Fit a (real) feedthrough ``D`` too.
    pairs : tuple of ndarray
        ``(ir, ip, partner)`` of :func:`conjugate_pairs_exact`: indices of the real poles, of the poles with
        positive imaginary part and of their partners.

    Returns
    -------
    R : ndarray, shape (n, m), complex
        Residues, conjugate for conjugate poles.
    D : ndarray, shape (m,), complex
        Feedthrough (real values; zeros if not ``proper``).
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
        x = lstsq(A, rhs) / sc[:, None]
        al, be = x[nr : nr + npair], x[nr + npair : nr + 2 * npair]
        R[ir, cs] = x[:nr]
        R[ip, cs] = al + 1j * be
        R[partner, cs] = al - 1j * be
        if proper:
            D[cs] = x[-1]
    return R, D


def model_values(z, poles, R, D):
    """Model values ``G(z) = sum_j R_j / (z - p_j) + D``, shape (N, m), at the nodes ``z`` (N,).

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Nodes (scaled Laplace variable).
    poles, R, D : ndarray, complex
        Poles ``(n,)`` (scaled), residues ``(n, m)`` and feedthrough ``(m,)`` of the model.

    Returns
    -------
    ndarray, shape (N, m), complex
        ``G`` of each channel at the nodes.
    """
    return (1.0 / (z[:, None] - poles[None, :])) @ R + D[None, :]
