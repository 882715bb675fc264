"""Weighted Arnoldi basis and comrade-matrix roots against analytic truths; the fixed bases still work."""

import numpy as np
import pytest

from analysis.sysid import fit_frd
from analysis.sysid.figures import basis_condition, basis_similarity
from analysis.sysid.fit import arnoldi, comrade_roots


def test_arnoldi_orthonormal_and_recurrence():
    rng = np.random.default_rng(801)
    z = 1j * np.sort(rng.uniform(-1, 1, 200))
    d = rng.uniform(0.1, 10, 200)
    Q, H = arnoldi(z, d, 12)
    np.testing.assert_allclose(Q.conj().T @ Q, np.eye(13), atol=1e-12)
    np.testing.assert_allclose(z[:, None] * Q[:, :12], Q @ H, atol=1e-12)


def test_comrade_roots_of_known_polynomial():
    """Expand p(z) = prod (z - r_k) in the Arnoldi basis by least squares; the comrade roots are r_k."""
    rng = np.random.default_rng(802)
    z = 1j * np.linspace(-1, 1, 300)
    d = np.ones(300)
    roots = rng.uniform(-0.5, 0.5, 8) + 1j * rng.uniform(-0.9, 0.9, 8)
    Q, H = arnoldi(z, d, 8)
    p = np.prod(z[:, None] - roots[None, :], axis=1)
    c = np.linalg.lstsq(Q, d * p, rcond=None)[0]
    found = comrade_roots(H, c)
    for r in roots:
        assert np.min(np.abs(found - r)) < 1e-10


@pytest.mark.parametrize("basis", ["monomial", "chebyshev", "orthonormal"])
def test_fixed_bases_low_order(basis):
    """All three bases identify a well-conditioned 4th-order system (s = i omega, omega in [0.1, 3])."""
    w = np.linspace(0.1, 3, 80)
    s = 1j * w
    g = 1 / ((s**2 + 0.2 * s + 1) * (s**2 + 0.4 * s + 4))
    res = fit_frd(w, g, 4, basis=basis, real=True, proper=False)
    expected = np.concatenate([np.roots([1, 0.2, 1]), np.roots([1, 0.4, 4])])
    for p in expected:
        assert np.min(np.abs(res.model.poles - p)) < 1e-9


def test_self_similarity_measures():
    """x^j and x^(j+1) become parallel on [0, 1]; the Chebyshev polynomials stay nearly orthogonal."""
    deg = np.arange(1, 15)
    mono = basis_similarity("monomial", deg)
    cheb = basis_similarity("chebyshev", deg)
    assert mono[-1] > 0.999 and np.all(np.diff(mono) > 0)
    assert np.all(np.abs(cheb) < 0.05)
    assert basis_condition("monomial", [12])[0] > 1e8 > basis_condition("chebyshev", [12])[0] * 1e6
