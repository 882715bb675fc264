"""Figure data (Figs. 3.2-3.6, 4.10, 4.11, 5.1) and tables: physics checks and plot structure."""

import json

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from analysis import fourier
from analysis.model import Distortion
from analysis.model import figures as F
from analysis.model.sweeps import extent_sweep, flow_sweep, speed_line
from analysis.report.io import save_figure, write_json

from model_figures_closed_form import DPSI_DGAMMA, PSI, PSI_I, uniform_eigenvalues


@pytest.fixture(scope="module")
def neutral(compressor, settings):
    """Stall points (neutral stability) for uniform flow and 1.9 dynamic heads."""
    return {
        "uniform": settings.stall_point(compressor, Distortion.uniform()),
        "d19": settings.stall_point(compressor, Distortion.square(1.9, 120.0)),
    }


def test_characteristics_data_is_table_3_2(compressor):
    df = F.characteristics_data(compressor, (0.3, 0.75), 46)
    phi = df["phi"].to_numpy()
    assert df["psi"].to_numpy() == pytest.approx(PSI(phi))
    assert df["psi_i"].to_numpy() == pytest.approx(PSI_I(phi))
    assert df["dpsi_dgamma"].to_numpy() == pytest.approx(DPSI_DGAMMA(phi))
    assert df["measured"].to_numpy().tolist() == ((phi >= 0.42) & (phi <= 0.70)).tolist()
    fig = F.characteristics_plot(df, compressor.measured_range)
    assert isinstance(fig, Figure) and len(fig.axes) == 2


def test_uniform_modes_are_pure_harmonics(neutral):
    lin = neutral["uniform"].linear_model
    shapes, content = F.mode_shapes_data(lin, (0, 1, 2, 3), n_theta=73, n_harmonics_shown=6)
    for n in (1, 2, 3):
        c = content[content["mode"] == n].set_index("component")["contribution"]
        assert c[str(n)] == pytest.approx(1.0)
        assert c.drop(str(n)).max() < 1e-8  # no coupling between harmonics in uniform flow
        s = shapes[shapes["mode"] == n]
        coeffs = fourier.analyze(s["real"].to_numpy()[:-1], 6)  # drop the repeated 360 deg sample
        amp = np.hypot(coeffs[1::2], coeffs[2::2])
        assert np.argmax(amp) == n - 1 and np.sort(amp)[-2] < 1e-8
    # mode 1 is the neutral first-harmonic mode with the closed-form frequency
    lam1 = shapes[shapes["mode"] == 1]["eigenvalue_imag"].iloc[0]
    assert lam1 == pytest.approx(uniform_eigenvalues(neutral["uniform"].mean_flow, 1)[-1].imag, abs=1e-7)


def test_normalisation_of_mode_shapes(neutral):
    lin = neutral["d19"].linear_model
    for mode in [m for m in lin.modes(radius=1.5) if m.number >= 0]:
        v = F.normalised_mode(lin, mode)
        assert np.linalg.norm(lin.A @ v - mode.eigenvalue * v) < 1e-8 * np.linalg.norm(lin.A, 1)
        assert lin.harmonic_content(v)[:, 0].max() == pytest.approx(1.0)
        phi = v[: fourier.n_coefficients(lin.n_harmonics)]
        k = np.argmax(abs(phi))
        assert phi[k].imag == pytest.approx(0.0, abs=1e-12) and phi[k].real > 0


def test_eigenvalue_map_numbers_the_four_dominant_modes(neutral):
    df = F.eigenvalue_map_data(neutral["d19"].linear_model, radius=1.5)
    numbered = df[df["mode"] >= 0].set_index("mode")
    assert sorted(numbered.index) == [0, 1, 2, 3]
    assert abs(numbered.loc[1, "real"]) < 1e-6  # the neutral mode is the first mode (§4.2.1)
    assert np.all(numbered["imag"] > 0)  # co-rotating representatives
    assert np.all(np.hypot(df["real"], df["imag"]) < 1.5)
    # conjugates of a real A: the map is symmetric
    z = np.sort_complex(df["real"] + 1j * df["imag"])
    assert np.sort_complex(np.conj(z)) == pytest.approx(z, abs=1e-10)
    assert len(F.eigenvalue_map_plot(df).axes) == 1


def test_uniform_travelling_wave_has_flat_envelope_and_co_rotates(neutral):
    df = F.travelling_wave_data(neutral["uniform"].linear_model, 1, n_snapshots=5, n_theta=361)
    assert df["envelope"].to_numpy() == pytest.approx(1.0, abs=1e-9)
    th = df["theta_deg"].to_numpy()
    # after T/5 the first-harmonic wave has moved +72 degrees, in the direction of rotor rotation
    shifted = np.interp((th - 72.0) % 360.0, th, df["snapshot_0"].to_numpy())
    assert df["snapshot_1"].to_numpy() == pytest.approx(shifted, abs=1e-3)
    # measured at x_m the first harmonic keeps its shape (single harmonic), face envelope is exp(-x_m) larger
    assert df["envelope_face"].to_numpy() == pytest.approx(np.exp(0.6), rel=1e-9)


def test_distorted_travelling_wave_and_slope(neutral):
    sp = neutral["d19"]
    wave = F.travelling_wave_data(sp.linear_model, 1, n_snapshots=5)
    env = wave["envelope"].to_numpy()
    assert env.max() == pytest.approx(1.0) and env.min() < 0.5  # strongly nonuniform around the annulus
    snaps = wave[[f"snapshot_{j}" for j in range(5)]].to_numpy()
    assert np.all(np.abs(snaps) <= env[:, None] + 1e-12)
    slope = F.slope_data(sp.steady, n_theta=361)
    assert slope["slope"].to_numpy() == pytest.approx(np.polyder(PSI)(slope["phi"].to_numpy()))
    # low flow in the distorted sector -> positive slope there; negative outside (Fig. 4.11)
    inside = slope[(slope["theta_deg"] > 200) & (slope["theta_deg"] < 240)]
    outside = slope[(slope["theta_deg"] > 30) & (slope["theta_deg"] < 90)]
    assert inside["slope"].min() > 0 and outside["slope"].max() < 0
    dist = Distortion.square(1.9, 120.0)
    assert len(F.travelling_wave_plot(wave, dist).axes) == 1
    assert len(F.slope_plot(slope, dist, envelope=wave).axes) == 2


def test_uniform_slope_is_constant(neutral):
    sp = neutral["uniform"]
    df = F.slope_data(sp.steady, 37)
    assert df["slope"].to_numpy() == pytest.approx(np.polyder(PSI)(sp.mean_flow), abs=1e-12)


def test_pole_zero_data_zeros_are_invariant_zeros(compressor, settings, neutral):
    lin = settings.linear(compressor, Distortion.square(1.9, 120.0), 0.99 * neutral["d19"].mean_flow)
    df = F.pole_zero_data(lin, (0, 1, 2, 3), radius=3.5)
    idx = [0, 1, 2, 3, 4, 5, 6]
    A, B, C, D = lin.A, lin.Bz[:, idx], lin.C[idx], lin.Dz[np.ix_(idx, idx)]
    for row in df[df["kind"] == "zero"].head(6).itertuples():
        z = complex(row.real, row.imag)
        M = np.block([[A - z * np.eye(A.shape[0]), B], [C, D]])
        sv = np.linalg.svd(M, compute_uv=False)
        assert sv[-1] < 1e-8 * sv[0]
    poles = df[df["kind"] == "pole"]
    # §5.2.1: five modes inside the 2 omega_r circle at phi_stall - 1 %
    assert int(((np.hypot(poles["real"], poles["imag"]) < 2.0) & (poles["imag"] >= 0)).sum()) == 5
    assert len(F.pole_zero_plot(df).axes) == 1


def test_sweep_and_speed_line_plots(compressor, coarse):
    sw = extent_sweep(compressor, 1.9, 0.465, np.linspace(0, 360, 13), settings=coarse)
    assert len(F.extent_sweep_plot(sw).axes) == 1
    fs = {"uniform": flow_sweep(compressor, Distortion.uniform(), [0.46, 0.5], settings=coarse)}
    assert len(F.zero_sweep_plot(fs, {"uniform": 0.461}).axes) == 1
    line = speed_line(compressor, Distortion.uniform(), [0.45, 0.5, 0.55], settings=coarse)
    measured = pd.DataFrame({"mean_flow": [0.5], "pressure_rise": [1.0]})
    fig = F.speed_line_plot({"uniform": line}, measured=measured)
    assert len(fig.axes) == 1 and "measured" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_tables(compressor):
    t32 = F.table_3_2(compressor).set_index("symbol")
    assert t32.loc["mu_r", "value"] == 0.6792 and t32.loc["tau_f", "value"] == 1.5
    assert t32.loc["psi", "value"] == "-10.07 phi^2 +9.4306 phi -1.1849"
    t41 = F.table_4_1(
        {"uniform": 0.46, "d19": 0.47}, {"uniform": "uniform", "d19": "1.9"}, {"uniform": 0.460, "d19": 0.480}
    )
    assert t41["increase_pct_stallscope"].tolist() == pytest.approx([0.0, 100 * (0.47 / 0.46 - 1)])
    assert t41["increase_pct_experiment_thesis"].tolist() == pytest.approx([0.0, 100 * (0.48 / 0.46 - 1)])
    cmp = F.thesis_comparison([("a", 1.0, 1.5)])
    assert cmp["difference"].tolist() == [0.5]


def test_stall_point_record_round_trip(tmp_path, neutral):
    sp = neutral["d19"]
    rec = F.stall_point_record(sp, Distortion.square(1.9, 120.0), seconds=0.1, radius=1.5)
    path = write_json({"stall_points": {"d19": rec}}, tmp_path / "sp.json")
    back = F.read_stall_points(path)["d19"]
    assert back["mean_flow"] == sp.mean_flow and back["eigenvalue"] == sp.eigenvalue
    assert sorted(m["number"] for m in back["modes"] if m["number"] >= 0) == [0, 1, 2, 3]
    assert json.loads(path.read_text())["stall_points"]["d19"]["extent_deg"] == 120.0


def test_save_figure_writes_png_and_svg(tmp_path, compressor):
    fig = F.characteristics_plot(F.characteristics_data(compressor, n_points=20), compressor.measured_range)
    written = save_figure(fig, tmp_path / "fig_3_2.png")
    assert [p.suffix for p in written] == [".png", ".svg"] and all(p.stat().st_size > 1000 for p in written)
