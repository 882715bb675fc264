"""The model at an operating point, built once: the overlays' model is Chapter 3's, with the configured numerics.

Independent expectations: the thesis's §4.2.1 eigenvalues at the d19 stall point (config/thesis_reference.yaml,
tolerance 0.015 as in test_thesis_reproduction), the square-wave geometry of a rotated screen (exact angles), and
the configured harmonic counts (the overlay follows a changed config instead of hard-coded 32/16).
"""
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.config import load_config
from analysis.model import Compressor, Distortion, ModelSettings, operating_point
from analysis.processing import model_overlay as mo

ROOT = Path(__file__).resolve().parents[2]
REF = yaml.safe_load((ROOT / "config" / "thesis_reference.yaml").read_text())
MODEL_CFG = load_config(ROOT / "config" / "config.yaml")["model"]
COMP_YAML = ROOT / MODEL_CFG["compressor"]


def _row(**kw):
    row = {"run_id": "r1", "distortion_magnitude": 1.9, "distortion_extent_deg": 120.0, "screen_angle_deg": 0.0,
           "mean_flow": 0.5}
    row.update(kw)
    return row


def test_overlay_model_is_the_chapter_3_model_at_the_same_point():
    settings = mo.model_overlay_settings(MODEL_CFG)
    steady, lin = mo.row_operating_point(COMP_YAML, _row(), settings=settings)
    # Chapter 3's figures build the same point from the config's distortion entry
    ch3 = ModelSettings.from_config(MODEL_CFG).linear(Compressor.from_yaml(COMP_YAML),
                                                      Distortion.from_config(MODEL_CFG["distortions"]["d19"]), 0.5)
    assert np.array_equal(np.sort_complex(lin.eigenvalues()), np.sort_complex(ch3.eigenvalues()))
    assert lin.A.shape == ch3.A.shape
    assert steady.mean_flow == pytest.approx(0.5, abs=1e-12)


def test_overlay_follows_the_configured_harmonics_and_tolerance():
    cfg = dict(MODEL_CFG, n_steady=24, n_perturbation=12, steady_tolerance=1e-12)
    _, lin = mo.row_operating_point(COMP_YAML, _row(), settings=mo.model_overlay_settings(cfg))
    _, lin16 = mo.row_operating_point(COMP_YAML, _row(), settings=mo.model_overlay_settings(MODEL_CFG))
    # states: the plenum pressure plus three perturbation fields of 2 N + 1 real coefficients (Table 3.1)
    assert lin.A.shape[0] == 1 + 3 * (2 * 12 + 1)
    assert lin16.A.shape[0] == 1 + 3 * (2 * MODEL_CFG["n_perturbation"] + 1)


def test_overlay_first_mode_at_the_stall_point_is_the_thesis_section_4_2_1_value():
    settings = mo.model_overlay_settings(MODEL_CFG)
    phi = mo.model_stall_flow(COMP_YAML, 1.9, 120.0, settings=settings)
    assert abs(phi - REF["table_4_1_xhg_stall"]["d19"]) < 0.0025
    _, lin = mo.row_operating_point(COMP_YAML, _row(mean_flow=phi), settings=settings)
    lam1 = mo.first_mode(lin).eigenvalue
    re, im = REF["eigenvalues_4_2_1"]["lambda1"]
    assert abs(lam1 - complex(re, im)) < 0.015


def test_operating_point_function_is_the_settings_method():
    comp = Compressor.from_yaml(COMP_YAML)
    d = Distortion.square(0.8, 120.0, 180.0)
    a = operating_point(comp, d, 0.48, ModelSettings(n_steady=16, n_perturbation=8))
    b = ModelSettings(n_steady=16, n_perturbation=8).linear(comp, d, 0.48)
    assert np.array_equal(a.linear.eigenvalues(), b.eigenvalues())


@pytest.mark.parametrize("screen", [0.0, 30.0, -90.0, 400.0])
def test_distortion_from_run_row_centres_the_sector_on_180_plus_screen_angle(screen):
    d = Distortion.from_run_row(_row(screen_angle_deg=screen))
    centre = np.deg2rad(180.0 + screen)
    half = np.deg2rad(60.0)
    phi_ref = 0.5
    depth = -1.9 * 0.5 * phi_ref**2  # Eq. 2.2: 1.9 dynamic heads in rho u_w^2 units
    inside = centre + np.array([-0.99, -0.5, 0.0, 0.5, 0.99]) * half
    outside = centre + np.array([-1.01, 1.01, np.pi]) * half
    assert np.allclose(d.total_pressure(inside, phi_ref), depth)
    assert np.allclose(d.total_pressure(outside, phi_ref), 0.0)


def test_distortion_from_run_row_uniform_override_and_errors():
    assert Distortion.from_run_row(_row(distortion_magnitude=0.0)).is_uniform
    d = Distortion.from_run_row(_row(screen_angle_deg=45.0), screen_angle_deg=10.0)
    assert d.center_deg == 190.0
    assert Distortion.from_run_row({"distortion_magnitude": 0.8, "distortion_extent_deg": 90.0}).center_deg == 180.0
    with pytest.raises(ValueError, match="run r1: missing 'distortion_extent_deg'"):
        Distortion.from_run_row({"run_id": "r1", "distortion_magnitude": 0.8})
    with pytest.raises(ValueError, match="screen_angle_deg = nan"):
        Distortion.from_run_row(_row(screen_angle_deg=float("nan")))
    with pytest.raises(ValueError, match="distortion_magnitude = 'deep'"):
        Distortion.from_run_row(_row(distortion_magnitude="deep"))
