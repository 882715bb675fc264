"""The fitter's shortcuts past numpy's wrappers give numpy's numbers bit for bit.

Plain references kept here: ``numpy.linalg.svd(A, full_matrices=False)`` and ``numpy.linalg.eigvals`` (the wrappers
whose gufuncs :func:`analysis.sysid.kernels.svd_thin_complex` and :func:`analysis.sysid.kernels.eigvals_complex` call),
the index arrays :meth:`PoleResidueParameters._complex_parts` built per instance as before, ``ndarray.sum`` (the
reduction behind the LM loop's ``np.add.reduce``) and the damped system ``[Rj; sqrt(lam) I]`` assembled with zeros and
fancy-indexed diagonal as before.
"""

import numpy as np
import pytest

from analysis.sysid import refine
from analysis.sysid.bases import arnoldi, arnoldi_rows, comrade_roots
from analysis.sysid.kernels import eigvals_complex, svd_thin_complex
from analysis.sysid.refine import PoleResidueParameters


def _same(a, b):
    """Equal bit for bit (values, dtype and shape)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("shape", [(90, 13), (120, 2), (40, 7), (13, 13)])
def test_svd_thin_complex_is_numpy_svd(shape):
    rng = np.random.default_rng(sum(shape))
    A = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
    ref = np.linalg.svd(A, full_matrices=False)
    got = svd_thin_complex(A)
    assert all(_same(x, y) for x, y in zip(got, ref))


def test_svd_thin_complex_raises_as_numpy_on_nan():
    A = np.ones((6, 3), complex)
    A[2, 1] = np.nan
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.svd(A, full_matrices=False)
    with pytest.raises(np.linalg.LinAlgError):
        svd_thin_complex(A)


@pytest.mark.parametrize("n", [1, 2, 5, 12])
def test_eigvals_complex_is_numpy_eigvals(n):
    rng = np.random.default_rng(n)
    M = np.asfortranarray(rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))
    assert _same(eigvals_complex(M), np.linalg.eigvals(M))


def test_eigvals_complex_rejects_non_finite_as_numpy():
    M = np.eye(3, dtype=complex)
    M[1, 2] = np.inf
    with pytest.raises(np.linalg.LinAlgError, match="infs or NaNs"):
        np.linalg.eigvals(M)
    with pytest.raises(np.linalg.LinAlgError, match="infs or NaNs"):
        eigvals_complex(M)


def test_comrade_roots_complex_is_numpy_eigvals_of_the_comrade_matrix():
    rng = np.random.default_rng(3)
    n = 8
    H = rng.standard_normal((n + 1, n)) + 1j * rng.standard_normal((n + 1, n))
    c = rng.standard_normal(n + 1) + 1j * rng.standard_normal(n + 1)
    M = np.array(H[:n, :n], order="F")
    M[:, n - 1] -= (H[n, n - 1] / c[n]) * c[:n]
    assert _same(comrade_roots(H, c), np.linalg.eigvals(M))


def _parts_as_before(n, m):
    """The index arrays as each parametrisation built them for itself."""
    o = 2 * n + 2 * n * m
    re = np.concatenate([np.arange(n), 2 * n + np.arange(n * m), o + np.arange(m)])
    im = np.concatenate([n + np.arange(n), 2 * n + n * m + np.arange(n * m), o + m + np.arange(m)])
    return re, im


@pytest.mark.parametrize("n, m", [(1, 1), (6, 1), (4, 3)])
def test_complex_parts_shared_per_shape(n, m):
    rng = np.random.default_rng(n + m)
    p = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    a, b = PoleResidueParameters(p, m, True, False), PoleResidueParameters(p, m, True, False)
    for x, y in zip(a._complex_parts(), _parts_as_before(n, m)):
        assert _same(x, y)
        assert not x.flags.writeable
    assert a._complex_parts()[0] is b._complex_parts()[0]
    R = rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))
    D = rng.standard_normal(m) + 1j * rng.standard_normal(m)
    v = a.theta_from(p, R, D)
    re, im = _parts_as_before(n, m)
    c = v[re] + 1j * v[im]
    got = a.unpack(v)
    assert _same(got[0], c[:n]) and _same(got[1], c[n : n + n * m].reshape(n, m)) and _same(got[2], c[n + n * m :])


@pytest.mark.parametrize("shape", [(50,), (7, 9), (1000,)])
def test_add_reduce_is_ndarray_sum(shape):
    x = np.random.default_rng(1).standard_normal(shape) * 1e3
    assert _same(refine._add(x, axis=None), x.sum())
    if len(shape) == 1:
        assert _same(refine._add(x), x.sum())


@pytest.mark.parametrize("nt", [1, 4, 50])
def test_damped_system_as_before(nt):
    rng = np.random.default_rng(nt)
    Rj = np.triu(rng.standard_normal((nt, nt)))
    qtr = rng.standard_normal(nt)
    lam = 1e-3
    diag = np.arange(nt)
    A0 = np.zeros((2 * nt, nt), order="F")
    A0[:nt] = Rj
    A0[nt + diag, diag] = np.sqrt(lam)
    b0 = np.zeros(2 * nt)
    np.negative(qtr, out=b0[:nt])
    A, b = refine._damped_system(Rj, qtr, float(np.sqrt(lam)))
    assert _same(A, A0) and A.flags.f_contiguous and _same(b, b0)
    step = refine._damped_step(Rj, qtr, lam, None, diag, True)
    assert _same(step, refine.lstsq(A0, b0))


@pytest.mark.parametrize("N, degree", [(90, 12), (30, 1), (120, 5)])
def test_arnoldi_rows_are_arnoldi_and_its_conjugates(N, degree):
    rng = np.random.default_rng(N + degree)
    z = 1j * np.sort(rng.uniform(-1.0, 1.0, N))
    d = np.exp(rng.standard_normal(N))
    Q, H = arnoldi(z, d, degree)
    Qr, Qc, Ht = arnoldi_rows(z, d, degree)
    assert _same(Qr.T, Q) and Qr.T.strides == Q.strides and _same(Ht.T, H)
    ref = Q.conj().T  # what the SK solve formed for the projection before
    assert _same(Qc, ref) and Qc.strides == ref.strides
    A = rng.standard_normal((N, 4)) + 1j * rng.standard_normal((N, 4))
    assert _same(Q @ (Qc @ A), Q @ (ref @ A))


@pytest.mark.parametrize("N", [1, 90, 241])
def test_mean_and_einsum_shortcuts(N):
    rng = np.random.default_rng(N)
    a = rng.standard_normal(N) + 1j * rng.standard_normal(N)
    x = np.abs(a) ** 2
    assert _same(np.add.reduce(x) / a.size, np.mean(x))
    J = rng.standard_normal((N, 7))
    assert _same(refine._c_einsum("ij,ij->j", J, J), np.einsum("ij,ij->j", J, J))


def test_without_numpys_private_gufuncs_the_public_functions_are_used(monkeypatch):
    """Where ``numpy.linalg._umath_linalg`` is missing (the kernels then fall back), the same numbers come out."""
    from analysis.sysid import kernels

    rng = np.random.default_rng(11)
    A = rng.standard_normal((30, 7)) + 1j * rng.standard_normal((30, 7))
    M = rng.standard_normal((9, 9)) + 1j * rng.standard_normal((9, 9))
    fast_svd, fast_eig = svd_thin_complex(A), eigvals_complex(M)
    monkeypatch.setattr(kernels, "_umath_linalg", None)
    for fast, plain in zip(fast_svd, kernels.svd_thin_complex(A)):
        assert fast.tobytes() == plain.tobytes()
    assert fast_eig.tobytes() == kernels.eigvals_complex(M).tobytes()
