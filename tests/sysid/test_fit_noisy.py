"""Noisy data: chi^2 per degree of freedom near 1 at the true order, over-fitting rejected."""

import warnings

import numpy as np
import pytest

from analysis.sysid import FitWarning, fit_frd, select_order
from analysis.sysid.synthetic import log_frequencies, random_system


def _noisy(seed, order=6, rel=0.02, **kw):
    rng = np.random.default_rng(seed)
    sysm = random_system(rng, order, decades=2, f_min=0.1, **kw)
    w = log_frequencies(0.03, 30, 200, two_sided=not kw.get("real", False))
    g0 = sysm.frequency_response(w)
    sd = rel * np.abs(g0) + 1e-3
    g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)
    return sysm, w, g, sd


@pytest.mark.parametrize("seed", [401, 402, 403])
def test_chi2_per_dof_near_one(seed):
    sysm, w, g, sd = _noisy(seed)
    res = fit_frd(w, g, 6, std=sd)
    assert abs(res.chi2_per_dof - 1) < 4 * np.sqrt(2 / res.dof)
    assert res.pole_std is not None
    # true poles within 5 sigma of the estimates
    for p in sysm.poles:
        j = np.argmin(np.abs(res.model.poles - p))
        d = res.model.poles[j] - p
        assert abs(d.real) < 5 * res.pole_std[j].real + 1e-12
        assert abs(d.imag) < 5 * res.pole_std[j].imag + 1e-12


@pytest.mark.parametrize("seed", [411, 412])
def test_order_selection_finds_true_order(seed):
    """0.5 % noise: every pole is resolvable; the true order is chosen, lower ones rejected."""
    sysm, w, g, sd = _noisy(seed, rel=0.005)
    sel = select_order(w, g, range(2, 11), std=sd)
    assert sel.order == 6
    rows = {r["order"]: r for r in sel.table}
    assert not rows[5]["accepted"]
    assert abs(sel.fit.chi2_per_dof - 1) < 4 * np.sqrt(2 / sel.fit.dof)


@pytest.mark.parametrize("seed", [413, 414])
def test_order_selection_never_overfits(seed):
    """2 % noise: weak poles may be unresolvable (a lower order is then right); never more than the truth."""
    sysm, w, g, sd = _noisy(seed, rel=0.02)
    sel = select_order(w, g, range(2, 11), std=sd)
    assert sel.order <= 6
    assert abs(sel.fit.chi2_per_dof - 1) < 4 * np.sqrt(2 / sel.fit.dof)


def test_underfit_warns_about_std():
    sysm, w, g, sd = _noisy(421)
    with pytest.warns(FitWarning, match="inconsistent with the data's std"):
        fit_frd(w, g, 3, std=sd)


def test_real_noisy_pole_uncertainty():
    sysm, w, g, sd = _noisy(431, order=6, real=True)
    res = fit_frd(w, g, 6, std=sd, real=True)
    assert res.model.is_conjugate_symmetric(rtol=1e-9)
    assert abs(res.chi2_per_dof - 1) < 4 * np.sqrt(2 / res.dof)


def test_order_selection_falls_back_on_the_training_chi2_when_validation_rejects_every_order():
    """If the held-out points reject every candidate (here: their reported std is 100x too small, as when
    sparse points cannot be predicted), the selection takes the smallest order whose training residual is
    consistent with the std - the true order 4 - and says so in a FitWarning, instead of the order that
    happens to come closest to the held-out points."""
    import warnings

    from analysis.sysid import FitWarning
    from analysis.sysid.model import RationalModel
    from analysis.sysid.select import select_order

    poles = np.array([-0.05 + 0.4j, -0.05 - 0.4j, -0.3 + 1.2j, -0.3 - 1.2j])
    model = RationalModel(poles, np.array([0.02 - 0.03j, 0.02 + 0.03j, 0.1 + 0.2j, 0.1 - 0.2j]), np.zeros((1, 1)))
    w = np.geomspace(0.1, 3.0, 24)
    g0 = model.frequency_response(w)[0, 0]
    rng = np.random.default_rng(11)
    sd = 0.01 * np.abs(g0)
    g = g0 + sd * (rng.standard_normal(w.size) + 1j * rng.standard_normal(w.size)) / np.sqrt(2)
    reported = sd.copy()
    reported[2::4] /= 100.0  # select_order's held-out points (holdout = 4)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FitWarning)
        sel = select_order(w, g, range(1, 8), std=reported, real=True)
    assert not any(r["accepted"] for r in sel.table)
    assert sel.order == 4 and "training" in sel.rule
    assert any("held-out" in str(c.message) for c in caught)
