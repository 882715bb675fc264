"""The model at an operating point, built once: the overlays' model is Chapter 3's, with the configured numerics.

Independent expectations: the thesis's §4.2.1 eigenvalues at the d19 stall point (config/thesis_reference.yaml,
tolerance 0.015 as in test_thesis_reproduction), the square-wave geometry of a rotated screen (exact angles), and
the configured harmonic counts (the overlay follows a changed config instead of hard-coded 32/16), and the
rotational symmetry of the model (a run with the screen turned by s has the eigenvalues of the unturned run and its
steady flow turned by s: the simulator's screen angle maps onto the centre rule 180 + s).
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.config import load_config
from analysis.model import Compressor, Distortion, ModelSettings, operating_point
from analysis.processing import model_overlay as mo
from analysis.rig.campaign import make_simulator
from analysis.rigdata.formats import read_run_sheet

ROOT = Path(__file__).resolve().parents[2]
REF = yaml.safe_load((ROOT / "config" / "thesis_reference.yaml").read_text())
MODEL_CFG = load_config(ROOT / "config" / "config.yaml")["model"]
COMP_YAML = ROOT / MODEL_CFG["compressor"]


def _row(**kw):
    row = {
        "run_id": "r1",
        "distortion_magnitude": 1.9,
        "distortion_extent_deg": 120.0,
        "screen_angle_deg": 0.0,
        "mean_flow": 0.5,
    }
    row.update(kw)
    return row


def test_overlay_model_is_the_chapter_3_model_at_the_same_point():
    settings = mo.model_overlay_settings(MODEL_CFG)
    steady, lin = mo.row_operating_point(COMP_YAML, _row(), settings=settings)
    # Chapter 3's figures build the same point from the config's distortion entry
    ch3 = ModelSettings.from_config(MODEL_CFG).linear(
        Compressor.from_yaml(COMP_YAML), Distortion.from_config(MODEL_CFG["distortions"]["d19"]), 0.5
    )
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


def _same_spectrum(a, b, tol):
    """Every eigenvalue of ``a`` has a partner in ``b`` within ``tol`` and vice versa (same count)."""
    assert a.shape == b.shape
    d = np.abs(a[:, None] - b[None, :])
    return max(d.min(axis=1).max(), d.min(axis=0).max()) < tol


@pytest.fixture(scope="module")
def simulator():
    return make_simulator(load_config(ROOT / "config" / "config.yaml"), "test", ROOT)


@pytest.fixture(scope="module")
def ci_rows():
    sheet = read_run_sheet(ROOT / "config" / "campaigns" / "ci.tsv")
    return {
        kind: sheet[(sheet["kind"] == kind) & (sheet["distortion_magnitude"] > 0) & (sheet["rig_variant"] == "nominal")]
        .iloc[0]
        .to_dict()
        for kind in ("noise", "forced")
    }


@pytest.mark.parametrize("kind", ["noise", "forced"])
def test_simulator_model_at_a_runs_point_is_the_chapter_3_model_and_the_overlays(simulator, ci_rows, kind):
    """A ci run's point: the simulator's (truth) model, Chapter 3's (config distortion entry) and the overlay's
    (run row) are one model: the same state dimension and the same eigenvalues to 1e-12."""
    row = ci_rows[kind]
    steady, lin = simulator.operating_point(row)
    ch3 = ModelSettings.from_config(MODEL_CFG).linear(
        Compressor.from_yaml(COMP_YAML),
        Distortion.from_config(MODEL_CFG["distortions"][row["distortion"]]),
        float(row["mean_flow"]),
    )
    _, overlay = mo.row_operating_point(COMP_YAML, row, settings=mo.model_overlay_settings(MODEL_CFG))
    assert steady.mean_flow == pytest.approx(float(row["mean_flow"]), abs=1e-12)
    assert lin.A.shape == ch3.A.shape == overlay.A.shape == (1 + 3 * (2 * MODEL_CFG["n_perturbation"] + 1),) * 2
    assert _same_spectrum(lin.eigenvalues(), ch3.eigenvalues(), 1e-12)
    assert _same_spectrum(overlay.eigenvalues(), ch3.eigenvalues(), 1e-12)


@pytest.mark.parametrize("screen", [30.0, -90.0])
def test_simulator_turned_screen_is_the_chapter_3_point_turned(simulator, ci_rows, screen):
    """Screen turned by s: the sector is centred on 180 + s (Distortion.from_run_row), so the steady flow is the
    unturned one rotated by s and the eigenvalues are unchanged (the model is rotationally symmetric)."""
    row = dict(ci_rows["noise"], screen_angle_deg=screen)
    steady, lin = simulator.operating_point(row)
    comp = Compressor.from_yaml(COMP_YAML)
    ch3 = operating_point(
        comp,
        Distortion.from_config(MODEL_CFG["distortions"][row["distortion"]]),
        float(row["mean_flow"]),
        ModelSettings.from_config(MODEL_CFG),
    )
    theta = np.linspace(0.0, 2 * np.pi, 73)
    assert np.allclose(steady.flow_at(theta + np.deg2rad(screen)), ch3.steady.flow_at(theta), atol=1e-10, rtol=0)
    assert _same_spectrum(lin.eigenvalues(), ch3.linear.eigenvalues(), 1e-10)
