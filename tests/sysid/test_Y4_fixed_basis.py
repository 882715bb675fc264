"""SK with the fixed bases (Fig. D.2's comparison) on proper models: the basis values, evaluated once per fit, serve
the denominator and the numerator of every iteration.

Independent expectation: the poles of a known proper 4th-order system (numpy.roots of its denominator factors).
"""

import numpy as np
import pytest

from analysis.sysid.fit import fit_frd


@pytest.mark.parametrize("basis", ["monomial", "chebyshev"])
@pytest.mark.parametrize("real", [False, True])
def test_fixed_basis_proper_fit_finds_the_poles(basis, real):
    w = np.linspace(0.1, 3, 80) if real else np.linspace(-3, 3, 121)
    s = 1j * w
    g = 0.3 + (s + 2) / ((s**2 + 0.2 * s + 1) * (s**2 + 0.4 * s + 4))
    res = fit_frd(w, g, 4, basis=basis, real=real, proper=True, refine=False, sk_tol=1e-12)
    expected = np.concatenate([np.roots([1, 0.2, 1]), np.roots([1, 0.4, 4])])
    for p in expected:
        assert np.min(np.abs(res.model.poles - p)) < 1e-8
    assert res.sk_converged
