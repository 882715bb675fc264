"""Realizations: poles where they are (also unstable), frequency responses equal, balanced Gramians."""

import numpy as np
import pytest
import scipy.linalg

from analysis.sysid import RationalModel, fit_frd, realize
from analysis.sysid.synthetic import log_frequencies, random_system


@pytest.mark.parametrize("real", [True, False])
@pytest.mark.parametrize("decades", [1, 4])
def test_balanced_matches_model(real, decades, match):
    rng = np.random.default_rng(501 + decades)
    m = random_system(rng, 10, 2, 2, decades=decades, real=real)
    ss = realize(m)
    assert ss.A.shape == (20, 20)  # full-rank 2x2 residues: McMillan degree 2n
    w = log_frequencies(1e-2, 1e4, 40, two_sided=True)
    G = m.frequency_response(w)
    assert np.abs(ss.frequency_response(w) - G).max() / np.abs(G).max() < 1e-9
    assert ss.is_real == real


def test_balanced_gramians_equal_hankel_singular_values():
    rng = np.random.default_rng(511)
    m = random_system(rng, 6, 1, 1, decades=1, real=True, f_min=0.5)
    ss = realize(m)
    A, B, C = ss.A.real, ss.B.real, ss.C.real
    Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    np.testing.assert_allclose(Wc, Wo, atol=1e-8 * np.abs(Wc).max())
    np.testing.assert_allclose(np.diag(Wc), ss.hankel_singular_values, rtol=1e-6)
    sc = ss.to_control()
    np.testing.assert_allclose(np.sort_complex(sc.poles()), np.sort_complex(m.poles), rtol=1e-10)


def test_unstable_pair_identified_and_realized(match):
    """A right-half-plane pole pair stays in the right half plane through fit and realization."""
    rng = np.random.default_rng(521)
    m = random_system(rng, 8, 1, 1, decades=3, real=True, unstable_pairs=1)
    rhp = m.poles[m.poles.real > 0]
    assert rhp.size == 2
    w = log_frequencies(1e-2, 1e2, 300)
    res = fit_frd(w, m.frequency_response(w), 8, real=True)
    c, perr = match(m.poles, res.model.poles)
    assert perr < 1e-8
    for method in ("balanced", "modal"):
        ss = realize(res.model, method=method)
        _, perr = match(m.poles, ss.poles())
        assert perr < 1e-8
        assert np.sum(ss.poles().real > 0) == 2
    assert realize(res.model).n_stable == 6


def test_stability_enforcement_reports_changes():
    rng = np.random.default_rng(531)
    m = random_system(rng, 6, 1, 1, decades=2, real=True, unstable_pairs=1)
    w = log_frequencies(1e-2, 1e2, 200)
    with pytest.warns(UserWarning, match="reflected 2 right-half-plane pole"):
        res = fit_frd(w, m.frequency_response(w), 6, real=True, enforce_stability=True)
    assert res.model.stable()
    old = np.array([a for a, _ in res.stability_changes])
    new = np.array([b for _, b in res.stability_changes])
    np.testing.assert_allclose(np.sort_complex(old), np.sort_complex(m.poles[m.poles.real > 0]), rtol=1e-8)
    np.testing.assert_allclose(new, -np.conj(old))


def test_complex_to_control_refused():
    m = RationalModel([-0.1 + 0.3j], [1.0], 0.0)
    with pytest.raises(ValueError, match="complex"):
        realize(m).to_control()
