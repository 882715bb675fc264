"""Campaign-level identification: first mode from a common-denominator fit, App. E from a measured FRD.

Truths are independent of the fitters: the XHG model's own eigenvalues (analysis.model) and the
parameters of a known "true" compressor (analysis.rig.variants).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from analysis.model import Compressor, Distortion
from analysis.model.sweeps import ModelSettings
from analysis.rig.variants import variant_compressor
from analysis.sysid.campaign import (
    dominant_pole,
    fit_common_denominator,
    model_frd,
    paramid_from_frd,
    paramid_report,
    plant_points,
)
from analysis.rigdata.frd import FRD
from analysis.sysid.paramid import PARAMETERS, nominal_parameters, uniform_flow_transfer_function

COMP = Compressor.mit_three_stage()
D19 = Distortion.square(1.9, 120.0, 180.0)
APPE = {
    "mu_r": 0.58,
    "mu_s": 0.68,
    "mu_a": 0.15,
    "x_m": -0.47,
    "reaction": 0.76,
    "tau_f": 1.53,
    "psi_slope_change": -0.08,
    "pivot_flow": 0.47,
    "dpsi_dgamma_scale": 0.63,
    "psi_offset": -0.3,
}


def test_common_denominator_fit_finds_a_heavily_damped_first_mode():
    """17 % above stall (phi = 0.55, 1.9 dyn. heads) the first mode (Re ~ -0.28) overlaps the next one in
    g_11 (equal resonance peaks); every channel driven by harmonic 1 shares its pole (Eq. D.9), and the
    common-denominator fit places it within the issue's 0.02 omega_r of the model eigenvalue."""
    lin = ModelSettings().linear(COMP, D19, 0.55)
    m1 = dominant_pole(lin)
    assert m1.real < -0.2  # a heavily damped first mode
    w = np.geomspace(0.05, 3.0, 60)
    frd = model_frd(lin, np.concatenate([-w[::-1], w]), (0, 1, 2, 3), noise_rel=0.01, noise_floor=1e-4, seed=3)
    G = frd.response.copy()
    G[:, [0, 2, 3], :] = np.nan  # only harmonic-1 excitation measured
    res = fit_common_denominator(FRD(frd.frequency, G, frd.std, frd.metadata), range(4, 9), input_index=1)
    assert res["status"] == "ok" and res["inputs"] == [1]
    p = np.array([complex(*x) for x in res["poles"]])
    assert np.min(np.abs(p - m1)) <= 0.02
    assert res["chi2_per_dof"] < 1.5


def test_common_denominator_fit_reports_missing_data():
    w = np.array([-0.4, 0.4])
    G = np.full((4, 4, 2), np.nan + 0j)
    G[:, 1] = 1.0
    res = fit_common_denominator(FRD(w, G, np.full((4, 4, 2), 0.01), {}), range(1, 3))
    assert res["status"] == "insufficient data" and res["n_frequencies"] == 2


def test_plant_points_keep_only_complete_reference_sets():
    w = np.array([-0.6, -0.4, 0.4, 0.6])
    G = np.ones((4, 4, 4), complex)
    open_loop = FRD(w, G, None, {"controller": "none"})
    assert plant_points(open_loop).all()
    closed = FRD(w, G, None, {"controller": "DF", "reference_sets": [{"frequency": -0.4}, {"frequency": 0.4}]})
    assert plant_points(closed).tolist() == [False, True, True, False]
    assert not plant_points(FRD(w, G, None, {"controller": "DF"})).any()


def _uniform_frd(truth_comp, phi, noise_rel, seed, drop=()):
    """A measured-like uniform-flow FRD (4 x 4, diagonal measured) from the closed form of a known compressor."""
    xi, fixed = nominal_parameters(truth_comp, phi)
    w = np.geomspace(0.1, 3.0, 12)
    om = np.concatenate([-w[::-1], w])
    g = uniform_flow_transfer_function(om, [0, 1, 2, 3], xi, fixed)
    rng = np.random.default_rng(seed)
    sd = noise_rel * np.abs(g)
    g = g + sd * (rng.standard_normal(g.shape) + 1j * rng.standard_normal(g.shape)) / np.sqrt(2)
    R = np.full((4, 4, om.size), np.nan + 0j)
    S = np.full((4, 4, om.size), np.nan)
    for k in range(4):
        R[k, k], S[k, k] = g[k], sd[k]
    for k, j in drop:
        R[k, k, j] = np.nan
    return FRD(om, R, S, {"distortion": "uniform", "distortion_magnitude": 0.0, "mean_flow": phi}), xi


def test_paramid_from_frd_recovers_the_true_compressor():
    """Starting from the design values, the App. E fit of a measured-like FRD of compressor appE recovers its
    parameters: every truth within 3.5 reported standard errors, chi^2/dof near 1 (missing points omitted)."""
    truth_comp = variant_compressor(COMP, APPE, "appE")
    frd, xi_true = _uniform_frd(truth_comp, 0.47, 0.02, seed=5, drop=[(0, 3), (2, 10), (3, 20)])
    est, xi0, w, g, sd = paramid_from_frd(frd, COMP)
    assert est.dof == 2 * (4 * 24 - 3) - len(PARAMETERS)
    z = (est.xi - np.array([xi_true[k] for k in est.names])) / est.std
    assert np.all(np.abs(z) < 3.5), dict(zip(est.names, z.round(2)))
    assert abs(est.chi2 / est.dof - 1) < 5 * np.sqrt(2 / est.dof)
    # and the start was far from the truth (the fit moved, the test is not trivial)
    start = np.array([xi0[k] for k in est.names])
    assert np.max(np.abs(start - est.xi) / est.std) > 20
    df, summary = paramid_report(est, xi_true, {})
    assert set(summary["truth_inside_ci"]) == set(PARAMETERS)
    assert list(df["row"])[-2:] == ["z = (xi - truth)/std", "truth inside CI"]


def test_paramid_from_frd_rejects_distorted_flow_and_missing_std():
    frd, _ = _uniform_frd(COMP, 0.47, 0.02, seed=1)
    bad = FRD(frd.frequency, frd.response, frd.std, {**frd.metadata, "distortion_magnitude": 1.9})
    with pytest.raises(ValueError, match="uniform-flow"):
        paramid_from_frd(bad, COMP)
    with pytest.raises(ValueError, match="STD"):
        paramid_from_frd(FRD(frd.frequency, frd.response, None, frd.metadata), COMP)
    with pytest.raises(ValueError, match="harmonics"):
        paramid_from_frd(frd, COMP, harmonics=(0, 1, 5))
