"""The operators the model now forms once and shares (issue 11, slice M): their values, checked independently.

* ``steady._collocation``: the grid, synthesis, analysis and derivative matrices shared by every steady solve of a
  sweep — read-only (a solve cannot corrupt the next one), ``P S = I`` on the alias-free grid, ``D_theta`` the
  exact derivative of a trigonometric polynomial.
* ``Compressor.dpsi_dphi`` / ``dpsi_i_dphi`` (slope coefficients formed once per compressor): the derivative of
  the characteristic, against a central difference and the power rule.
* ``_PerturbationSpace.F_stack`` (as :func:`linearize` forms ``F(phi_s)`` with the slopes' matrices): ``F(phi_s)``
  multiplies coefficient vectors as ``phi_s(theta) f(theta)`` does on the grid.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis import fourier
from analysis.model import Compressor, Distortion, solve_steady_state
from analysis.model.linear import _PerturbationSpace
from analysis.model.steady import _collocation


def test_collocation_is_read_only_and_exact():
    M, S, P, D = _collocation(8, 3)
    assert M > 5 * 8  # alias-free for phi * l_rs(phi) with cubic characteristics
    for a in (S, P, D):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0, 0] = 1.0
    np.testing.assert_allclose(P @ S, np.eye(17), atol=1e-13)
    # f = cos(3 theta) + 2 sin(5 theta): f' = -3 sin(3 theta) + 10 cos(5 theta)
    f = np.zeros(17)
    f[5], f[10] = 1.0, 2.0
    theta = fourier.grid(M)
    np.testing.assert_allclose(S @ (D @ f), -3 * np.sin(3 * theta) + 10 * np.cos(5 * theta), atol=1e-12)
    assert _collocation(8, 3)[1] is S  # one copy per (harmonics, degree)


def test_slopes_are_the_derivative_of_the_characteristics():
    comp = Compressor.mit_three_stage()
    phi = np.linspace(0.3, 0.7, 9)
    h = 1e-6
    for f, df in ((comp.psi, comp.dpsi_dphi), (comp.psi_i, comp.dpsi_i_dphi)):
        np.testing.assert_allclose(df(phi), (f(phi + h) - f(phi - h)) / (2 * h), rtol=1e-7, atol=1e-8)
    c = np.asarray(comp.psi_coeffs)
    powers = np.arange(c.size - 1, -1, -1)
    np.testing.assert_allclose(comp.dpsi_dphi(0.5), np.sum(c[:-1] * powers[:-1] * 0.5 ** (powers[:-1] - 1)))
    assert comp.dpsi_dphi(0.5) == comp.dpsi_dphi(0.5)  # cached coefficients: repeatable
    other = comp.replace(psi_coeffs=(1.0, 0.0, 0.0))  # psi = phi^2: a replaced compressor has its own slope
    assert other.dpsi_dphi(0.25) == pytest.approx(0.5)


def test_convolution_of_the_steady_flow_multiplies_on_the_grid():
    comp = Compressor.mit_three_stage()
    op = solve_steady_state(comp, Distortion.square(1.9, 120.0, 180.0), 0.5, n_steady=12)
    space = _PerturbationSpace(op, 4)
    rng = np.random.default_rng(3)
    f = rng.normal(size=9)
    F_flow = space.F_stack([np.ones_like(space.phi_g), space.phi_g])[1]
    expected = fourier.analyze(space.phi_g * fourier.synthesize(f, space.th), 4)
    np.testing.assert_allclose(F_flow @ f, expected, atol=1e-12)
    np.testing.assert_array_equal(F_flow, space.F(space.phi_g))  # the stack is F of each, bit for bit
