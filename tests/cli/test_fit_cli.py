"""`stallscope fit` on the FRDs the processing writes (issue 13): measured channels by default, channels named by
harmonic (metadata.harmonics), a SISO CSV's one channel, the valid range in the messages.

The data are analytic: every g_p1(i w) = r_p / (i w - pole) + d_p shares one pole, so a first-order common-
denominator fit must return that pole (to rounding) from noise-free data.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.cli import main
from analysis.rigdata.frd import FRD, write_frd

POLE = -0.07 + 0.41j
RESIDUES = np.array([0.3 - 0.1j, 1.0 + 0.2j, -0.4 + 0.5j, 0.2 + 0.05j])
FEEDTHROUGH = np.array([0.01, 0.05, -0.02j, 0.03])


def processing_like_frd(path, std_nan_at=None):
    """4 x 4 FRD of harmonics 0..3 in which only AGV harmonic 1 was excited (column 1), as an open-loop opset."""
    w = np.linspace(-1.5, 1.5, 41)
    resp = np.full((4, 4, w.size), np.nan + 0j)
    std = np.full((4, 4, w.size), np.nan)
    resp[:, 1] = RESIDUES[:, None] / (1j * w[None] - POLE) + FEEDTHROUGH[:, None]
    std[:, 1] = 1e-3
    if std_nan_at is not None:
        std[:, 1, std_nan_at] = np.nan  # not estimated at one frequency
    return write_frd(path, FRD(w, resp, std, {"harmonics": [0, 1, 2, 3], "opset": "test"}))


def fitted_poles(d):
    return np.array([complex(*p) for p in d["poles"]])


def test_default_fits_the_measured_channels(tmp_path, capsys):
    """Before issue 13 this failed ("no frequency where every selected channel is measured") without --channel."""
    frd = processing_like_frd(tmp_path / "opset.npz")
    assert main(["fit", str(frd), "--order", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["channels"] == [[0, 1], [1, 1], [2, 1], [3, 1]]
    assert d["n_points"] == 41
    assert abs(fitted_poles(d)[0] - POLE) < 1e-8


def test_channel_by_harmonic_and_text_output(tmp_path, capsys):
    frd = processing_like_frd(tmp_path / "opset.npz")
    assert main(["fit", str(frd), "--order", "1", "--channel", "1", "1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("order 1, 41 frequencies, channels (P, Q) [(1, 1)]")
    assert f"{POLE.real:+.6f} {POLE.imag:+.6f}i" in out


def test_channel_outside_the_file_names_the_valid_range(tmp_path, capsys):
    frd = processing_like_frd(tmp_path / "opset.npz")
    assert main(["fit", str(frd), "--channel", "5", "1"]) == 1
    err = capsys.readouterr().err
    assert err.strip() == (
        f"stallscope: error: {frd}: --channel 5 1: expected P in 0..3 and Q in 0..3 (the file's harmonics), got (5, 1)"
    )


def test_unmeasured_channel_lists_the_measured_ones(tmp_path, capsys):
    frd = processing_like_frd(tmp_path / "opset.npz")
    assert main(["fit", str(frd), "--channel", "2", "2"]) == 1
    err = capsys.readouterr().err
    assert "expected measured channels, got [(2, 2)] with no finite point" in err
    assert "measured: [(0, 1), (1, 1), (2, 1), (3, 1)]" in err and len(err.strip().splitlines()) == 1


def test_std_not_estimated_falls_back_to_unit_weights(tmp_path, capsys):
    frd = processing_like_frd(tmp_path / "opset.npz", std_nan_at=7)
    assert main(["fit", str(frd), "--order", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["notes"] == ["std not estimated (NaN or 0) at 4 of 164 points: unit weights"]
    assert abs(fitted_poles(d)[0] - POLE) < 1e-8


@pytest.mark.parametrize("channel", [[], ["--channel", "1", "1"]])
def test_siso_csv(tmp_path, capsys, channel):
    """A SISO CSV (frequency, re, im): its one channel, with or without `--channel 1 1` (which used to say
    "expected a channel within (1, 1), got (1, 1)")."""
    w = np.linspace(0.05, 2.0, 30)
    g = RESIDUES[1] / (1j * w - POLE)
    path = tmp_path / "g11.csv"
    path.write_text(
        "frequency,re,im\n"
        + "\n".join(f"{float(a)!r},{float(b.real)!r},{float(b.imag)!r}" for a, b in zip(w, g))
        + "\n"
    )
    assert main(["fit", str(path), "--order", "1", "--strictly-proper", *channel, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["channels"] == [[1, 1]] if channel else [[0, 0]]
    assert abs(fitted_poles(d)[0] - POLE) < 1e-8


def test_siso_csv_takes_one_channel(tmp_path, capsys):
    path = tmp_path / "g.csv"
    path.write_text("frequency,re,im\n0.1,1,0\n0.2,0.9,-0.1\n0.3,0.8,-0.2\n")
    assert main(["fit", str(path), "--channel", "1", "1", "--channel", "2", "2"]) == 1
    assert "expected one channel for a SISO file, got 2" in capsys.readouterr().err


def test_unreadable_csv_names_the_file(tmp_path, capsys):
    path = tmp_path / "g.csv"
    path.write_text("frequency,re,im\n0.1,one,0\n0.2,0.9,-0.1\n")
    assert main(["fit", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"stallscope: error: {path}: ") and "'one'" in err


# ---------------------------------------------------------------------------- issue 12 item 8: outside data
def eighteen_poles():
    """18 known poles (magnitudes 0.1..20 log-spaced, damping 0.05..0.2, both signs of frequency: complex-harmonic)
    and residues r_j = |p_j| e^{i j}: g(i w) = sum_j r_j / (i w - p_j), analytic."""
    k = np.arange(18)
    mag = 0.1 * 200.0 ** (k / 17)
    zeta = 0.05 + 0.15 * (k % 4) / 3
    sign = np.where(k % 2 == 0, 1.0, -1.0)
    poles = mag * (-zeta + 1j * sign * np.sqrt(1 - zeta**2))
    return poles, mag * np.exp(1j * k)


def eighteen_pole_frd(path, n_freq):
    poles, res = eighteen_poles()
    w = np.sort(np.concatenate([-np.geomspace(0.02, 40, n_freq // 2), np.geomspace(0.02, 40, n_freq - n_freq // 2)]))
    g = np.sum(res[None] / (1j * w[:, None] - poles[None]), axis=1)
    return write_frd(path, FRD(w, g, metadata={"source": "18 known poles"}))


def pole_error(true, fitted):
    """Largest distance of a true pole to its fitted partner (one-to-one matching), relative to |pole|."""
    from scipy.optimize import linear_sum_assignment

    cost = np.abs(true[:, None] - fitted[None, :]) / np.abs(true)[:, None]
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def test_top_of_the_candidate_range_is_warned(tmp_path, capsys):
    """`--orders 1-12` on an 18-pole system: the validation error still falls towards 12 (order 11 is chosen, 12
    is a little worse); said on stderr and in the JSON."""
    frd = eighteen_pole_frd(tmp_path / "p18.npz", 120)
    assert main(["fit", str(frd), "--orders", "1-12", "--json"]) == 0
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    sel = d["order_selection"]
    assert d["order"] == 11 and sel["at_top"] is True
    msg = (
        "select_order: chose 11, but the validation error still falls towards the largest candidate order 12 of "
        "1-12; the data may call for a higher order: widen the candidate orders"
    )
    assert any(w.startswith(msg) for w in sel["warnings"])
    assert f"stallscope: warning: {msg}" in cap.err


def _fit_eighteen_poles(tmp_path, capsys, n_freq):
    """``stallscope fit --json`` with the default orders on the 18-pole system at ``n_freq`` frequencies:
    (the JSON, its order selection, the captured output)."""
    assert main(["fit", str(eighteen_pole_frd(tmp_path / "p18.npz", n_freq)), "--json"]) == 0
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    return d, d["order_selection"], cap


def test_default_orders_follow_the_data_and_recover_18_poles(tmp_path, capsys):
    """Default orders: 1-12, then up to the largest order 120 frequencies determine (90 training points x 1 channel:
    2 (2 n + 1) <= 90, n <= 22); order 18 is chosen and its poles are the true ones (noise-free: 1e-8)."""
    d, sel, cap = _fit_eighteen_poles(tmp_path, capsys, 120)
    assert sel["max_supported_order"] == 22 and sel["orders"] == list(range(1, 23))
    assert d["order"] == 18 and sel["at_top"] is False and sel["warnings"] == []
    assert "warning" not in cap.err
    assert pole_error(eighteen_poles()[0], fitted_poles(d)) < 1e-8
    assert d["rms_relative"] < 1e-10


def test_default_orders_stop_at_what_the_data_determine_and_warn(tmp_path, capsys):
    """80 frequencies (60 training points: 2 (2 n + 1) <= 60, n <= 14) cannot determine 18 poles: the range grows from
    1-12 to 1-14 and stops there, and the warning says it is the data's limit."""
    d, sel, cap = _fit_eighteen_poles(tmp_path, capsys, 80)
    assert sel["max_supported_order"] == 14 and sel["orders"] == list(range(1, 15))
    assert d["order"] == 14 and sel["at_top"] is True
    assert (
        "stallscope: warning: select_order: chose 14, the largest candidate order of 1-14; the data may call for "
        "a higher order: the largest order the data support (60 training frequencies x 1 channel(s), two data "
        "values per parameter)"
    ) in cap.err


@pytest.mark.parametrize(
    "orders,expected",
    [
        ("12-1", "argument --orders: expected an ascending range A-B (A <= B), got '12-1'; write 1-12"),
        ("0-3", "argument --orders: expected orders >= 1, got 0 in '0-3'"),
        (
            "1-x",
            "argument --orders: expected orders as ascending ranges A-B or numbers, e.g. 1-12 or 2,4,6-8, got '1-x'",
        ),
    ],
)
def test_descending_orders_are_a_usage_error(tmp_path, capsys, orders, expected):
    """`--orders 12-1` used to become 1-12 silently."""
    frd = processing_like_frd(tmp_path / "opset.npz")
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(frd), "--orders", orders])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"stallscope fit: error: {expected}"


def test_improper_term(tmp_path, capsys):
    """G(s) = s E + D + sum r_j/(s - p_j), analytic: --improper recovers the poles, E and D (noise-free: 1e-8); without
    it the proper model of the same order misses by more than 1 %."""
    poles = np.array([-0.1 + 0.5j, -0.3 - 1.2j, -0.05 + 2.0j])
    res = np.array([0.5 + 0.1j, -0.2 + 0.4j, 0.3 - 0.2j])
    E, D = 0.2 - 0.05j, 0.4 + 0.1j
    w = np.linspace(-3, 3, 81)
    s = 1j * w
    g = E * s + D + np.sum(res[None] / (s[:, None] - poles[None]), axis=1)
    frd = write_frd(tmp_path / "improper.npz", FRD(w, g))
    assert main(["fit", str(frd), "--order", "3", "--improper", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert pole_error(poles, fitted_poles(d)) < 1e-8
    assert abs(complex(*d["improper"][0][0]) - E) < 1e-8 and abs(complex(*d["feedthrough"][0][0]) - D) < 1e-8
    assert d["rms_relative"] < 1e-10
    # zeros of s E + D + sum: roots of the numerator, analytic check through the data: G(zero) = 0
    zeros = np.array([complex(*z) for z in d["zeros"]["0,0"]])
    assert zeros.size == 4
    np.testing.assert_allclose(E * zeros + D + np.sum(res[None] / (zeros[:, None] - poles[None]), axis=1), 0, atol=1e-8)
    assert main(["fit", str(frd), "--order", "3", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rms_relative"] > 1e-2
    assert main(["fit", str(frd), "--order", "3", "--improper", "--strictly-proper"]) == 1
    assert "expected at most one of them" in capsys.readouterr().err


@pytest.mark.parametrize(
    "content,expected",
    [
        (b"frequency,re,im\n0.1,1,0\n", "the file is text (a CSV FRD needs the suffix .csv)"),
        (b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", "a single .npy array"),
        (b"\x00\x01\x02\xff binary", "the file is not a zip archive"),
    ],
)
def test_a_file_that_is_not_npz_names_the_file_and_never_suggests_pickles(tmp_path, capsys, content, expected):
    path = tmp_path / "g.npz"
    path.write_bytes(content)
    assert main(["fit", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"stallscope: error: g.npz: not an NPZ archive (numpy.savez, a zip of .npy arrays): ")
    assert expected in err and len(err.strip().splitlines()) == 1
    assert "pickle" not in err.lower()


def test_object_arrays_are_refused_without_unpickling(tmp_path, capsys, monkeypatch):
    """An NPZ with an object (pickled) array: refused, numpy's allow_pickle advice not repeated, never loaded."""
    from analysis.rigdata import frd as frd_module

    path = tmp_path / "obj.npz"
    np.savez(path, frequency=np.array([0.1, 0.2], dtype=object), response=np.array([1.0, 2.0]))
    calls = []
    real_load = np.load
    monkeypatch.setattr(frd_module.np, "load", lambda *a, **k: calls.append(k) or real_load(*a, **k))
    assert main(["fit", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == (
        "stallscope: error: obj.npz: frequency: expected a numeric array, got an object array "
        "(pickled data, never loaded)"
    )
    assert calls and all(k.get("allow_pickle") is False for k in calls)


def test_json_into_a_missing_folder_tree_is_refused_and_not_created(tmp_path, capsys):
    """Already refused before this issue (analysis.cli.check_json_target); here the nested tree is checked not to be
    created."""
    frd = processing_like_frd(tmp_path / "opset.npz")
    target = tmp_path / "no" / "such" / "fit.json"
    assert main(["fit", str(frd), "--order", "1", "--json", str(target)]) == 1
    err = capsys.readouterr().err
    assert err == (
        f"stallscope: error: --json {target}: expected a file in an existing folder, found no folder "
        f"{str(target.parent)!r}\n"
    )
    assert not (tmp_path / "no").exists()


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_superfluous_pole_does_not_overflow(tmp_path, capsys):
    """A real 18-pole system fitted at order 8 with the Chebyshev basis: the refinement used to drive one real pole
    to -4e156 (its term tends to a constant) until `RuntimeWarning: overflow` in the step test; poles now stay within
    analysis.sysid.refine.POLE_BOUND of the scaled band, and the fit still lowers the SK cost."""
    from analysis.sysid.refine import POLE_BOUND
    from analysis.sysid.synthetic import log_frequencies, random_system

    sysm = random_system(np.random.default_rng(1), 18, 1, 1, decades=3, f_min=0.05, real=True)
    w = log_frequencies(0.01, 200, 100)
    frd = write_frd(tmp_path / "r18.npz", FRD(w, sysm.frequency_response(w)))
    assert main(["fit", str(frd), "--order", "8", "--real", "--basis", "chebyshev", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert np.all(np.abs(fitted_poles(d)) <= POLE_BOUND * w.max())
    assert d["refined"] is True and d["rms_relative"] < 1
