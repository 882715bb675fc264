"""Sweeps of the extended model (Figs. 3.7, 3.8, 4.7-4.8) checked against independent results."""

from pathlib import Path

import numpy as np
import pytest

from analysis.config import load_config
from analysis.model import Distortion
from analysis.model.sweeps import (
    Sweep,
    dominant_zero,
    extent_sweep,
    flow_sweep,
    peak_pressure_loss,
    sign_changes,
    speed_line,
    track_zeros,
)

from model_figures_closed_form import PSI, uniform_eigenvalues, uniform_g_nn_zeros

PHI = 0.465  # Fig. 3.7


# ---------------------------------------------------------------------------- uniform flow = closed form
def test_extent_sweep_ends_are_uniform_flow(compressor, settings):
    """Extent 0 is uniform flow and a 360-degree screen a uniform total-pressure drop: both have the
    uniform-flow first-harmonic pole and g_11 zero of the closed form."""
    sw = extent_sweep(compressor, 1.9, PHI, [0.0, 120.0, 360.0], settings=settings)
    pole = uniform_eigenvalues(PHI, 1)[-1]
    zeros = uniform_g_nn_zeros(PHI, 1)
    zero = zeros[np.argmin(abs(zeros.real))]
    assert abs(pole.imag - 0.3269) < 1e-3 and abs(zero.imag - 1.037) < 1e-3  # the closed form itself
    for k in (0, 2):
        assert sw.pole[k] == pytest.approx(pole, abs=1e-9)
        assert sw.zero[k] == pytest.approx(zero, abs=1e-8)
        assert sw.pole_harmonic[k] == 1
    assert sw.pole[1].real > 0  # 120 deg is unstable at phi = 0.465 (Fig. 3.7)


def test_uniform_dominant_zero_matches_closed_form_over_flow(compressor, settings):
    flows = [0.455, 0.47, 0.50, 0.52]
    sw = flow_sweep(compressor, Distortion.uniform(), flows, settings=settings)
    for phi, z in zip(flows, sw.zero):
        zeros = uniform_g_nn_zeros(phi, 1)
        inband = zeros[(zeros.imag > 0.5) & (zeros.imag < 1.5) & (zeros.real > -1.0)]
        assert inband.size == 1  # the other in-band zero is a fast loss zero near -3.8
        assert z == pytest.approx(inband[0], abs=1e-8)
    # non-minimum phase below phi = 0.464 (thesis §3.7): root of Re z(phi) of the closed form
    from scipy.optimize import brentq

    def re(phi):
        zz = uniform_g_nn_zeros(phi, 1)
        return zz[np.argmax(zz.imag)].real

    crossing = brentq(re, 0.455, 0.52)
    sw_fine = flow_sweep(compressor, Distortion.uniform(), np.linspace(0.46, 0.47, 11), settings=settings)
    assert sw_fine.crossings("zero") == pytest.approx([crossing], abs=2e-5)


# ---------------------------------------------------------------------------- sign changes = stall points
def test_extent_crossing_is_a_stall_point(compressor, coarse):
    """Where the extent sweep's pole crosses the axis at phi = 0.465, stall_point finds phi_stall = 0.465."""
    sw = extent_sweep(compressor, 1.9, PHI, np.arange(40.0, 111.0, 5.0), settings=coarse)
    (e1,) = sw.crossings("pole")
    assert 55.0 < e1 < 95.0  # thesis: about 70 deg
    sp = coarse.stall_point(compressor, Distortion.square(1.9, e1))
    assert sp.mean_flow == pytest.approx(PHI, abs=3e-4)


def test_flow_sweep_crossing_is_the_stall_point(compressor, coarse):
    dist = Distortion.square(1.9, 120.0)
    sp = coarse.stall_point(compressor, dist)
    flows = np.linspace(sp.mean_flow - 0.01, sp.mean_flow + 0.01, 9)
    sw = flow_sweep(compressor, dist, flows, settings=coarse)
    assert sw.crossings("pole") == pytest.approx([sp.mean_flow], abs=1e-4)
    assert np.all(sw.pole.real[flows > sp.mean_flow] < 0) and np.all(sw.pole.real[flows < sp.mean_flow] > 0)


# ---------------------------------------------------------------------------- zero tracking
def _g11(lin, s):
    """g_11(s) from the REAL state space (C.4-C.8 combination), not from LinearModel.complex_siso."""
    idx = [1, 2]
    X = np.linalg.solve(s * np.eye(lin.n_states) - lin.A, lin.Bz[:, idx])
    G = lin.C[idx] @ X + lin.Dz[np.ix_(idx, idx)]
    return 0.5 * (G[0, 0] + G[1, 1] + 1j * (G[1, 0] - G[0, 1]))


def test_tracked_zero_is_a_zero_and_continuous(compressor, coarse):
    dist = Distortion.square(1.9, 120.0)
    flows = np.linspace(0.455, 0.52, 14)
    sw = flow_sweep(compressor, dist, flows, settings=coarse)
    assert np.all(np.isfinite(sw.zero))
    steps = np.abs(np.diff(sw.zero))
    assert steps.max() < 4.0 * np.median(steps) and steps.max() < 0.05  # no jump to another branch
    solver = coarse.solver(compressor, dist)
    for phi, z in zip(flows[::4], sw.zero[::4]):
        lin = solver.linear(phi)
        typical = abs(_g11(lin, 1j * z.imag + 0.3))
        assert abs(_g11(lin, z)) < 1e-7 * typical
    # halving the step tracks the same zero
    fine = flow_sweep(compressor, dist, np.linspace(0.455, 0.52, 27), settings=coarse)
    assert fine.zero[::2] == pytest.approx(sw.zero, abs=1e-9)


def test_track_zeros_follows_branches_through_a_near_crossing():
    t = np.linspace(-1, 1, 21)
    a = t + 1j * (1 + 0.02 * t)  # branch moving right
    b = -t + 1j * (1 - 0.02 * t)  # branch moving left, passing 0.02 from a at t = 0
    cands = [np.array([bb, aa]) for aa, bb in zip(a, b)]
    tracked = track_zeros(cands, a[0], t)
    assert tracked == pytest.approx(a, abs=1e-12)


def test_dominant_zero_skips_cancelled_zeros(compressor, settings):
    """Uniform flow: the g_11 zeros at the poles of other harmonics cancel and are not dominant."""
    lin = settings.linear(compressor, Distortion.uniform(), PHI)
    z_all = lin.zeros(1)
    poles = lin.eigenvalues()
    cancelled = [z for z in z_all if np.min(abs(poles - z)) < 1e-9 and 0.5 < z.imag < 1.5]
    assert cancelled  # e.g. the second-harmonic pole near 0.84i
    z = dominant_zero(lin, (0.5, 1.5))
    assert np.min(abs(poles - z)) > 0.1


# ---------------------------------------------------------------------------- speed lines
def test_uniform_speed_line_is_psi(compressor, settings):
    flows = np.linspace(0.42, 0.6, 7)
    line = speed_line(compressor, Distortion.uniform(), flows, settings=settings)
    assert line.pressure_rise_area == pytest.approx(PSI(line.mean_flow), abs=1e-9)
    assert line.pressure_rise_mass == pytest.approx(PSI(line.mean_flow), abs=1e-9)
    # peak of the parabola, phi* = 9.4306 / (2 * 10.07), inside the stable branch
    phi_star = 9.4306 / (2 * 10.07)
    assert line.stall_flow < phi_star
    assert line.peak_area == pytest.approx((phi_star, PSI(phi_star)), abs=1e-6)


def test_peak_pressure_loss(compressor, coarse):
    flows = np.linspace(0.44, 0.56, 13)
    lines = {
        "uniform": speed_line(compressor, Distortion.uniform(), flows, settings=coarse),
        "d19": speed_line(compressor, Distortion.square(1.9, 120), flows, settings=coarse),
    }
    df = peak_pressure_loss(lines).set_index("distortion")
    assert df.loc["uniform", "loss_area_pct"] == 0.0
    # distortion lowers the peak and raises the stall flow (thesis §4.1.2: 4.4 % and 2.0 % for the XHG model)
    assert 2.0 < df.loc["d19", "loss_area_pct"] < 6.0 and 2.0 < df.loc["d19", "loss_mass_pct"] < 6.0
    assert 1.0 < df.loc["d19", "stall_increase_pct"] < 3.0
    d19 = lines["d19"]
    assert d19.peak_area[1] >= d19.pressure_rise_area[d19.stable].max() - 1e-12
    with pytest.raises(ValueError, match="reference"):
        peak_pressure_loss({"d19": d19})


# ---------------------------------------------------------------------------- helpers and errors
def test_sign_changes_and_maximum():
    x = np.linspace(0, 360, 73)
    y = np.sin(np.deg2rad(x - 70.0) * 180.0 / 160.0)  # zeros at 70 and 230, max at 150
    y[x > 300] = -0.5
    assert sign_changes(x, y)[:2] == pytest.approx([70.0, 230.0], abs=0.2)
    sw = Sweep("extent_deg", x, np.full(x.size, PHI), x, 1.9, y + 0j, np.ones(x.size, int), y + 0j)
    assert sw.maximum("pole") == pytest.approx((150.0, 1.0), abs=0.05)


def test_bad_sweep_input(compressor, coarse):
    with pytest.raises(ValueError, match="extents_deg"):
        extent_sweep(compressor, 1.9, PHI, [0.0, 400.0], settings=coarse)
    with pytest.raises(ValueError, match="mean_flows"):
        flow_sweep(compressor, Distortion.uniform(), [0.5, -0.1], settings=coarse)
    model_cfg = dict(load_config(Path(__file__).resolve().parents[2] / "config" / "config.yaml")["model"])
    model_cfg["dominant_zero_band"] = [1.5, 0.5]  # valid for the schema (two numbers), refused by the settings
    with pytest.raises(ValueError, match="dominant_zero_band"):
        type(coarse).from_config(model_cfg)
