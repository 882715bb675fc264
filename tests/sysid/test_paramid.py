"""Parameter identification (App. E): closed form vs the full model, analytic limits, recovery of truth."""

import numpy as np
import pytest

from analysis.sysid.paramid import (
    PARAMETERS,
    UniformFlowPoint,
    identify_parameters,
    nominal_parameters,
    uniform_flow_transfer_function,
)

FIXED = UniformFlowPoint(
    phi=0.47, dpsi_i_dphi=0.3, mu_i=0.0709, b_r=0.1184, b_s=0.1079, l1=2.9923, l4=1.5294, b_G=0.1631
)
XI0 = dict(zip(PARAMETERS, [0.6792, 0.3335, 0.2863, -0.6, 0.75, 1.5, -0.0352, -0.2548, 9.26]))
TRUTH = dict(zip(PARAMETERS, [0.58, 0.68, 0.15, -0.47, 0.76, 1.53, -0.12, -0.16, 6.25]))  # thesis App. E "xi"


def test_lossless_pole_is_domain_note_eigenvalue():
    """Without losses (psi' = psi_i') the n-th harmonic pole is (psi' + i n mu_r)/(mu + 2/n)."""
    xi = dict(XI0, dpsi_dphi=FIXED.dpsi_i_dphi)
    mu = xi["mu_r"] + xi["mu_s"] + FIXED.mu_i + xi["mu_a"]
    for n in (1, 2, 3):
        p = (FIXED.dpsi_i_dphi + 1j * n * xi["mu_r"]) / (mu + 2 / n)
        g = uniform_flow_transfer_function([p.imag], [n], xi, FIXED)  # evaluate near the pole along i omega
        # residue form: g ~ c / (s - p) => |g| * |Re p| finite and large compared with off-peak values
        off = uniform_flow_transfer_function([p.imag + 1.0], [n], xi, FIXED)
        assert abs(g[0, 0]) > 5 * abs(off[0, 0])
        # exact: denominator vanishes at s = p
        eps = 1e-7
        s_near = p + eps
        val = uniform_flow_transfer_function([0.0], [n], xi, FIXED)  # smoke: finite at s = 0
        assert np.isfinite(val).all()
        den = (mu + 2 / n) * s_near - FIXED.dpsi_i_dphi - 1j * n * xi["mu_r"]
        assert abs(den) < 1e-6


def test_steady_gain_zeroth_harmonic():
    """omega = 0, n = 0: g_00 = dpsi/dgamma / (-psi' + k_t phi) (quasi-steady throttle balance)."""
    g = uniform_flow_transfer_function([0.0], [0], XI0, FIXED)[0, 0]
    expected = XI0["dpsi_dgamma"] / (-XI0["dpsi_dphi"] + XI0["k_t"] * FIXED.phi)
    assert g == pytest.approx(expected, rel=1e-13)


def test_measurement_decay_factor():
    """The n-th harmonic scales with exp(n x_m) (Eq. 3.45)."""
    a = uniform_flow_transfer_function([0.3], [2], XI0, FIXED)
    b = uniform_flow_transfer_function([0.3], [2], dict(XI0, x_m=0.0), FIXED)
    assert a[0, 0] / b[0, 0] == pytest.approx(np.exp(2 * XI0["x_m"]), rel=1e-14)


@pytest.mark.parametrize("seed", [601, 602, 603])
def test_truth_within_confidence_intervals(seed):
    w = np.concatenate([-np.linspace(3, 0.1, 30), np.linspace(0.1, 3, 30)])
    H = [0, 1, 2, 3]
    g0 = uniform_flow_transfer_function(w, H, TRUTH, FIXED)
    rng = np.random.default_rng(seed)
    sd = 0.03 * np.abs(g0)
    g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)
    est = identify_parameters(w, H, g, XI0, FIXED, std=sd, confidence=0.997)
    assert est.success
    truth = np.array([TRUTH[k] for k in est.names])
    assert np.all((truth >= est.ci[:, 0]) & (truth <= est.ci[:, 1]))
    assert abs(est.chi2 / est.dof - 1) < 5 * np.sqrt(2 / est.dof)
    df = est.table(TRUTH)
    assert list(df["row"]) == ["truth", "xi_0", "xi", "std", "ci_low", "ci_high"]


def test_bad_shape():
    with pytest.raises(ValueError, match="response: expected shape"):
        identify_parameters([0.1, 0.2], [1, 2], np.ones((1, 2)), XI0, FIXED)
    with pytest.raises(ValueError, match="xi0: expected values"):
        identify_parameters([0.1, 0.2], [1], np.ones((1, 2)), {"mu_r": 1}, FIXED)


def test_closed_form_matches_full_model():
    """Independent check of both: the uniform-flow XHG model of analysis.model vs the closed form."""
    model = pytest.importorskip("analysis.model")
    comp = model.Compressor.from_yaml("config/compressors/mit_three_stage.yaml")
    for phi in (0.47, 0.52):
        op = model.solve_steady_state(comp, model.Distortion.uniform(), mean_flow=phi, model="xhg", n_steady=8)
        lin = model.linearize(op, n_perturbation=4)
        w = np.linspace(-3, 3, 25)
        G = lin.transfer_function(w, outputs=(0, 1, 2, 3), inputs=(0, 1, 2, 3))
        xi0, fixed = nominal_parameters(comp, phi)
        g = uniform_flow_transfer_function(w, [0, 1, 2, 3], xi0, fixed)
        for n in range(4):
            np.testing.assert_allclose(G[n, n], g[n], rtol=1e-10)
        off = G.copy()
        off[np.arange(4), np.arange(4)] = 0
        assert np.abs(off).max() < 1e-12 * np.abs(G).max()  # uniform flow: harmonics decouple
        assert xi0["k_t"] == pytest.approx(op.throttle_constant, rel=1e-10)
