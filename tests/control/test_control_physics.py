"""Physics of the control package (issue 10): each test checks a number against something independent.

* zero gain = open loop (eigenvalues; stall point = analysis.model.stall_point);
* Eq. 5.7 at theta_o = 0 and 360 deg is the identity, and the rotated plant obeys Eq. 5.8 entry by entry;
* turning the screen by -theta_o in the model (re-solved steady state) = the rotated plant of Eq. 5.7; DF and
  HF (no coupling) see no change where the discrete layout is symmetric (90 deg), HFC (coupling) does;
* K' (16 sensors, 12 vanes) reproduces a travelling wave's vane pattern exactly, and DF's pattern is the
  physical law Eq. 5.1, dgamma(theta) = k dphi(theta - beta);
* the exact sampled-data loop and the Padé loop agree;
* DF and HF extend the stable range at both distortions (thesis: control extends the range);
* bad input: clear errors naming the controller / field / layout.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.config import load_config
from analysis.control import (
    Controller,
    DiscreteController,
    Layout,
    LoopStructure,
    controller_from_spec,
    controller_matrices,
    discrete_loop,
    k_prime,
    pade_loop,
    rotate_plant,
)
from analysis.control.products import ControlSetup, percent_increase
from analysis.model import Distortion
from analysis.model.stall import stall_point

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
    return ControlSetup.from_config(cfg["control"], cfg["model"], root=REPO)


@pytest.fixture(scope="module")
def lin_d19(setup):
    return setup.settings.linear(setup.compressor, setup.distortion("d19"), 0.468)


# ---------------------------------------------------------------------------- zero gain = open loop
def test_zero_gain_loop_contains_the_open_loop_eigenvalues(setup, lin_d19):
    st = setup.structure("upstream_16")
    cl = discrete_loop(lin_d19, st, setup.controllers["DF"], gain=0.0)
    T = st.settings.sample_period
    plant = lin_d19.eigenvalues()
    plant = plant[np.abs(plant.imag) < np.pi / T]  # below the sampler's Nyquist frequency
    # every plant eigenvalue appears in the closed loop (the added servo/filter/delay states are stable)
    err = np.array([np.min(np.abs(cl.eigenvalues - lam)) for lam in plant])
    assert err.max() < 1e-7 * max(1.0, np.abs(plant).max())
    assert cl.growth_rate == pytest.approx(plant.real.max(), abs=1e-9)


def test_zero_gain_stall_point_is_the_open_loop_one(setup):
    d = setup.distortion("d08")
    ol = stall_point(
        setup.compressor,
        d,
        model=setup.settings.model,
        n_steady=setup.settings.n_steady,
        n_perturbation=setup.settings.n_perturbation,
    )
    cl = setup.stall("d08", setup.controllers["DF"].scaled(0.0))
    assert cl.mean_flow == pytest.approx(ol.mean_flow, abs=2e-5)
    assert cl.eigenvalue.imag == pytest.approx(ol.eigenvalue.imag, abs=1e-3)


def test_a_flow_range_above_the_stall_point_is_a_named_error_not_a_crash(setup):
    """The open-loop stall point of d08 is ~0.462 (Table 4.1's model column): searching 0.50-0.52 finds the loop
    stable everywhere, which is a ValueError naming the range (the callers write it as a note), not a TypeError."""
    with pytest.raises(ValueError, match="stable down to phi = 0.5000.*lower flow_range"):
        setup.stall("d08", None, flow_range=(0.50, 0.52), step=0.01)


# ---------------------------------------------------------------------------- Eq. 5.7 / 5.8
def test_eq_5_7_identity_at_0_and_360_deg(lin_d19):
    for th in (0.0, 360.0):
        r = rotate_plant(lin_d19, th)
        for name in ("A", "B", "E", "C", "D", "G"):
            np.testing.assert_allclose(getattr(r, name), getattr(lin_d19, name), atol=1e-12)


def test_rotated_plant_obeys_eq_5_8(lin_d19):
    th = 40.0
    w = np.array([-0.4, 0.38, 0.9])
    G = lin_d19.transfer_function(w)
    Gr = rotate_plant(lin_d19, th).transfer_function(w)
    n = np.arange(4)
    # Eq. 5.8 in the Eq. 3.75 convention: g_pq -> g_pq e^{-i (p - q) theta_o}
    expected = G * np.exp(-1j * np.deg2rad(th) * (n[:, None] - n[None, :]))[:, :, None]
    np.testing.assert_allclose(Gr, expected, atol=1e-10 * np.abs(G).max())
    np.testing.assert_allclose(np.diagonal(Gr), np.diagonal(G), atol=1e-10 * np.abs(G).max())


def _least_stable(cl, k=4):
    """The k least-stable closed-loop eigenvalues, in an order that does not depend on how a solver orders the
    two members of a conjugate pair (by growth rate rounded to 1e-8, then frequency)."""
    lam = cl.eigenvalues[:k]
    return lam[np.lexsort((lam.imag, -np.round(lam.real, 8)))]


def test_turned_screen_equals_rotated_plant(setup, lin_d19):
    """Screen turned by -theta_o (model re-solved) = the rotated plant; HF/DF unchanged, HFC changed."""
    st = setup.structure("upstream_16")
    th = 90.0  # a multiple of the sensor (22.5 deg) and vane (30 deg) spacings
    base = setup.distortion("d19")
    turned = Distortion.square(base.magnitude, base.extent_deg, base.center_deg - th)
    lin_t = setup.settings.linear(setup.compressor, turned, 0.468)
    lin_r = rotate_plant(lin_d19, th)
    np.testing.assert_allclose(lin_t.A, lin_r.A, atol=1e-7)
    for name in ("HF", "DF", "HFC"):
        c = setup.controllers[name]
        e_t = _least_stable(discrete_loop(lin_t, st, c))
        e_r = _least_stable(discrete_loop(lin_r, st, c))
        e_0 = _least_stable(discrete_loop(lin_d19, st, c))
        np.testing.assert_allclose(e_t, e_r, atol=1e-6)
        if c.uses_coupling:
            assert np.abs(e_r[0] - e_0[0]) > 1e-3  # HFC relies on the coupling: the offset matters
        else:
            np.testing.assert_allclose(e_r, e_0, atol=1e-8)  # HF, DF: invariant


def test_hf_df_nearly_flat_where_the_layout_is_not_symmetric(setup, lin_d19):
    """At 45 deg (not a multiple of the 30 deg vane spacing) only the aliasing of the discrete vanes changes."""
    st = setup.structure("upstream_16")
    for name in ("HF", "DF"):
        g0 = discrete_loop(lin_d19, st, setup.controllers[name]).growth_rate
        g45 = discrete_loop(rotate_plant(lin_d19, 45.0), st, setup.controllers[name]).growth_rate
        assert abs(g45 - g0) < 0.05 * abs(g0)


# ---------------------------------------------------------------------------- K'
def test_k_prime_reproduces_a_travelling_wave_vane_pattern(setup):
    rig = setup.rig
    th_s, th_a = np.deg2rad(rig.hotwire_angles_deg), np.deg2rad(rig.vane_angles_deg)
    for name in ("HF", "HFC", "DF"):
        K = setup.controllers[name].K
        Kp = k_prime(K, rig.hotwire_angles_deg, rig.vane_angles_deg)
        for n in range(4):
            a = 0.01 * (0.7 - 0.4j) if n else 0.01
            phi_s = np.real(a * np.exp(-1j * n * th_s))  # f = Re f_n e^{-i n theta} (Eq. 3.75)
            gam = np.zeros(4, complex)
            gam += K[:, n] * a  # gamma_p = K[p, n] a
            expected = gam[0].real + np.real(sum(gam[p] * np.exp(-1j * p * th_a) for p in range(1, 4)))
            np.testing.assert_allclose(Kp @ phi_s, expected, atol=1e-15)


def test_df_is_the_physical_law_eq_5_1(setup):
    """DF with beta33 = 3 beta: dgamma(theta) = k dphi(theta - beta) at the vanes for every wave n <= 3."""
    rig = setup.rig
    c = setup.controllers["DF_b33_90"]
    k, beta = abs(c.K[1, 1]), np.angle(c.K[1, 1])
    Kp = k_prime(c.K, rig.hotwire_angles_deg, rig.vane_angles_deg)
    th_s, th_a = np.deg2rad(rig.hotwire_angles_deg), np.deg2rad(rig.vane_angles_deg)
    for n in (1, 2, 3):
        wave = lambda th: np.cos(n * th - 0.3)  # noqa: E731
        np.testing.assert_allclose(Kp @ wave(th_s), k * wave(th_a - beta), atol=1e-14)


def test_simulator_uses_the_same_k_prime(setup):
    from analysis.rig.simulator import controller_matrices as sim_matrices

    for name in ("HF", "HFC", "DF"):
        K, Kp = sim_matrices(name, setup.rig)
        np.testing.assert_array_equal(K, setup.controllers[name].K)
        assert Kp.shape == (12, 16)


# ---------------------------------------------------------------------------- exact discrete vs Padé
def test_discrete_and_pade_loops_agree(setup, lin_d19):
    st = setup.structure("upstream_16")
    for name in ("HF", "DF"):
        d = discrete_loop(lin_d19, st, setup.controllers[name])
        p = pade_loop(lin_d19, st, setup.controllers[name], order=3)
        assert p.growth_rate == pytest.approx(d.growth_rate, abs=2e-3)
        dom = d.eigenvalues[(np.abs(d.eigenvalues) < 1.5)][:4]
        err = [np.min(np.abs(p.eigenvalues - z)) for z in dom]
        assert max(err) < 0.02  # the hold ~ e^{-sT/2}: residual O((omega T)^3), T = 0.5 r/u_w


# ---------------------------------------------------------------------------- control extends the range
@pytest.mark.parametrize("dist", ["d08", "d19"])
def test_df_and_hf_extend_the_stable_range(setup, dist):
    ol = setup.stall(dist, None).mean_flow
    for name in ("HF", "DF"):
        cl = setup.stall(dist, name).mean_flow
        assert cl < ol - 0.005, (name, dist, cl, ol)


def test_percentages_as_the_thesis_computes_them():
    ref = yaml.safe_load((REPO / "config/thesis_reference_ch5.yaml").read_text())
    u = ref["table_5_2_uniform_open_loop"]
    for row, vals in ref["table_5_2_pct"].items():
        for key, pct in vals.items():
            phi = ref["table_5_2"][row][key]
            open_ = ref["table_5_2"]["No control"][key]
            got = percent_increase(open_, u, u) if row == "No control" else percent_increase(open_, phi, u)
            assert got == pytest.approx(pct, abs=0.06), (row, key)


# ---------------------------------------------------------------------------- bad input
def test_unknown_controller_is_named(setup):
    with pytest.raises(ValueError, match="unknown controller 'XYZ'"):
        setup.controller("XYZ")
    with pytest.raises(ValueError, match="no controller 'XYZ'"):
        controller_matrices("XYZ", setup.rig)


def test_gain_matrix_of_the_wrong_shape_is_named():
    with pytest.raises(
        ValueError, match=r"control.extra_controllers.BAD.K: gain matrix must have shape \(4, 4\).*\(3, 3\)"
    ):
        controller_from_spec("BAD", {"K": np.eye(3).tolist()}, source="control.extra_controllers")
    with pytest.raises(ValueError, match=r"BAD: unknown field 'gain'"):
        controller_from_spec("BAD", {"gain": 3.0}, source="control.extra_controllers")
    with pytest.raises(ValueError, match=r"k44: harmonic 4 exceeds"):
        controller_from_spec("BAD", {"k44": 3.0})


def test_too_few_sensors_is_named(setup):
    lay = Layout("six_wires", np.arange(6) * 60.0, setup.rig.vane_angles_deg)
    with pytest.raises(
        ValueError, match=r"layout 'six_wires': 6 sensors cannot resolve harmonics 0..3; need at least 2\*3\+1 = 7"
    ):
        LoopStructure(lay, setup.loop, 16, 3)


def test_static_controller_shape_check(setup, lin_d19):
    st = setup.structure("upstream_16")
    bad = DiscreteController(np.zeros((0, 0)), np.zeros((0, 5)), np.zeros((5, 0)), np.zeros((5, 5)), "five")
    with pytest.raises(ValueError, match=r"controller 'five': feedthrough Dk must be \(7, 7\); found \(5, 5\)"):
        discrete_loop(lin_d19, st, bad)
    with pytest.raises(ValueError, match="acts on harmonics 0..1"):
        discrete_loop(lin_d19, st, Controller("small", np.eye(2, dtype=complex)))
