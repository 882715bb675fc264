"""write_interim / write_processed keep in memory what their readers would read back from the file just written
(slice P3 of issue 11): the kept copy must be exactly the reader's own result on that file — same types, dtypes,
memory order and bits (NaN included) — and a batch's next read must not open the file."""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pandas as pd
import pytest

from analysis.processing import ingest, pipeline

import synthetic_raw as syn


def assert_same(a, b, where="value"):
    """``a`` and ``b`` are the same objects of the same types: arrays bit for bit with their dtype and C order."""
    assert type(a) is type(b), f"{where}: {type(a)} vs {type(b)}"
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, f"{where}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}"
        assert a.flags.c_contiguous and b.flags.c_contiguous, f"{where}: memory order"
        assert a.tobytes() == b.tobytes(), f"{where}: values differ"
    elif isinstance(a, pd.DataFrame):
        assert list(a.columns) == list(b.columns), where
        for c in a.columns:
            assert a[c].dtype == b[c].dtype, f"{where}[{c}]: {a[c].dtype} vs {b[c].dtype}"
            if a[c].dtype.kind != "O":
                assert_same(a[c].to_numpy(), b[c].to_numpy(), f"{where}[{c}]")
            else:
                assert_same(a[c].tolist(), b[c].tolist(), f"{where}[{c}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), f"{where}: keys {list(a)} vs {list(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{where}: length"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, float):
        assert a == b or (np.isnan(a) and np.isnan(b)), f"{where}: {a!r} vs {b!r}"
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


def _no_hdf5(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the file was opened: the batch's next read should come from memory")

    monkeypatch.setattr(h5py, "File", refuse)


@pytest.mark.parametrize("defects", [{}, {"dead_wire": 5, "nan_burst": (3000, 3100), "direction": "counter"}])
def test_interim_and_processed_kept_as_read_back(tmp_path, monkeypatch, defects):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw", duration_s=8.0, **defects)
    data = ingest.ingest_run(run_dir)
    interim = ingest.write_interim(data, tmp_path / "interim" / "run.h5")
    fresh = ingest._read_interim(interim)  # the file's own contents
    with monkeypatch.context() as m:
        _no_hdf5(m)
        kept = ingest.read_interim(interim)
    assert_same(kept, fresh, "interim")
    assert kept.records[0].agv_deg is not None and kept.records[0].clock is not None  # a forced run's record

    p = pipeline.process_run(kept, syn.king_fits(), mean_radius_m=syn.R_MEAN, vane_sector_deg=30.0)
    processed = pipeline.write_processed(p, tmp_path / "processed" / "run.h5")
    fresh_p = pipeline._read_processed(processed)
    with monkeypatch.context() as m:
        _no_hdf5(m)
        kept_p = pipeline.read_processed(processed)
    assert_same(kept_p, fresh_p, "processed")


def _hand_made_run(temperature_K, clock) -> ingest.RunData:
    """A run with what the ingest rarely makes: scans, numpy scalars, float32 and Fortran-ordered series, NaN."""
    rng = np.random.default_rng(3)
    n = 257
    volt = np.asfortranarray(rng.normal(2.0, 0.1, (n, 16)))
    volt[5:9, 3] = np.nan
    rec = ingest.HotwireRecord(
        "hotwire_002.h5",
        np.arange(n) / np.float64(500.0),
        volt,
        np.full(n, 40.0, np.float32),
        rng.uniform(0.3, 0.4, n),
        np.float64(12.5),
        0.0,
        agv_deg=rng.normal(0.0, 2.0, (12, n)).T,  # a transposed view, as a column-major reader gives it
        commanded_deg=None,
        reference_deg=np.zeros((n, 12)),
        clock=clock,
        temperature_K=temperature_K,
    )
    table = pd.DataFrame(
        {
            "port": np.arange(4, dtype=np.int32),
            "channel": ["pitot_total_01", "pitot_static_01", "wall_01", "ambient"],
            "pressure_Pa": [512.25, -3.5, np.nan, 0.0],
            "unit_note": ["", "", "", ""],  # not stored
        }
    )
    scan = {
        "name": "scan_000.csv",
        "screen_angle_deg": np.float64(-7.5),
        "ambient_pressure_Pa": 101325,
        "ambient_temperature_K": 293.15,
        "table": table,
    }
    return ingest.RunData(
        "hand_made",
        {"kind": "noise", "mean_flow": np.float64(0.5), "seed": np.int64(7), "end_flow": float("nan"), "note": None},
        np.float32(500.0),
        np.arange(16) * 22.5,
        -0.6,
        None,
        [rec],
        [scan, {**scan, "name": "scan_001.csv"}],
        [np.int64(4)],
        ["a flag with unicode: φ ≥ 0.3"],
        [{"severity": "flag", "file": "hotwire_002.h5", "found": 1.5}],
    )


@pytest.mark.parametrize(
    "temperature_K, clock",
    [(None, None), (296.4, ingest.ClockAlignment(0.3, 1.00004, "trigger only", 0, float("nan"), 2.1e-5))],
)
def test_hand_made_interim_kept_as_read_back(tmp_path, monkeypatch, temperature_K, clock):
    path = ingest.write_interim(_hand_made_run(temperature_K, clock), tmp_path / "hand.h5")
    fresh = ingest._read_interim(path)
    with monkeypatch.context() as m:
        _no_hdf5(m)
        kept = ingest.read_interim(path)
    assert_same(kept, fresh, "interim")
    assert len(kept.scans) == 2 and kept.scans[0]["table"]["channel"].tolist()[0] == "pitot_total_01"


def test_an_unusable_processed_run_kept_as_read_back(tmp_path, monkeypatch):
    data = _hand_made_run(None, None)
    p = pipeline.unusable_run(data, "only 5 usable hot-wires", ["flag 1"])
    path = pipeline.write_processed(p, tmp_path / "unusable.h5")
    fresh = pipeline._read_processed(path)
    with monkeypatch.context() as m:
        _no_hdf5(m)
        kept = pipeline.read_processed(path)
    assert_same(kept, fresh, "processed")
    assert kept.unusable == "only 5 usable hot-wires" and kept.agv is None


def test_a_file_rewritten_elsewhere_is_read_again(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw", duration_s=4.0)
    data = ingest.ingest_run(run_dir)
    path = ingest.write_interim(data, tmp_path / "run.h5")
    with h5py.File(path, "r+") as f:  # another writer changes the file: a new version, read from the file
        f.attrs["flags"] = '["changed on disk"]'
    assert ingest.read_interim(path).flags == ["changed on disk"]


def test_forced_run_reader_reads_what_the_correlation_uses(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw", duration_s=8.0)
    data = ingest.ingest_run(run_dir)
    p = pipeline.process_run(data, syn.king_fits(), mean_radius_m=syn.R_MEAN, vane_sector_deg=30.0)
    path = pipeline.write_processed(p, tmp_path / "run.h5")
    full, part = pipeline._read_processed(path), pipeline.read_forced_run(path)
    skipped = {"time", "tau", "phi", "harmonics", "valid", "mean_phi", "sensor_angles_deg", "out_of_range"}
    for f in dataclasses.fields(full):
        if f.name in skipped:
            assert getattr(part, f.name) is None, f.name
        else:
            assert_same(getattr(part, f.name), getattr(full, f.name), f.name)
    rc_full, fl_full = pipeline.correlate_forced_run(full, anti_alias={"order": 4, "cutoff_hz": 200.0})
    rc_part, fl_part = pipeline.correlate_forced_run(part, anti_alias={"order": 4, "cutoff_hz": 200.0})
    assert fl_part == fl_full
    for name in ("u_plus", "u_minus", "y_plus", "y_minus", "noise_plus", "noise_minus"):
        assert_same(np.asarray(getattr(rc_part, name)), np.asarray(getattr(rc_full, name)), name)
    assert rc_part.meta == rc_full.meta


def test_a_file_read_every_run_stays_in_memory(tmp_path, monkeypatch):
    """The calibration JSON, read by every run of a batch and its report, is parsed once although each run keeps its
    own interim and processed files in memory too (the least recently used entry goes first)."""
    cal = tmp_path / "calibration.json"
    pipeline.save_calibration(syn.king_fits(), cal, {"runs": ["cal_1"]})
    parsed = []
    real = pipeline._parse_json
    monkeypatch.setattr(pipeline, "_parse_json", lambda path: parsed.append(path) or real(path))
    monkeypatch.setattr(pipeline._parse_json, "__qualname__", "_parse_json", raising=False)
    for i in range(6):  # a run: two new files, the calibration read before and after them
        assert pipeline.read_calibration_json(cal)["runs"] == ["cal_1"]
        for name in ("interim", "processed"):
            path = tmp_path / f"{name}_{i}.txt"
            path.write_text(str(i))
            ingest.read_once(path, lambda p: p.read_text())
        fits = pipeline.load_calibration(cal)
        assert [f.A for f in fits] == [f.A for f in syn.king_fits()]
    assert len(parsed) == 1


def test_remembering_a_missing_file_does_nothing(tmp_path):
    ingest.remember_read(tmp_path / "gone.h5", ingest._read_interim, "value")  # no error
    with pytest.raises(FileNotFoundError):
        ingest.read_interim(tmp_path / "gone.h5")
