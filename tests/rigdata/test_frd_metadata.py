"""FRD metadata and flags never hold numpy reprs (``np.float64(0.5)``, ``np.int64(4)``): numpy scalars are written as
Python numbers, reprs inside strings as plain text, and old files are cleaned when read back (issue 12 item 8)."""

from __future__ import annotations

import json

import numpy as np

from analysis.rigdata.frd import FRD, read_frd, write_frd

W = np.array([-1.0, 0.5, 2.0])
G = 1.0 / (1j * W + 0.3)


def test_numpy_scalars_are_written_as_python_numbers(tmp_path):
    meta = {
        "phi": np.float64(0.5),
        "n_runs": np.int64(4),
        "open_loop": np.bool_(True),
        "harmonics": np.arange(3),
        "nested": {"gain": [np.float32(0.25)]},
        np.int64(7): "numpy key",
        "pair": (np.float64(1.5), 2),
    }
    flags = [f"points {[np.float64(0.5), np.int64(4)]} dropped", np.float64(0.125), f"{np.float64(2.5)!r} omega_r"]
    path = write_frd(tmp_path / "g.npz", FRD(W, G, metadata=meta, flags=flags))
    raw = str(np.load(path)["metadata"])
    assert "np." not in raw
    back = json.loads(raw)
    assert back["phi"] == 0.5 and type(back["phi"]) is float
    assert back["n_runs"] == 4 and type(back["n_runs"]) is int
    assert back["open_loop"] is True
    assert back["harmonics"] == [0, 1, 2] and back["nested"] == {"gain": [0.25]} and back["7"] == "numpy key"
    assert back["pair"] == [1.5, 2]
    assert back["flags"] == ["points [0.5, 4] dropped", "0.125", "2.5 omega_r"]
    assert read_frd(path).flags == back["flags"]


def test_numpy_reprs_in_an_old_file_are_cleaned_when_read(tmp_path):
    path = tmp_path / "old.npz"
    meta = {"note": "phi = np.float64(0.47), n = np.int64(3), ok = np.True_", "flags": ["np.float64(-0.25) omega_r: x"]}
    np.savez(path, frequency=W, response=G[None, None], metadata=json.dumps(meta))
    frd = read_frd(path)
    assert frd.metadata["note"] == "phi = 0.47, n = 3, ok = True"
    assert frd.flags == ["-0.25 omega_r: x"]
