"""The joint test of the truth against an App. E estimate (``analysis.sysid.campaign.truth_consistency``).

Independent references: the closed forms of the Mahalanobis distance for two correlated parameters, the chi-square
tail of 2 degrees of freedom (``exp(-x/2)``), the tabulated 5 % and 1 % points of chi-square with 9 degrees of
freedom (16.919, 21.666), and the chi-square law itself, met by repeated fits of noisy closed-form data.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.sysid.campaign import paramid_from_frd, paramid_report, truth_consistency
from analysis.sysid.paramid import ParameterEstimate

from .test_campaign_fits import APPE, COMP, _uniform_frd, variant_compressor


def _estimate(xi, std, corr):
    n = len(xi)
    return ParameterEstimate(
        names=tuple(f"p{i}" for i in range(n)),
        xi0=np.zeros(n),
        xi=np.asarray(xi, float),
        std=np.asarray(std, float),
        confidence=0.95,
        ci=np.zeros((n, 2)),
        chi2=0.0,
        dof=10,
        correlation=np.asarray(corr, float),
        success=True,
        message="",
    )


def test_two_correlated_parameters_closed_form():
    # z = (2, 2), rho = 0.8: d^2 = (z1^2 - 2 rho z1 z2 + z2^2) / (1 - rho^2) = 1.6 / 0.36; chi2(2) tail = exp(-d^2/2)
    rho = 0.8
    est = _estimate([1.2, -0.6], [0.1, 0.3], [[1, rho], [rho, 1]])
    j = truth_consistency(est, {"p0": 1.0, "p1": -1.2})
    d2 = (4 - 2 * rho * 4 + 4) / (1 - rho**2)
    assert j["dof"] == 2
    assert j["chi2"] == pytest.approx(d2, rel=1e-12)
    assert j["p_value"] == pytest.approx(np.exp(-d2 / 2), rel=1e-12)
    # anti-correlated errors of the same sign are the surprise: the same z, rho = -0.8
    anti = truth_consistency(_estimate([1.2, -0.6], [0.1, 0.3], [[1, -rho], [-rho, 1]]), {"p0": 1.0, "p1": -1.2})
    assert anti["chi2"] == pytest.approx((8 + 2 * rho * 4) / (1 - rho**2), rel=1e-12)


@pytest.mark.parametrize("d2, tail", [(16.919, 0.05), (21.666, 0.01)])
def test_uncorrelated_nine_parameters_tabulated_tail(d2, tail):
    z = np.full(9, np.sqrt(d2 / 9))
    est = _estimate(z * 0.01, np.full(9, 0.01), np.eye(9))
    j = truth_consistency(est, {f"p{i}": 0.0 for i in range(9)})
    assert j["chi2"] == pytest.approx(d2, rel=1e-12)
    assert j["p_value"] == pytest.approx(tail, abs=2e-4)  # the tables give 3 decimals of the point


def test_repeated_fits_follow_the_chi_square_law():
    """100 App. E fits of closed-form data with 2 % Gaussian noise (the model fitted is the model simulated):
    the joint d^2 has the chi-square(9) mean 9 and 5 % of the fits beyond its 5 % point, within 3 sigma."""
    truth_comp = variant_compressor(COMP, APPE, "appE")
    d2 = []
    for seed in range(100):
        frd, xi_true = _uniform_frd(truth_comp, 0.47, 0.02, seed=1000 + seed)
        est, *_ = paramid_from_frd(frd, COMP)
        d2.append(truth_consistency(est, xi_true)["chi2"])
    d2 = np.array(d2)
    assert abs(d2.mean() - 9) < 3 * np.sqrt(2 * 9 / d2.size), d2.mean()
    assert abs(np.mean(d2 > 16.919) - 0.05) < 3 * np.sqrt(0.05 * 0.95 / d2.size)


def test_report_carries_the_joint_test():
    truth_comp = variant_compressor(COMP, APPE, "appE")
    frd, xi_true = _uniform_frd(truth_comp, 0.47, 0.02, seed=5)
    est, *_ = paramid_from_frd(frd, COMP)
    _, summary = paramid_report(est, xi_true, {})
    assert summary["truth_joint"] == truth_consistency(est, xi_true)
    _, no_truth = paramid_report(est, None, {})
    assert "truth_joint" not in no_truth


def test_an_unidentified_direction_leaves_the_test_on_the_rest():
    # p0 and p1 perfectly correlated (only their sum-like direction is seen): rank 2 of 3, d^2 over that subspace
    R = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    est = _estimate([0.2, 0.2, 0.3], [0.1, 0.1, 0.1], R)
    j = truth_consistency(est, {"p0": 0.0, "p1": 0.0, "p2": 0.0})
    # z = (2, 2, 3); along (1, 1)/sqrt2 the variance is 2: (2 sqrt2)^2 / 2 = 4; plus 3^2
    assert j["dof"] == 2
    assert j["chi2"] == pytest.approx(4.0 + 9.0, rel=1e-10)
    assert j["p_value"] == pytest.approx(np.exp(-13.0 / 2), rel=1e-10)
