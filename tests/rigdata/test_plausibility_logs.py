"""Plausibility (sense) checks of the hot-wire and AGV logs (issue 9 items 4-5, issue 15 item 2).

Each bad case corrupts a copy of a ``ci_campaign`` run (or writes a small file with h5py) the way the issue
describes and checks that ingest raises an error, or flags with the number, naming the file, the field and
expected vs found. The false-alarm check ingests every run of the simulated campaign and asserts that no
plausibility finding fires on clean data.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from analysis.processing import ProcessingError
from analysis.processing import ingest
from analysis.rigdata import plausibility as pl
from analysis.rigdata.description import RigConfig
from analysis.rigdata.formats import RawFormatError, read_agv_log, read_hotwire_log

REPO = Path(__file__).resolve().parents[2]
RIG = REPO / "config" / "rigs" / "mit_three_stage.yaml"
FORCED = "forced_d19_p7.0_h1_w0.4000"
CLOSED = "forced_d19_m0.4_h1_w0.4000_DF"
NOISE = "noise_d19_p1.0"
CAL = "cal_d19_1"


def _config_thresholds():
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    return cfg["processing"]["plausibility"]


def _ingest(run_dir):
    return ingest.ingest_run(run_dir, rig=RIG, thresholds=_config_thresholds())


@pytest.fixture()
def copy_run(ci_campaign, tmp_path):
    def make(run_id=FORCED):
        dst = tmp_path / "camp" / run_id
        shutil.copytree(ci_campaign.raw / run_id, dst)
        return dst

    return make


def _edit(path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


def _replace(f, name, data):
    attrs = dict(f[name].attrs)
    del f[name]
    d = f.create_dataset(name, data=data)
    for k, v in attrs.items():
        d.attrs[k] = v


def _raises(fn, exc, pattern):
    with pytest.raises(exc) as info:
        fn()
    msg = str(info.value)
    assert re.search(pattern, msg, re.S), msg
    return msg


# ------------------------------------------------------------------------------------------ false alarms
def test_schema_defaults_are_the_module_defaults():
    """One set of numbers: the schema's defaults, the config block and plausibility.DEFAULTS agree."""
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "processing.schema.yaml").read_text())
    props = schema["properties"]["plausibility"]["properties"]
    assert {k: v["default"] for k, v in props.items()} == pl.DEFAULTS
    assert _config_thresholds() == pl.DEFAULTS
    assert all("description" in v for v in props.values())
    with pytest.raises(ValueError, match=r"processing.plausibility: unknown key\(s\) \['angle_tol'\]"):
        pl.resolve_thresholds({"angle_tol": 1.0})


def test_clean_campaign_raises_no_plausibility_finding(ci_campaign):
    """False-alarm check: every run of the simulated ci campaign passes every check without a finding."""
    fired, n = {}, 0
    for run_id in ci_campaign.sheet["run_id"]:
        data = _ingest(ci_campaign.raw / run_id)
        n += 1
        if data.plausibility:
            fired[run_id] = [f["field"] + ": " + f["found"] for f in data.plausibility]
        assert data.dead_wires == [], (run_id, data.flags)
        assert not any("np." in f for f in data.flags), data.flags  # plain strings, no numpy reprs
    assert n == len(ci_campaign.sheet) and n >= 13
    assert fired == {}


def test_clock_fits_of_the_campaign_within_documented_ranges(ci_campaign):
    """Independent check of the thresholds' margin: the step-derived clocks of the simulated runs sit inside the
    documented +-80 ppm / +-0.5 s, the command steps within half a controller tick of a DAQ tick, the trigger latch
    within [0, 1] tick, and the log margins within 1 ms of the documented 50 ms."""
    rig = RigConfig.from_yaml(RIG)
    n = 0
    for run_id in ci_campaign.runs("forced"):
        d = ci_campaign.raw / run_id
        hw, agv = read_hotwire_log(d / "hotwire.h5"), read_agv_log(d / "agv.h5")
        c = ingest.align_agv_clock(
            agv.time, agv.commanded_deg, agv.trigger_time, hw.trigger_time, hw.time[0], 500.0, 2000.0
        )
        assert c.method == "command steps"
        assert -80.0 - 25.0 <= c.drift_ppm <= 80.0 + 25.0
        _, r = pl.command_step_residuals(agv.time, agv.commanded_deg, c, hw.time[0], 500.0, 2000.0)
        assert np.max(np.abs(r)) < 0.25e-3 + 3 * c.timing_std_s + 1e-6
        lag = agv.trigger_time - (c.offset + c.rate * hw.trigger_time)
        assert -3 * c.timing_std_s - 1e-6 <= lag <= 0.5e-3 + 3 * c.timing_std_s + 1e-6
        lead = hw.time[0] - c.to_daq(agv.time[0])
        assert abs(lead - 0.05) < 1e-3
        assert pl.check_agv_clock(agv, hw, c, rig=rig, thresholds=pl.DEFAULTS) == []
        n += 1
    assert n >= 5


# ------------------------------------------------------------------------------------------ 1. angles
def test_sensor_angles_in_radians_labelled_deg(copy_run):
    run = copy_run()
    _edit(
        run / "hotwire.h5",
        lambda f: _replace(
            f, "acquisition/hotwire/sensor_angles", np.deg2rad(f["acquisition/hotwire/sensor_angles"][()])
        ),
    )
    msg = _raises(
        lambda: _ingest(run),
        RawFormatError,
        r"hotwire\.h5: dataset 'acquisition/hotwire/sensor_angles': expected the rig description's angles \+-0\.5 deg "
        r".*mit_three_stage\.yaml: \[0, 22\.5, 45, \.\.\., 292\.5, 315, 337\.5\] deg\), found \[0, 0\.3927, 0\.7854.*"
        r"deg off at HW\d\d .*radians, labelled 'deg'",
    )
    assert str(run / "hotwire.h5") in msg


def test_vane_angles_in_radians_labelled_deg(copy_run):
    run = copy_run()
    _edit(
        run / "agv.h5", lambda f: _replace(f, "acquisition/vane_angles", np.deg2rad(f["acquisition/vane_angles"][()]))
    )
    _raises(
        lambda: _ingest(run),
        RawFormatError,
        r"agv\.h5: dataset 'acquisition/vane_angles': expected the rig description's angles \+-0\.5 deg .*\[15, 45, 75, .*"
        r"found \[0\.2618, .*radians, labelled 'deg'",
    )


# ------------------------------------------------------------------------------------------ 2. triggers
def test_hotwire_trigger_inside_the_record(copy_run):
    run = copy_run()
    _edit(
        run / "hotwire.h5", lambda f: _replace(f, "acquisition/trigger/time", f["acquisition/trigger/time"][()] + 1.0)
    )
    _raises(
        lambda: _ingest(run),
        RawFormatError,
        r"hotwire\.h5: dataset 'acquisition/trigger/time': expected the first sample of the record, \d+\.\d{6} s "
        r"\(\+-1 ms\), found \d+\.\d{6} s, \+1000\.000 ms = sample 500\.0 of 5000",
    )


@pytest.mark.parametrize("run_id", [FORCED, CLOSED])
def test_agv_trigger_off_by_12_3_ms(copy_run, run_id):
    run = copy_run(run_id)
    _edit(
        run / "agv.h5", lambda f: _replace(f, "acquisition/trigger/time", f["acquisition/trigger/time"][()] + 12.3e-3)
    )
    _raises(
        lambda: _ingest(run),
        ProcessingError,
        r"agv\.h5: dataset 'acquisition/trigger/time': expected a controller tick .*found \d+\.\d+ s = tick \d+\.\d{3}, "
        r"0\.(200|300) ms off the grid",
    )


def test_agv_trigger_off_by_whole_daq_ticks_is_flagged(copy_run):
    """12 ms = 6 DAQ ticks: on the grid and absorbed by the step mapping; the documented 50 ms lead shows it."""
    run = copy_run()
    _edit(
        run / "agv.h5", lambda f: _replace(f, "acquisition/trigger/time", f["acquisition/trigger/time"][()] + 12.0e-3)
    )
    data = _ingest(run)
    hits = [f for f in data.flags if "AGV log start" in f]
    assert hits, data.flags
    m = re.search(
        r"agv\.h5: AGV log start on the aligned clock: expected 50 ms before the hot-wire record of hotwire\.h5 "
        r"\(\+-3\.5 ms\), found (\d+\.\d+) ms \(([+-]\d+\.\d+) ms from the documented value: the AGV trigger or the clock "
        r"mapping is off by that much\)",
        hits[0],
    )
    assert m, hits[0]
    assert float(m.group(2)) == pytest.approx(12.0, abs=0.6)


# ------------------------------------------------------------------------------------------ 3. encoder glitch
def test_encoder_glitch(copy_run):
    run = copy_run()

    def glitch(f):
        c = f["acquisition/encoder/data"][()]
        c[7000, 4] += 2**30
        _replace(f, "acquisition/encoder/data", c)

    _edit(run / "agv.h5", glitch)
    _raises(
        lambda: _ingest(run),
        RawFormatError,
        r"agv\.h5: dataset 'acquisition/encoder/data' vane 5 \(135 deg\): expected steps of at most \d+ counts \(\d+\.\d+ deg\) "
        r"per sample \(servo: omega_n = 518 rad/s, \+-15 deg, 2000 Hz\), found a step of [+-]10737\d+ counts .* between samples "
        r"(6999 and 7000|7000 and 7001) \(2 such steps\)",
    )


# ------------------------------------------------------------------------------------------ 4. controller reset
def _drop_samples(f, start, count):
    """A controller reset mid-log: ``count`` samples lost from ``start``; the file's time axis runs on."""
    for name in ("acquisition/encoder/data", "acquisition/commanded/data", "acquisition/reference/data"):
        if name in f:
            x = f[name][()]
            _replace(f, name, np.concatenate([x[:start], x[start + count :]]))


def test_controller_reset_mid_log(copy_run):
    run = copy_run()
    _edit(run / "agv.h5", lambda f: _drop_samples(f, 9000, 75))  # 37.5 ms lost: the DAQ grid shifts by 1.5 ms mod 2 ms
    _raises(
        lambda: _ingest(run),
        ProcessingError,
        r"agv\.h5: dataset 'acquisition/commanded/data': expected (every command step within 0\.5 ms of a DAQ tick on the "
        r"aligned clock .*found steps up to \d\.\d+ ms off; the step pattern shifts by [+-]\d\.\d+ ms \(mod 2 ms\) at sample 9\d\d\d|"
        r"command steps at least one DAQ tick \(2 ms\) apart on the controller clock, found 0\.500 ms between the steps at samples "
        r"9000 and 9001) .*controller reset",
    )


def test_controller_clock_jumping_forward(copy_run):
    """The controllers' clock restarts 1 ms late (2 samples repeated): the steps after it sit 1 ms off the DAQ grid
    (one line through both parts needs a drift of about -147 ppm, outside the documented +-80 ppm)."""
    run = copy_run()

    def repeat(f):
        for name in ("acquisition/encoder/data", "acquisition/commanded/data"):
            x = f[name][()]
            _replace(f, name, np.concatenate([x[:9000], np.repeat(x[9000:9001], 2, axis=0), x[9000:]])[: x.shape[0]])

    _edit(run / "agv.h5", repeat)
    _raises(
        lambda: _ingest(run),
        ProcessingError,
        r"agv\.h5: dataset 'acquisition/commanded/data': expected every command step within 0\.375 ms of a DAQ tick on the "
        r"aligned clock \(one line t_ctrl = offset \+ \(1 \+ drift\) t_daq through \d+ steps\), found steps up to 0\.\d+ ms off; "
        r"the step pattern shifts by [+-]0\.\d+ ms \(mod 2 ms\) at sample 90\d\d .*controller reset",
    )


def test_controller_reset_by_whole_daq_ticks_is_flagged(copy_run):
    """40 ms lost (20 DAQ ticks): the steps stay on the grid, the AGV log ends 40 ms early on the aligned clock."""
    run = copy_run()
    _edit(run / "agv.h5", lambda f: _drop_samples(f, 9000, 80))
    data = _ingest(run)
    hits = [f for f in data.flags if "AGV log end" in f]
    assert hits and re.search(
        r"expected 50 ms after the hot-wire record .* found \d+\.\d\d ms \(-4\d\.\d\d ms: a clock jump or lost samples\?\)",
        hits[0],
    ), data.flags


def test_drift_outside_documented_range_is_flagged(ci_campaign):
    """A clock mapping with 300 ppm drift (not what the rig documents) is flagged with both numbers."""
    d = ci_campaign.raw / FORCED
    hw, agv = read_hotwire_log(d / "hotwire.h5"), read_agv_log(d / "agv.h5")
    c = ingest.align_agv_clock(
        agv.time, agv.commanded_deg, agv.trigger_time, hw.trigger_time, hw.time[0], 500.0, 2000.0
    )
    bad = ingest.ClockAlignment(c.offset, 1 + 300e-6, c.method, c.n_steps, timing_std_s=c.timing_std_s)
    msgs = [
        f.message(short=True)
        for f in pl.check_agv_clock(agv, hw, bad, rig=RigConfig.from_yaml(RIG), thresholds=pl.DEFAULTS)
    ]
    assert any(
        re.search(
            r"AGV clock drift \(command steps\): expected the documented range \[-80, 80\] ppm \(\+-\d+\.?\d* ; ?|"
            r"AGV clock drift \(command steps\): expected the documented range \[-80, 80\] ppm .*found \+300\.0 ppm",
            m,
        )
        for m in msgs
    ), msgs


# ------------------------------------------------------------------------------------------ 5. attributes and ranges
@pytest.mark.parametrize(
    "edit, exc, pattern",
    [
        (
            lambda f: f.attrs.__setitem__("ambient_temperature_K", -5.0),
            RawFormatError,
            r"hotwire\.h5: root attribute 'ambient_temperature_K': expected a temperature in \[200, 350\] K \(physical range\), found -5\.0 K",
        ),
        (
            lambda f: _replace(f, "general/screen_angle", 1e308),
            RawFormatError,
            r"hotwire\.h5: dataset 'general/screen_angle': expected (an angle|a value) in \[-720, 720\] deg( \(physical range\))?, found 1e\+308 deg",
        ),
        (
            lambda f: f["acquisition/hotwire/data"].attrs.__setitem__("conversion", np.nan),
            RawFormatError,
            r"hotwire\.h5: dataset 'acquisition/hotwire/data' attribute 'conversion': expected a finite number, found nan",
        ),
        (
            lambda f: f["acquisition/hotwire/data"].attrs.__setitem__("conversion", -7.6e-5),
            RawFormatError,
            r"attribute 'conversion': expected a number > 0, found -7\.6e-05",
        ),
        (
            lambda f: f["acquisition/hotwire/data"].attrs.__setitem__("conversion", 0.0),
            RawFormatError,
            r"attribute 'conversion': expected a number > 0, found 0\.0",
        ),
        (
            lambda f: f["acquisition/hotwire/data"].attrs.__setitem__("offset", np.nan),
            RawFormatError,
            r"attribute 'offset': expected a finite number, found nan",
        ),
        (
            lambda f: f["acquisition/hotwire/starting_time"].attrs.__setitem__("rate", np.array([500.0, 500.0])),
            RawFormatError,
            r"hotwire\.h5: dataset 'acquisition/hotwire/starting_time' attribute 'rate': expected a scalar \(a number\), found an array of shape \(2,\)",
        ),
        (
            lambda f: f["acquisition/hotwire/starting_time"].attrs.__setitem__("rate", "500"),
            RawFormatError,
            r"hotwire\.h5: dataset 'acquisition/hotwire/starting_time' attribute 'rate': expected a number, found str '500'",
        ),
        (
            lambda f: f["acquisition/trigger/time"].attrs.__setitem__("trigger_id", "7"),
            RawFormatError,
            r"hotwire\.h5: dataset 'acquisition/trigger/time' attribute 'trigger_id': expected an integer, found str '7'",
        ),
    ],
)
def test_hotwire_attributes_and_ranges(copy_run, edit, exc, pattern):
    run = copy_run()
    _edit(run / "hotwire.h5", edit)
    msg = _raises(lambda: _ingest(run), exc, pattern)
    assert "invalid literal" not in msg and str(run / "hotwire.h5") in msg


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (
            lambda f: f["acquisition/encoder/starting_time"].attrs.__setitem__("rate", "2000"),
            r"agv\.h5: dataset 'acquisition/encoder/starting_time' attribute 'rate': expected a number, found str '2000'",
        ),
        (
            lambda f: f["acquisition/trigger/time"].attrs.__setitem__("trigger_id", "7"),
            r"agv\.h5: dataset 'acquisition/trigger/time' attribute 'trigger_id': expected an integer, found str '7'",
        ),
        (
            lambda f: f["acquisition/trigger/time"].attrs.__setitem__("trigger_id", 7.5),
            r"agv\.h5: dataset 'acquisition/trigger/time' attribute 'trigger_id': expected an integer, found float 7\.5",
        ),
    ],
)
def test_agv_attributes(copy_run, edit, pattern):
    run = copy_run()
    _edit(run / "agv.h5", edit)
    _raises(lambda: read_agv_log(run / "agv.h5"), RawFormatError, pattern)


# ------------------------------------------------------------------------------------------ 6. saturation
def test_saturation_on_every_channel_is_saturation_not_dead(copy_run):
    run = copy_run()

    def rail(f):
        c = f["acquisition/hotwire/data"][()]
        c[: int(0.6 * c.shape[0]), :] = 2**16 - 1
        _replace(f, "acquisition/hotwire/data", c)

    _edit(run / "hotwire.h5", rail)
    data = ingest.ingest_run(run, rig=RIG, thresholds=_config_thresholds())
    sat = [f for f in data.flags if "saturated" in f]
    assert len(sat) == 1, data.flags
    assert re.search(
        r"hotwire\.h5: dataset 'acquisition/hotwire/data' channel\(s\) \[1, 2, 3, .*, 16\]: expected at most 50 % of "
        r"samples at an ADC rail \(16-bit, adc_bits of the dataset\), found HW01 at 0 deg 60\.0 % at the upper rail \(65535 counts\), "
        r"HW02 at 22\.5 deg 60\.0 % .* \(saturated: excluded from the products, not a dead wire\)",
        sat[0],
    ), sat[0]
    assert not any("found dead" in f for f in data.flags)
    assert data.dead_wires == list(range(16))  # excluded from the products


def test_saturated_12_bit_log(copy_run):
    """adc_bits comes from the dataset: a 12-bit log at its 4095 rail is recognised (20 % of one channel: flagged)."""
    run = copy_run()

    def twelve(f):
        d = f["acquisition/hotwire/data"]
        c = (d[()] >> 4).astype(np.uint16)
        c[:1000, 3] = 4095
        conv = float(d.attrs["conversion"]) * 16
        _replace(f, "acquisition/hotwire/data", c)
        f["acquisition/hotwire/data"].attrs["adc_bits"] = 12
        f["acquisition/hotwire/data"].attrs["conversion"] = conv

    _edit(run / "hotwire.h5", twelve)
    data = _ingest(run)
    sat = [f for f in data.flags if "rail" in f and "channel(s) [4]" in f]
    assert (
        sat
        and "found HW04 at 67.5 deg 20.0 % at the upper rail (4095 counts)" in sat[0]
        and "(12-bit, adc_bits of the dataset)" in sat[0]
    ), data.flags
    assert 3 not in data.dead_wires and data.plausibility[0]["severity"] == "flag"


def test_adc_bits_on_the_root_only_is_refused(copy_run):
    run = copy_run()

    def move(f):
        f.attrs["adc_bits"] = int(f["acquisition/hotwire/data"].attrs["adc_bits"])
        del f["acquisition/hotwire/data"].attrs["adc_bits"]

    _edit(run / "hotwire.h5", move)
    _raises(
        lambda: read_hotwire_log(run / "hotwire.h5"),
        RawFormatError,
        r"hotwire\.h5: dataset 'acquisition/hotwire/data' attribute 'adc_bits': expected present on the dataset .*"
        r"found missing \(found as a root attribute instead\)",
    )


# ------------------------------------------------------------------------------------------ 7. dead wires (issue 15)
def test_quiet_valid_wires_are_not_dead_and_dead_ones_are(copy_run):
    """Wires with 10-14 ADC counts (0.8-1.1 mV) of variation are live; a stuck wire and one 40x quieter than the
    others are dead, each with its reason and numbers."""
    run = copy_run()
    rng = np.random.default_rng(3)

    def quiet(f):
        d = f["acquisition/hotwire/data"]
        c = d[()].astype(float)
        m = np.round(c.mean(axis=0))
        target = rng.uniform(10.0, 14.0, 16)  # ADC counts of std (0.76-1.07 mV at 76.3 uV/count)
        q = m + (c - c.mean(axis=0)) / c.std(axis=0) * target
        q[:, 2] = m[2]  # stuck
        q[:, 9] = m[9] + (c[:, 9] - c[:, 9].mean()) / c[:, 9].std() * 0.3 * 1.0  # 0.3 counts: below the resolution
        q[:, 11] = m[11] + rng.standard_normal(c.shape[0]) * 0.3  # ADC-noise only
        _replace(f, "acquisition/hotwire/data", np.round(q).astype(np.uint16))
        return float(d.attrs["conversion"]) if "conversion" in d.attrs else None

    _edit(run / "hotwire.h5", quiet)
    hw = read_hotwire_log(run / "hotwire.h5")
    std_mV = 1e3 * hw.voltages.std(axis=0)
    live = [w for w in range(16) if w not in (2, 9, 11)]
    assert np.all(
        (std_mV[live] > 0.7) & (std_mV[live] < 1.2)
    )  # the 0.8-1.1 mV wires: all < 1 mV rule would kill most
    data = _ingest(run)
    assert data.dead_wires == [2, 9, 11], data.flags
    dead = [f for f in data.flags if "dead" in f]
    assert re.search(
        r"channel 3 \(HW03 at 45 deg\): expected a live wire .*found dead: stuck: 1 distinct ADC value\(s\) in 5000 samples",
        dead[0],
    )
    assert any(
        re.search(r"channel (10|12) .*dead: .*(std 0\.\d+ ADC counts|distinct ADC value)", f) for f in dead[1:]
    ), dead


def test_wire_far_below_its_neighbours_is_dead():
    """Relative rule: std 3 counts while the other wires show ~100 counts (ADC resolution alone would keep it)."""
    rng = np.random.default_rng(1)
    counts = np.round(20000 + rng.standard_normal((4000, 16)) * 100).astype(np.int64)
    counts[:, 6] = np.round(20000 + rng.standard_normal(4000) * 3)
    volt = counts * 7.6e-5
    found, dead = pl.check_wire_signals(
        counts,
        volt,
        conversion=7.6e-5,
        adc_bits=16,
        path="x.h5",
        labels=[f"HW{k + 1:02d}" for k in range(16)],
        thresholds=pl.DEFAULTS,
    )
    assert dead == [6]
    assert re.search(
        r"dead: std 3\.\d+ ADC counts, below 0\.05 x the median (9\d|10\d)\.?\d* counts of the other wires",
        found[0].message(),
    )


# ------------------------------------------------------------------------------------------ 8. duration
def _cut_record(f, n):
    for name in ("acquisition/hotwire/data", "acquisition/rotor_pickup/data", "acquisition/throttle/data"):
        _replace(f, name, f[name][:n])


def test_record_shorter_than_the_run_sheet(copy_run):
    run = copy_run()
    _edit(run / "hotwire.h5", lambda f: _cut_record(f, 4750))  # 9.5 s of 10 s
    data = _ingest(run)
    hit = [f for f in data.flags if "record length" in f]
    assert hit and re.search(
        r"hotwire\.h5: dataset 'acquisition/hotwire/data' \(record length\): expected duration_s = 10 s of "
        r"the run sheet \(\+-1 %\), found 9\.5 s \(4750 samples, -5\.0 %\)",
        hit[0],
    ), data.flags
    run2 = copy_run(NOISE)
    _edit(run2 / "hotwire.h5", lambda f: _cut_record(f, 5000))  # 10 s of 40 s
    _raises(
        lambda: _ingest(run2),
        ProcessingError,
        r"hotwire\.h5: dataset 'acquisition/hotwire/data' \(record length\): expected duration_s = 40 s of the run sheet "
        r"\(\+-50 %\), found 10 s \(5000 samples, -75\.0 %\)",
    )
