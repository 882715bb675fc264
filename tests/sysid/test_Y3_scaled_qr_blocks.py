"""The scaled block QR of the Levenberg-Marquardt refinement (kernels.qr_blocks with ``scale``).

Independent expectations: the triangular factor of ``J / scale`` (columns in the order ``perm``) has the Gram
matrix of that scaled Jacobian, ``R^T R = (J/s)_perm^T (J/s)_perm`` (numpy), and ``R x = -Q^T r`` is the
least-squares solution of ``(J/s) x = -r`` (scipy.linalg.lstsq on the dense matrix); the column scaling is an
elementwise division, so the factor of a matrix divided first is the same to the last bit.
"""

import numpy as np
import pytest
import scipy.linalg

from analysis.sysid.kernels import qr_blocks, unpermute


def _block_jacobian(rng, sizes, N, ns):
    """A Jacobian with channel blocks of the given column counts (rows of channel ``c``: ``2 N`` of them), shared
    columns at the end; a residual."""
    nt = sum(sizes) + ns
    J = np.zeros((2 * N * len(sizes), nt))
    parts, o = [], 0
    shared = np.arange(sum(sizes), nt)
    for c, k in enumerate(sizes):
        rows = np.arange(c, 2 * N * len(sizes), len(sizes))  # interleaved rows, as the fits' (point, channel) order
        cols = np.arange(o, o + k)
        J[np.ix_(rows, cols)] = rng.standard_normal((rows.size, k)) * np.geomspace(1.0, 1e3, k)
        parts.append((rows, cols))
        o += k
    J[:, shared] = rng.standard_normal((J.shape[0], ns)) * 1e-2
    return J, rng.standard_normal(J.shape[0]), (shared, parts)


@pytest.mark.parametrize("sizes", [[26] * 16, [6, 6, 6], [6, 4, 5]])
def test_scaled_factor_is_the_qr_of_the_scaled_jacobian(sizes):
    rng = np.random.default_rng(len(sizes))
    J, r, blocks = _block_jacobian(rng, sizes, 18, 24 if len(sizes) == 16 else 4)
    scale = np.sqrt(np.einsum("ij,ij->j", J, J))  # Marquardt's column norms, as the refinement
    Js = J / scale
    J_before = J.copy()
    R, qtr, perm = qr_blocks(J, r, blocks, scale=scale)
    assert np.array_equal(J, J_before)  # only read
    A = Js[:, perm]
    np.testing.assert_allclose(R.T @ R, A.T @ A, rtol=0, atol=1e-13 * np.abs(A.T @ A).max())
    x = unpermute(scipy.linalg.solve_triangular(R, -qtr), perm)
    ref = scipy.linalg.lstsq(Js, -r)[0]
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    # the same numbers as factorising the matrix divided first (the division is elementwise)
    R0, qtr0, perm0 = qr_blocks(np.asfortranarray(Js), r, blocks)
    assert np.array_equal(R, R0) and np.array_equal(qtr, qtr0) and np.array_equal(perm, perm0)


def test_scaled_dense_factor():
    rng = np.random.default_rng(7)
    J = rng.standard_normal((40, 9)) * np.geomspace(1e-3, 1e3, 9)
    r = rng.standard_normal(40)
    scale = np.sqrt(np.einsum("ij,ij->j", J, J))
    J_before = J.copy()
    R, qtr, perm = qr_blocks(J, r, None, scale=scale)
    assert perm is None and np.array_equal(J, J_before)
    x = scipy.linalg.solve_triangular(R, -qtr)
    np.testing.assert_allclose(x, scipy.linalg.lstsq(J / scale, -r)[0], rtol=1e-12)
