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
    assert err.strip() == (f"stallscope: error: {frd}: --channel 5 1: expected P in 0..3 and Q in 0..3 "
                           "(the file's harmonics), got (5, 1)")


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
    path.write_text("frequency,re,im\n" + "\n".join(f"{float(a)!r},{float(b.real)!r},{float(b.imag)!r}" for a, b in zip(w, g)) + "\n")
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
