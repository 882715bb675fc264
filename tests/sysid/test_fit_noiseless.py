"""Noiseless rational data: poles/residues recovered to <= 1e-8, residual at round-off (issue 5 bar).

Systems are generated from seeds never used while developing the fitter (101.., 201..).
"""

import numpy as np
import pytest

from analysis.sysid import fit_frd
from analysis.sysid.synthetic import log_frequencies, random_system


def _check(sysm, res, match, tol=1e-8):
    c, perr = match(sysm.poles, res.model.poles)
    scale = np.abs(sysm.residues).max(axis=(1, 2))
    rerr = float(np.max(np.abs(res.model.residues[c] - sysm.residues) / scale[:, None, None]))
    assert perr <= tol
    assert rerr <= tol
    assert res.rms_relative < 1e-12
    return perr, rerr


@pytest.mark.parametrize("seed", [101, 102, 103])
@pytest.mark.parametrize("n_out", [1, 2])
def test_complex_order20_five_decades(seed, n_out, match):
    rng = np.random.default_rng(seed)
    sysm = random_system(rng, 20, n_out, 1, decades=5, f_min=1e-2)
    poles = np.abs(sysm.poles)
    assert poles.max() / poles.min() >= 1e5 * 0.999
    w = log_frequencies(3e-3, 3e3, 300, two_sided=True)
    res = fit_frd(w, sysm.frequency_response(w), 20)
    _check(sysm, res, match)
    assert not res.model.is_conjugate_symmetric()


@pytest.mark.parametrize("seed", [201, 202])
@pytest.mark.parametrize("n_out", [1, 2])
def test_real_order20_five_decades(seed, n_out, match):
    rng = np.random.default_rng(seed)
    sysm = random_system(rng, 20, n_out, 1, decades=5, f_min=1e-2, real=True, n_real_poles=2)
    w = log_frequencies(3e-3, 3e3, 300)
    res = fit_frd(w, sysm.frequency_response(w), 20, real=True)
    _check(sysm, res, match)
    assert res.model.is_conjugate_symmetric(rtol=1e-10)


def test_strictly_proper_and_mimo_2x2(match):
    rng = np.random.default_rng(301)
    sysm = random_system(rng, 12, 2, 2, decades=4, proper=False)
    w = log_frequencies(1e-3, 1e3, 200, two_sided=True)
    res = fit_frd(w, sysm.frequency_response(w), 12, proper=False)
    _check(sysm, res, match)
    assert np.all(res.model.feedthrough == 0)


def test_known_dynamics_and_weighting(match):
    """Eq. D.5: a known delay and lag are divided out; the fitted part is the rational system."""
    rng = np.random.default_rng(302)
    sysm = random_system(rng, 8, 1, 1, decades=3, f_min=0.05)
    gk = lambda s: np.exp(-0.01 * s) / (1 + s / 200.0)  # noqa: E731
    w = log_frequencies(0.01, 100, 200, two_sided=True)
    g = sysm.frequency_response(w)[0, 0] * gk(1j * w)
    res = fit_frd(w, g, 8, known_dynamics=gk, weighting=lambda s: 1 + np.abs(s))
    _check(sysm, res, match)
    np.testing.assert_allclose(res.model.frequency_response(w)[0, 0], g, rtol=1e-10)


def test_log_criterion_noiseless(match):
    rng = np.random.default_rng(303)
    sysm = random_system(rng, 10, 1, 1, decades=3, f_min=0.05)
    w = log_frequencies(0.01, 200, 250, two_sided=True)
    res = fit_frd(w, sysm.frequency_response(w), 10, criterion="log")
    _check(sysm, res, match)


def test_analytic_second_order():
    """G(s) = 1/(s^2 + 2 zeta s + 1): poles -zeta +- i sqrt(1 - zeta^2), residues +- 1/(2 i sqrt(1 - zeta^2))."""
    zeta = 0.1
    w = np.linspace(0.01, 5, 100)
    s = 1j * w
    res = fit_frd(w, 1 / (s**2 + 2 * zeta * s + 1), 2, real=True, proper=False)
    wd = np.sqrt(1 - zeta**2)
    p = np.sort_complex(res.model.poles)
    np.testing.assert_allclose(p, [-zeta - 1j * wd, -zeta + 1j * wd], rtol=1e-12)
    r = res.model.residues[np.argsort(res.model.poles.imag), 0, 0]
    np.testing.assert_allclose(r, [-1 / (2j * wd), 1 / (2j * wd)], rtol=1e-10)
    assert res.model.zeros(0, 0).size == 0


def test_zeros_analytic():
    """G(s) = (s + 2)/((s + 1)(s + 3)) has its zero at -2."""
    w = np.linspace(0.01, 10, 80)
    s = 1j * w
    res = fit_frd(w, (s + 2) / ((s + 1) * (s + 3)), 2, real=True)
    np.testing.assert_allclose(res.model.zeros(0, 0), [-2.0], atol=1e-10)
