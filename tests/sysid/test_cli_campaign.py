"""`stallscope fit` and the workflow steps of analysis.sysid.campaign."""

import json

import numpy as np
import pytest

from analysis.cli import main
from analysis.rigdata.frd import FRD, write_frd
from analysis.sysid.synthetic import log_frequencies, random_system


@pytest.fixture
def frd_file(tmp_path):
    m = random_system(np.random.default_rng(701), 4, 1, 1, decades=1, f_min=0.2)
    w = log_frequencies(0.05, 5, 60, two_sided=True)
    g = m.frequency_response(w)
    path = write_frd(tmp_path / "g.npz", FRD(w, g, 1e-3 * np.ones(g.shape), {"note": "test"}))
    return path, m


def test_fit_json_recovers_poles(frd_file, tmp_path, capsys):
    path, m = frd_file
    out = tmp_path / "fit.json"
    assert main(["fit", str(path), "--order", "4", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    poles = np.array([complex(*p) for p in d["poles"]])
    for p in m.poles:
        assert np.min(np.abs(poles - p)) < 1e-8 * abs(p)
    assert "poles [rotor frequencies]" in capsys.readouterr().out


def test_fit_order_selection_csv(tmp_path, capsys):
    w = np.linspace(0.05, 3, 50)
    s = 1j * w
    g = 1 / (s + 0.5)
    p = tmp_path / "g.csv"
    p.write_text("frequency,re,im\n" + "\n".join(f"{a},{b.real},{b.imag}" for a, b in zip(w, g)))
    assert main(["fit", str(p), "--orders", "1-3"]) == 0
    out = capsys.readouterr().out
    assert "order 1" in out and "-0.500000" in out


def test_fit_bad_input_exit_code(tmp_path, capsys):
    p = tmp_path / "bad.npz"
    np.savez(p, frequency=np.array([0.2, 0.1]), response=np.ones(2))
    assert main(["fit", str(p), "--order", "1"]) == 1  # a user error (issue 13: exit 1; 2 = usage)
    assert "frequency: expected strictly increasing" in capsys.readouterr().err


def test_model_frd_and_diagonal_fit_find_first_mode():
    """Uniform flow, model-generated g_11 with 1 % noise: identified dominant pole within 0.02 of the model's."""
    model = pytest.importorskip("analysis.model")
    from analysis.sysid.campaign import dominant_pole, fit_diagonal, model_frd

    comp = model.Compressor.from_yaml("config/compressors/mit_three_stage.yaml")
    op = model.solve_steady_state(comp, model.Distortion.uniform(), mean_flow=0.5, model="xhg", n_steady=8)
    lin = model.linearize(op, n_perturbation=4)
    w = np.geomspace(0.05, 3, 40)
    frd = model_frd(lin, np.concatenate([-w[::-1], w]), (0, 1), noise_rel=0.01, seed=3)
    fits = fit_diagonal(frd, range(1, 7))
    f = fits["g_11"]
    assert f["status"] == "ok"
    m1 = dominant_pole(lin, 1, 1)
    p = np.array([complex(*x) for x in f["poles"]])
    assert np.min(np.abs(p - m1)) < 0.02
    assert abs(f["chi2_per_dof"] - 1) < 0.3


def test_fit_campaign_frd_with_unmeasured_channels(tmp_path):
    """A processing-style FRD (NaN = not measured) is fitted channel by channel; g_11 checked against the model."""
    yaml = pytest.importorskip("yaml")
    model = pytest.importorskip("analysis.model")
    from analysis.sysid.campaign import fit_campaign_frd, model_frd
    from analysis.rigdata.frd import FRD, write_frd

    cfg = yaml.safe_load(open("config/config.yaml"))["model"]
    cfg = dict(cfg, n_steady=8, n_perturbation=4)
    comp = model.Compressor.from_yaml(cfg["compressor"])
    lin = model.linearize(
        model.solve_steady_state(comp, model.Distortion.uniform(), mean_flow=0.5, model="xhg", n_steady=8),
        n_perturbation=4,
    )
    w = np.geomspace(0.05, 3, 40)
    f = model_frd(lin, np.concatenate([-w[::-1], w]), (0, 1), noise_rel=0.01, seed=5)
    g, sd = f.response.copy(), f.std.copy()
    g[0, 1] = g[1, 0] = np.nan
    g[0, 0, :70] = np.nan  # g_00 measured at 10 frequencies only
    sd[np.isnan(g)] = np.nan
    meta = {"opset": "test", "distortion": "uniform", "mean_flow": 0.5, "controller": "none", "harmonics": [0, 1]}
    path = write_frd(tmp_path / "t.npz", FRD(f.frequency, g, sd, meta))
    res, row = fit_campaign_frd(path, range(1, 7), cfg, cfg["compressor"])
    assert res["fits"]["g_00"]["n_points"] == 10
    assert row["status"] == "ok" and row["within_tolerance"]
