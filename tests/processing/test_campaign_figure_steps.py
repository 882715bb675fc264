"""The campaign figure steps (analysis.processing.steps) and the stall tables (analysis.processing.stall)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.processing import stall, steps


def test_spectra_figures_without_runs_are_placeholders(tmp_path):
    """A campaign without noise runs: every figure is a placeholder that says which run is missing; no summary."""
    outputs = [tmp_path / f"fig_{k}.png" for k in ("4_15", "4_16", "4_17", "5_3", "5_4")]
    summary = steps.make_spectra_figures({}, outputs, pd.DataFrame({"run_id": []}), {}, snr_table=tmp_path / "snr.csv")
    assert summary == {}
    for p in outputs:
        assert p.is_file() and p.with_suffix(".svg").is_file()
    assert "no closed-loop DF noise run" in outputs[3].with_suffix(".svg").read_text()
    assert (tmp_path / "snr.csv").is_file()


def test_table_4_1_means_per_distortion_and_controller():
    runs = pd.DataFrame(
        {
            "run_id": ["a", "b", "c"],
            "distortion": ["uniform", "uniform", "d19"],
            "controller": ["none", "none", "none"],
            "phi_stall_experiment": [0.46, 0.47, 0.50],
            "phi_stall_XHG": [0.455, 0.455, 0.49],
            "experiment_change_pct": [0.0, 2.0, 8.0],
            "XHG_change_pct": [0.0, 0.0, 7.7],
        }
    )
    t = stall.table_4_1(runs).set_index("distortion")
    assert t.loc["uniform", "phi_stall_experiment"] == pytest.approx(0.465)
    assert t.loc["uniform", "experiment_runs"] == 2 and t.loc["d19", "experiment_runs"] == 1
    assert t.loc["d19", "phi_stall_XHG"] == pytest.approx(0.49)
    assert t.loc["uniform", "experiment_change_pct"] == pytest.approx(1.0)
    empty = stall.table_4_1(pd.DataFrame())
    assert list(empty.columns) == ["distortion", "controller", "phi_stall_experiment", "phi_stall_XHG"] and empty.empty


def test_prestall_phase_speed_of_a_travelling_wave():
    """A first harmonic turning at 0.3 rotor frequencies before onset: the phase speed is 0.3 (analytic)."""
    from types import SimpleNamespace

    fs, f_rotor = 500.0, 50.0
    t = np.arange(4000) / fs
    tau = 2 * np.pi * f_rotor * t
    h = np.zeros((t.size, 4), complex)
    h[:, 1] = 0.01 * np.exp(1j * 0.3 * tau)
    h[:, 2] = 0.005 * np.exp(2j * 0.25 * tau)
    p = SimpleNamespace(tau=tau, phi=np.full((t.size, 16), 0.5), harmonics=h, fs=fs, f_rotor_hz=f_rotor)
    k = 3000
    tau0, dphi, h_face, speeds = stall.prestall_analysis(p, k, {"phase_window_tau": [-300.0, -50.0]})
    assert tau0[k] == 0.0 and dphi.shape == (t.size, 16)
    assert speeds[1] == pytest.approx(0.3, rel=1e-3)
    assert speeds[2] == pytest.approx(0.25, rel=1e-3)
    assert speeds[3] == pytest.approx(0.0, abs=1e-12)  # harmonic 3 is zero: a constant phase, no travel
    # a window holding fewer than 3 samples (0.63 tau per sample here): no phase speed, logged, not raised
    *_, none = stall.prestall_analysis(p, k, {"phase_window_tau": [-1.0, -0.5]})
    assert none == {}
