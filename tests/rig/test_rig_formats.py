"""Readers of the raw formats: generated files validate; every corruption gives its own clear error."""

from __future__ import annotations

import hashlib
import shutil

import h5py
import numpy as np
import pandas as pd
import pytest

from analysis.rigdata import formats as F
from analysis.rigdata.formats import RawFormatError

FORCED = "forced_d19_p7.0_h1_w0.4000"


def test_every_generated_file_validates(ci_campaign):
    sheet = F.read_run_sheet(ci_campaign.run_sheet)
    assert set(sheet["kind"]) == set(F.RUN_KINDS)
    n = 0
    for run_id in sheet["run_id"]:
        n += len(F.validate_run(ci_campaign.raw / run_id)["files"])
    assert n >= 13


def test_hotwire_log_contents(ci_campaign):
    log = F.read_hotwire_log(ci_campaign.raw / FORCED / "hotwire.h5")
    assert log.voltages.shape == (log.n_samples, 16) and log.sample_rate == 500.0
    assert np.allclose(np.diff(log.sensor_angles_deg), 22.5)
    assert log.axial_station == pytest.approx(-0.6)
    assert log.counts.dtype == np.uint16
    assert np.allclose(log.voltages, log.counts * log.conversion + log.offset)
    assert log.rotor_speed_hz.mean() == pytest.approx(40.0, rel=2e-3)  # 2400 rpm from the 60-tooth pick-up
    assert log.start_time.startswith("1996-")
    with h5py.File(log.path, "r") as f:  # a unit on every dataset

        def check(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert "unit" in obj.attrs, name

        f.visititems(check)


def test_agv_log_contents(ci_campaign):
    agv = F.read_agv_log(ci_campaign.raw / FORCED / "agv.h5")
    hw = F.read_hotwire_log(ci_campaign.raw / FORCED / "hotwire.h5")
    assert agv.encoder_counts.shape[1] == 12 and agv.counts_per_rev == 4096 and agv.sample_rate == 2000.0
    F.check_trigger(hw, agv)
    # encoder quantization: deflections are multiples of 360/4096 deg
    assert np.allclose(agv.deflection_deg / (360 / 4096), np.round(agv.deflection_deg / (360 / 4096)))
    assert np.abs(agv.commanded_deg).max() <= 15.0 + 1e-6
    assert agv.reference_deg is None
    cl = F.read_agv_log(ci_campaign.raw / "forced_d19_m0.4_h1_w0.4000_DF" / "agv.h5")
    assert cl.reference_deg is not None and np.abs(cl.reference_deg).max() > 1.0


def test_scanivalve_units_are_converted(ci_campaign, tmp_path):
    src = ci_campaign.raw / "steady_d19_0.500" / "scanivalve.txt"
    scan = F.read_scanivalve(src)
    assert scan.unit == "inH2O"
    assert np.allclose(scan.table["pressure_Pa"], scan.table["pressure"] * F.PRESSURE_UNITS_PA["inH2O"])
    # the same scan written in psi reads back to the same pascals
    F.write_scanivalve(
        tmp_path / "s.txt",
        ports=scan.table["port"],
        channels=scan.table["channel"],
        pressures_Pa=scan.table["pressure_Pa"],
        unit="psi",
        screen_angle_deg=scan.screen_angle_deg,
        ambient_pressure_Pa=scan.ambient_pressure_Pa,
        ambient_temperature_K=scan.ambient_temperature_K,
        run_id="x",
        timestamp="t",
    )
    again = F.read_scanivalve(tmp_path / "s.txt")
    assert np.allclose(again.table["pressure_Pa"], scan.table["pressure_Pa"], rtol=1e-5, atol=1e-3)


# ------------------------------------------------------------------------------------------ corruptions
@pytest.fixture()
def run_copy(ci_campaign, tmp_path):
    dst = tmp_path / FORCED
    shutil.copytree(ci_campaign.raw / FORCED, dst)
    return dst


def _edit(path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


def test_truncated_hdf5(run_copy):
    p = run_copy / "hotwire.h5"
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(RawFormatError, match=r"hotwire\.h5: file: expected a readable HDF5 file.*truncated"):
        F.read_hotwire_log(p)


def test_missing_dataset(run_copy):
    _edit(run_copy / "hotwire.h5", lambda f: f.__delitem__("acquisition/rotor_pickup/data"))
    with pytest.raises(
        RawFormatError, match=r"hotwire\.h5: dataset 'acquisition/rotor_pickup/data': expected present, found missing"
    ):
        F.read_hotwire_log(run_copy / "hotwire.h5")


def _replace(f, name, data, keep_attrs=True):
    attrs = dict(f[name].attrs)
    del f[name]
    d = f.create_dataset(name, data=data)
    if keep_attrs:
        for k, v in attrs.items():
            d.attrs[k] = v


def test_fifteen_channels(run_copy):
    _edit(
        run_copy / "hotwire.h5",
        lambda f: _replace(f, "acquisition/hotwire/data", f["acquisition/hotwire/data"][:, :15]),
    )
    with pytest.raises(RawFormatError, match=r"expected 16 channels .* found 15 channels"):
        F.read_hotwire_log(run_copy / "hotwire.h5")


def test_nan_burst(run_copy):
    def burst(f):
        v = f["acquisition/hotwire/data"][()].astype(float)
        v[100:140, :] = np.nan
        _replace(f, "acquisition/hotwire/data", v)

    _edit(run_copy / "hotwire.h5", burst)
    with pytest.raises(
        RawFormatError, match=r"expected finite values, found 640 NaN/inf values \(first at index \(100, 0\)\)"
    ):
        F.read_hotwire_log(run_copy / "hotwire.h5")


def test_nan_burst_in_throttle(run_copy):
    def burst(f):
        v = f["acquisition/throttle/data"][()]
        v[10:20] = np.nan
        _replace(f, "acquisition/throttle/data", v)

    _edit(run_copy / "hotwire.h5", burst)
    with pytest.raises(RawFormatError, match=r"acquisition/throttle/data'.*10 NaN"):
        F.read_hotwire_log(run_copy / "hotwire.h5")


def test_wrong_sample_rate(run_copy):
    _edit(run_copy / "hotwire.h5", lambda f: f["acquisition/hotwire/starting_time"].attrs.__setitem__("rate", 1000.0))
    with pytest.raises(RawFormatError, match=r"attribute 'rate': expected 500 Hz, found 1000.0 Hz"):
        F.read_hotwire_log(run_copy / "hotwire.h5")


def test_encoder_trigger_mismatch(run_copy):
    _edit(run_copy / "agv.h5", lambda f: f["acquisition/trigger/time"].attrs.__setitem__("trigger_id", 12345678))
    F.read_agv_log(run_copy / "agv.h5")  # the file alone is fine ...
    with pytest.raises(
        RawFormatError, match=r"agv\.h5: .*'trigger_id': expected \d+ \(the trigger of hotwire\.h5\), found 12345678"
    ):
        F.validate_run(run_copy)  # ... but it belongs to another acquisition


def test_encoder_trigger_outside_record(run_copy):
    _edit(
        run_copy / "agv.h5", lambda f: _replace(f, "acquisition/trigger/time", f["acquisition/trigger/time"][()] + 1e3)
    )
    with pytest.raises(
        RawFormatError, match=r"agv\.h5: dataset 'acquisition/trigger/time': expected a time within the record"
    ):
        F.read_agv_log(run_copy / "agv.h5")


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            lambda t: t.replace("# unit: inH2O", "# unit: bar"),
            r"header field 'unit': expected one of \[.*\], found 'bar'",
        ),
        (lambda t: t.replace("# unit: inH2O\n", ""), r"header field 'unit': expected present, found missing"),
    ],
)
def test_scanivalve_undeclared_unit(ci_campaign, tmp_path, edit, message):
    p = tmp_path / "scanivalve.txt"
    p.write_text(edit((ci_campaign.raw / "steady_d19_0.500" / "scanivalve.txt").read_text()))
    with pytest.raises(RawFormatError, match=message):
        F.read_scanivalve(p)


def test_scanivalve_bad_value(ci_campaign, tmp_path):
    text = (ci_campaign.raw / "steady_d19_0.500" / "scanivalve.txt").read_text().splitlines()
    i = next(k for k, line in enumerate(text) if line.startswith("5\t"))
    text[i] = "5\tupstream_static_05\tNaN"
    p = tmp_path / "scanivalve.txt"
    p.write_text("\n".join(text) + "\n")
    with pytest.raises(RawFormatError, match=r"column 'pressure' \(port 5\): expected a finite number"):
        F.read_scanivalve(p)


def test_duplicate_run_id(ci_campaign, tmp_path):
    df = F.read_run_sheet(ci_campaign.run_sheet)
    bad = pd.concat([df, df.iloc[[3]]], ignore_index=True)
    F.write_run_sheet(bad, tmp_path / "runs.tsv")
    with pytest.raises(
        RawFormatError, match=rf"column 'run_id': expected unique run ids, found duplicate run id '{df['run_id'][3]}'"
    ):
        F.read_run_sheet(tmp_path / "runs.tsv")


def test_run_sheet_missing_column_and_bad_kind(ci_campaign, tmp_path):
    df = F.read_run_sheet(ci_campaign.run_sheet)
    df.drop(columns=["mean_flow"]).to_csv(tmp_path / "a.tsv", sep="\t", index=False)
    with pytest.raises(RawFormatError, match=r"column\(s\) \['mean_flow'\]: expected present"):
        F.read_run_sheet(tmp_path / "a.tsv")
    df.loc[0, "kind"] = "surge"
    F.write_run_sheet(df, tmp_path / "b.tsv")
    with pytest.raises(RawFormatError, match=r"column 'kind' .*found 'surge'"):
        F.read_run_sheet(tmp_path / "b.tsv")


def test_readers_open_read_only(ci_campaign):
    p = ci_campaign.raw / FORCED / "hotwire.h5"
    before = hashlib.sha256(p.read_bytes()).hexdigest()
    F.read_hotwire_log(p)
    F.validate_run(ci_campaign.raw / FORCED)
    assert hashlib.sha256(p.read_bytes()).hexdigest() == before


# ------------------------------------------------------------------------------------------ determinism
def _hashes(root):
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_same_seed_gives_byte_identical_files(ci_campaign, tmp_path):
    """Re-simulate a few runs (shortened) twice and compare every file's SHA-256."""
    from analysis.rig.campaign import simulate_campaign

    sheet = ci_campaign.sheet.copy()
    pick = ["cal_d19_1", "forced_d19_m0.4_h1_w0.4000_DF", "noise_uniform_p1.0", "profile_d19_0.500"]
    sheet = sheet[sheet["run_id"].isin(pick)].copy()
    sheet["duration_s"] = np.minimum(sheet["duration_s"], 2.0)
    sheet["settle_s"] = 0.0
    for k in ("a", "b"):
        simulate_campaign(ci_campaign.config, "ci", sheet, tmp_path / k / "raw", tmp_path / k / "truth", jobs=1)
    ha, hb = _hashes(tmp_path / "a"), _hashes(tmp_path / "b")
    assert len(ha) > 20 and ha == hb
    # a different seed changes the data
    sheet["seed"] += 1
    simulate_campaign(ci_campaign.config, "ci", sheet, tmp_path / "c" / "raw", tmp_path / "c" / "truth", jobs=1)
    hc = _hashes(tmp_path / "c")
    assert ha["raw/noise_uniform_p1.0/hotwire.h5"] != hc["raw/noise_uniform_p1.0/hotwire.h5"]
