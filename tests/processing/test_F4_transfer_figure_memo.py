"""The transfer-figure step reads each FRD file once and solves the model once per operating point.

``make_transfer_figures`` draws the main set in Figs 4.18-4.21 and again in 4.23-4.26, and the uniform-flow set
beside the main one and again in Fig. 5.6: the FRD loader keeps what it read, and ``_model_for`` with a memo hands
the same (read-only) G to every figure at that point. The model's G is checked against the linear model's own
transfer function (analysis.model), computed without the memo.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.processing import steps
from analysis.rigdata.frd import FRD, write_frd

PROC = {"compressor": "config/compressors/mit_three_stage.yaml", "model": {}}
META = {"distortion_magnitude": 0.0, "distortion_extent_deg": 120.0, "mean_flow": 0.47}


def test_frd_loader_reads_each_set_once(tmp_path, monkeypatch):
    freq = np.array([-0.5, 0.5])
    write_frd(tmp_path / "a.npz", FRD(freq, np.ones((4, 4, 2), complex), metadata={"opset": "a"}))
    write_frd(tmp_path / "empty.npz", FRD(np.zeros(0), np.zeros((4, 4, 0), complex), metadata={"empty": "none"}))
    reads = []
    real = steps.read_frd
    monkeypatch.setattr(steps, "read_frd", lambda p: reads.append(p.name) or real(p))
    load = steps._frd_loader(tmp_path)
    first, again = load("a"), load("a")
    assert first is again and np.array_equal(first.frequency, freq)
    assert load("empty") is None and load("empty") is None and load(None) is None
    assert reads == ["a.npz", "empty.npz"]


def test_model_for_solves_an_operating_point_once(monkeypatch):
    from analysis.processing import model_overlay as mo

    omega = np.linspace(-3.0, 3.0, 31)
    _, lin = mo.linear_model(PROC["compressor"], 0.0, 120.0, 0.47, settings=steps._model_settings(PROC))
    reference = lin.transfer_function(omega, outputs=(0, 1, 2, 3), inputs=(0, 1, 2, 3))
    calls = []
    real = mo.model_transfer
    monkeypatch.setattr(mo, "model_transfer", lambda lin, w: calls.append(1) or real(lin, w))
    memo: dict = {}
    w1, g1 = steps._model_for(META, PROC, omega, memo)
    w2, g2 = steps._model_for(dict(META), PROC, omega, memo)
    assert w1 is omega and g1 is g2 and len(calls) == 1
    np.testing.assert_array_equal(g1, reference)
    with pytest.raises(ValueError):
        g1[0, 0, 0] = 0.0  # shared by the figures: read-only
    _, g3 = steps._model_for({**META, "mean_flow": 0.5}, PROC, omega, memo)
    assert len(calls) == 2 and not np.array_equal(g3, g1)
