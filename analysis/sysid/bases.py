"""Polynomial bases of the SK iteration (thesis App. D.2, Fig. D.1).

* :func:`arnoldi` / :func:`arnoldi_real` - polynomials orthonormal for the current SK weights on the data
  points (weighted Arnoldi / Stieltjes process; the vector orthogonal polynomials that re-orthonormalise
  the Chebyshev basis of App. D.2 against the changing weights), in complex arithmetic or, for real
  systems, in real arithmetic on the non-negative half of the data;
* :func:`comrade_roots` - roots of a polynomial given in such a basis (eigenvalues of the comrade
  matrix, never the roots of an expanded polynomial);
* :func:`basis_values` / :func:`fixed_roots` - the fixed Chebyshev and monomial bases (kept for comparison).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.polynomial import chebyshev as npcheb

from analysis.sysid.kernels import eigvals_complex

__all__ = [
    "BASES",
    "arnoldi",
    "arnoldi_rows",
    "arnoldi_real",
    "orthogonalize",
    "comrade_roots",
    "basis_values",
    "fixed_roots",
]

BASES = ("orthonormal", "chebyshev", "monomial")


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
        Highest polynomial degree (the denominator or numerator order).

    Returns
    -------
    Q : ndarray, shape (N, degree + 1)
        Weighted values ``d_k q_j(z_k)``; orthonormal columns.
    H : ndarray, shape (degree + 1, degree)
        Hessenberg recurrence ``z q_j = sum_i H[i, j] q_i``.
    """
    Qr, _, Ht = arnoldi_rows(z, d, degree)
    return Qr.T, Ht.T


def arnoldi_rows(z: np.ndarray, d: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`arnoldi` with the basis as rows, and their conjugates (which the process forms anyway).

    Parameters
    ----------
    z, d, degree
        As in :func:`arnoldi`.

    Returns
    -------
    Qr : ndarray, shape (degree + 1, N), complex
        ``Q.T`` of :func:`arnoldi` (C order; ``Qr.T`` is :func:`arnoldi`'s ``Q``).
    Qc : ndarray, shape (degree + 1, N), complex
        ``Qr.conj()``: the rows that project onto the basis (``Qc @ x = Q^H x``).
    Ht : ndarray, shape (degree, degree + 1), complex
        ``H.T`` of :func:`arnoldi`.
    """
    N = z.size
    Qr = np.empty((degree + 1, N), complex)  # rows = basis vectors (contiguous)
    Qc = np.empty((degree + 1, N), complex)  # their conjugates
    Ht = np.zeros((degree, degree + 1), complex)  # H transposed (contiguous coefficients of each step)
    x = d.ravel(order="K")  # numpy.linalg.norm of a real vector, as it forms it, without its checks
    Qr[0] = d / (np.sqrt(x.dot(x)) if x.dtype.kind == "f" else np.linalg.norm(d))
    Qc[0] = Qr[0].conj()
    v = np.empty(N, complex)
    for j in range(degree):
        np.multiply(z, Qr[j], out=v)
        nv = orthogonalize(Qr[: j + 1], Qc[: j + 1], v, Ht[j, : j + 1])
        Ht[j, j + 1] = nv
        np.multiply(v, 1.0 / nv, out=Qr[j + 1])
        np.conjugate(Qr[j + 1], out=Qc[j + 1])
    return Qr, Qc, Ht


_DGKS = 0.5  # squared Daniel-Gragg-Kaufman-Stewart threshold (eta = 1/sqrt(2)) for a second Gram-Schmidt pass


def orthogonalize(Qj, Qh, v, h):
    """Orthogonalise ``v`` in place against the orthonormal rows of ``Qj`` (``Qh``: their conjugates, or
    ``Qj`` itself if real); the coefficients go into ``h``.

    Classical Gram-Schmidt with a conditional second pass (DGKS criterion): the pass is repeated only
    if it removed more than half of ``|v|^2``, i.e. when cancellation may have left ``v`` with a
    component along ``Qj`` above round-off ("twice is enough").

    Parameters
    ----------
    Qj : ndarray, shape (j, L)
        Orthonormal rows (weighted basis values; ``L = N`` complex, or ``2 N`` stacked real and imaginary parts).
    Qh : ndarray, shape (j, L)
        Their complex conjugates (``Qj`` itself for real rows).
    v : ndarray, shape (L,)
        Vector to orthogonalise; overwritten by the result.
    h : ndarray, shape (j,)
        Output: the Gram-Schmidt coefficients (a column of the Hessenberg recurrence ``H``).

    Returns
    -------
    float
        Euclidean norm of the orthogonalised ``v`` (the subdiagonal entry of ``H``).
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

    Parameters
    ----------
    H : ndarray, shape (n + 1, n), complex or real
        Hessenberg recurrence of the basis (:func:`arnoldi`, :func:`arnoldi_real`).
    c : ndarray, shape (n + 1,)
        Coefficients of ``p`` in the basis ``q_0..q_n`` (the SK denominator ``a``, Eq. D.9).

    Returns
    -------
    ndarray, shape (n,), complex
        Roots of ``p`` in the scaled Laplace variable ``z`` (the poles of the SK iterate).

    Raises
    ------
    numpy.linalg.LinAlgError
        The eigenvalue iteration did not converge.
    """
    n = H.shape[1]
    M = np.array(H[:n, :n], order="F")
    M[:, n - 1] -= (H[n, n - 1] / c[n]) * c[:n]
    if np.iscomplexobj(M):
        return eigvals_complex(M)  # numpy.linalg.eigvals' own gufunc
    wr, wi, _, _, info = scipy.linalg.lapack.dgeev(M, compute_vl=0, compute_vr=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"eigenvalues did not converge (geev info {info})")
    return wr + 1j * wi


def basis_values(z: np.ndarray, degree: int, basis: str) -> np.ndarray:
    """Unweighted values of the fixed bases, shape (N, degree + 1): ``z^j`` or ``T_j(z / i)``.

    Parameters
    ----------
    z : ndarray, shape (N,), complex
        Nodes (scaled Laplace variable ``i omega / omega_max`` on the data).
    degree : int
        Highest degree.
    basis : {"monomial", "chebyshev"}
        The standard powers of Fig. D.1 or the Chebyshev polynomials of Fig. D.2 in ``omega / omega_max``.

    Returns
    -------
    ndarray, shape (N, degree + 1), complex
        Column ``j`` is ``z^j`` or ``T_j(z / i)`` at the nodes.
    """
    if basis == "monomial":
        return np.vander(z, degree + 1, increasing=True)
    x = z / 1j
    return npcheb.chebvander(x, degree)


def fixed_roots(c: np.ndarray, basis: str) -> np.ndarray:
    """Roots of ``p = sum_j c_j b_j`` in a fixed basis (``"monomial"``: ``z^j``; ``"chebyshev"``: ``T_j(z/i)``).

    Parameters
    ----------
    c : ndarray, shape (degree + 1,), complex
        Coefficients (trailing zeros are dropped).
    basis : {"monomial", "chebyshev"}
        The basis ``c`` is expressed in.

    Returns
    -------
    ndarray, shape (degree,), complex
        Roots in the scaled Laplace variable ``z``.
    """
    c = np.trim_zeros(c, "b")
    if basis == "monomial":
        return np.roots(c[::-1])
    return 1j * npcheb.chebroots(c)


def arnoldi_real(x: np.ndarray, d: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted Arnoldi for a conjugate-symmetric node set ``z = +-i x``, in real arithmetic on ``x >= 0``.

    For real-coefficient polynomials the inner product over the mirrored nodes is
    ``sum_k d_k^2 Re(p(z_k) conj(q(z_k)))`` over the non-negative half, i.e. the real dot product of the
    stacked ``[Re; Im]`` values, so the recurrence ``H`` is real and the work is a quarter of the complex
    process on the mirrored nodes. Several weight vectors are processed in one call (Gram-Schmidt with
    the conditional second pass of :func:`orthogonalize`).

    Parameters
    ----------
    x : ndarray, shape (N,)
        Non-negative scaled frequencies (``z = i x``).
    d : ndarray, shape (k, N)
        ``k`` positive weight vectors.
    degree : int
        Highest polynomial degree.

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
            nv = orthogonalize(Qi[: j + 1], Qi[: j + 1], v, Hi[j, : j + 1])
            Hi[j, j + 1] = nv
            np.multiply(v, 1.0 / nv, out=Qi[j + 1])
    return Q, Ht.transpose(0, 2, 1)
