"""FitSettings.pole_std: order-selection candidates skip the pole uncertainties, the chosen fit has them.

Independent expectations: the true poles of a seeded synthetic system (random_system) with 1 % noise, recovered by
the chosen fit within a few of its own standard errors; the option changes nothing but ``pole_std``.
"""

import warnings

import numpy as np

from analysis.sysid import select
from analysis.sysid.fit import fit_frd
from analysis.sysid.select import select_order
from analysis.sysid.synthetic import log_frequencies, random_system


def _noisy_system(seed=5, order=4):
    rng = np.random.default_rng(seed)
    sysm = random_system(rng, order, decades=1.5, f_min=0.1)
    w = log_frequencies(0.05, 5.0, 60)
    w = np.concatenate([-w[::-1], w])
    g = sysm.frequency_response(w)[0, 0]
    sd = 0.01 * np.abs(g)
    g = g + sd * (rng.standard_normal(g.shape) + 1j * rng.standard_normal(g.shape)) / np.sqrt(2)
    return sysm, w, g, sd


def test_skipping_the_uncertainty_changes_nothing_else():
    _, w, g, sd = _noisy_system()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = fit_frd(w, g, 4, std=sd)
        bare = fit_frd(w, g, 4, std=sd, pole_std=False)
    assert bare.pole_std is None and full.pole_std is not None
    assert np.array_equal(full.model.poles, bare.model.poles)
    assert np.array_equal(full.model.residues, bare.model.residues)
    assert full.cost == bare.cost and full.chi2_per_dof == bare.chi2_per_dof


def test_candidates_skip_it_and_the_chosen_fit_has_it(monkeypatch):
    sysm, w, g, sd = _noisy_system()
    seen = []
    real_fit = select.fit_frd

    def spy(*args, **kwargs):
        res = real_fit(*args, **kwargs)
        seen.append(res.pole_std is None)
        return res

    monkeypatch.setattr(select, "fit_frd", spy)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sel = select_order(w, g, range(1, 7), std=sd)
    assert seen[:-1] == [True] * (len(seen) - 1) and seen[-1] is False  # candidates, then the final refit
    assert sel.order == 4
    fit = sel.fit
    i, j = np.argsort(fit.model.poles.imag), np.argsort(sysm.poles.imag)  # the 4 poles have distinct frequencies
    err = np.abs(fit.model.poles[i] - sysm.poles[j])
    assert np.all(err <= 5 * np.abs(fit.pole_std[i]))
