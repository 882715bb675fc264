"""The raw-log readers read each HDF5 attribute they use once (slice P3 of issue 11): what they return is what h5py
reads from the file directly, and a missing attribute or non-finite sample is still refused naming it."""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from analysis.rigdata import formats as rf

sys.path.insert(0, str(Path(__file__).parents[1] / "processing"))
import synthetic_raw as syn  # noqa: E402


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return syn.write_forced_run(tmp_path_factory.mktemp("raw"), duration_s=2.0)[0]


def _plain(v):
    return v.decode() if isinstance(v, bytes) else v.item() if isinstance(v, np.generic) else v


def test_hotwire_log_as_h5py_reads_it(run_dir):
    hw = rf.read_hotwire_log(run_dir / "hotwire.h5")
    with h5py.File(run_dir / "hotwire.h5", "r") as f:
        d = f["acquisition/hotwire/data"]
        np.testing.assert_array_equal(hw.counts, d[()])
        assert (hw.adc_bits, hw.conversion, hw.offset) == (
            d.attrs["adc_bits"],
            d.attrs["conversion"],
            d.attrs["offset"],
        )
        np.testing.assert_array_equal(hw.voltages, d[()].astype(float) * d.attrs["conversion"] + d.attrs["offset"])
        assert hw.sample_rate == f["acquisition/hotwire/starting_time"].attrs["rate"]
        p = f["acquisition/rotor_pickup/data"]
        assert (hw.rotor_pickup_volts_per_hz, hw.rotor_pickup_teeth) == (p.attrs["volts_per_hz"], p.attrs["teeth"])
        assert hw.trigger_id == f["acquisition/trigger/time"].attrs["trigger_id"]
        assert hw.attrs == {k: _plain(v) for k, v in f.attrs.items()}
        assert list(hw.attrs) == list(f.attrs)
        assert hw.start_time == _plain(f.attrs["session_start_time"])


def test_agv_log_as_h5py_reads_it(run_dir):
    agv = rf.read_agv_log(run_dir / "agv.h5")
    with h5py.File(run_dir / "agv.h5", "r") as f:
        np.testing.assert_array_equal(agv.encoder_counts, f["acquisition/encoder/data"][()])
        assert agv.counts_per_rev == f["acquisition/encoder/data"].attrs["counts_per_rev"]
        np.testing.assert_array_equal(agv.commanded_deg, f["acquisition/commanded/data"][()].astype(float))
        assert agv.trigger_id == f["acquisition/trigger/time"].attrs["trigger_id"]
        assert agv.attrs == {k: _plain(v) for k, v in f.attrs.items()}


def test_missing_attribute_and_nan_samples_refused(run_dir, tmp_path):
    bad = tmp_path / "hotwire.h5"
    bad.write_bytes((run_dir / "hotwire.h5").read_bytes())
    with h5py.File(bad, "r+") as f:
        del f["acquisition/rotor_pickup/data"].attrs["teeth"]
    with pytest.raises(rf.RawFormatError, match="rotor_pickup/data' attribute 'teeth'.*missing"):
        rf.read_hotwire_log(bad)
    agv = tmp_path / "agv.h5"
    agv.write_bytes((run_dir / "agv.h5").read_bytes())
    with h5py.File(agv, "r+") as f:
        cmd = f["acquisition/commanded/data"]
        assert cmd.dtype == np.float32  # tested for finiteness as stored
        values = cmd[()]
        values[7, 3] = np.nan
        values[9, 0] = np.inf
        cmd[...] = values
    with pytest.raises(rf.RawFormatError, match=r"2 NaN/inf values \(first at index \(7, 3\)\)"):
        rf.read_agv_log(agv)
