"""Ingest -> calibration -> harmonics -> sine correlation on a hand-made raw run with known gain."""

import numpy as np
import pytest

from analysis.processing import ProcessingError
from analysis.processing import ingest, pipeline
from analysis.processing import transfer as tf

import synthetic_raw as syn


def _process(run_dir, tmp_path, **kw):
    data = ingest.ingest_run(run_dir)
    path = ingest.write_interim(data, tmp_path / "interim" / f"{data.run_id}.h5")
    data = ingest.read_interim(path)
    p = pipeline.process_run(data, syn.king_fits(**kw), mean_radius_m=syn.R_MEAN)
    return data, p


@pytest.mark.parametrize("direction", ["co", "counter"])
def test_forced_run_gain_recovered(tmp_path, direction):
    run_dir, gain = syn.write_forced_run(tmp_path / "raw", direction=direction, f_exc=0.37)
    data, p = _process(run_dir, tmp_path)
    assert p.f_rotor_hz == pytest.approx(syn.F_ROT, rel=1e-4)
    assert np.nanmean(p.mean_phi) == pytest.approx(0.5, rel=1e-3)
    rc, flags = pipeline.correlate_forced_run(p)
    assert rc is not None
    frd = tf.assemble_frequency_response([rc])
    k = np.argmin(np.abs(frd.frequency - (0.37 if direction == "co" else -0.37)))
    g = frd.response[1, 1, k]
    assert abs(g - gain) < 4 * frd.std[1, 1, k] + 1e-3 * abs(gain)
    assert frd.std[1, 1, k] < 0.05 * abs(gain)
    from analysis.rigdata.frd import read_frd, write_frd

    write_frd(tmp_path / "frd.npz", frd)
    back = read_frd(tmp_path / "frd.npz")
    np.testing.assert_array_equal(back.response, frd.response)
    assert "run_ids" in back.metadata


def test_dead_wire_and_nan_burst_reported(tmp_path):
    run_dir, gain = syn.write_forced_run(tmp_path / "raw", dead_wire=5, nan_burst=(3000, 3100))
    data, p = _process(run_dir, tmp_path)
    assert data.dead_wires == [5]
    assert not p.valid[5] and p.valid.sum() == 15
    assert any("dead" in f for f in p.flags)
    assert any("ADC rail" in f for f in p.flags)
    rc, flags = pipeline.correlate_forced_run(p)
    assert any("non-finite" in f for f in flags)
    frd = tf.assemble_frequency_response([rc])
    k = np.argmin(np.abs(frd.frequency - 0.4))
    assert abs(frd.response[1, 1, k] - gain) < 4 * frd.std[1, 1, k] + 1e-3


def test_empty_excitation_and_out_of_range(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw", no_excitation=True)
    data, p = _process(run_dir, tmp_path, u_range=(6.0, 36.2))  # run at ~36 m/s: partly above the calibrated range
    assert any("outside the calibrated range" in f for f in p.flags)
    rc, flags = pipeline.correlate_forced_run(p)
    assert rc is None and any("empty excitation segment" in f for f in flags)


def test_non_integer_periods_strict(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw", duration_s=10.0, f_exc=0.025625)  # 10.25 periods
    data, p = _process(run_dir, tmp_path)
    rc, flags = pipeline.correlate_forced_run(p, mode="strict", refine=False)
    assert rc is None and any("not a whole number" in f for f in flags)
    rc, flags = pipeline.correlate_forced_run(p, mode="trim", refine=False)
    assert rc is not None and any("trimmed to 10 periods" in f for f in flags)


def test_calibration_not_covering_run_fails(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw")
    with pytest.raises(ProcessingError, match="usable hot-wires"):
        _process(run_dir, tmp_path, u_range=(6.0, 20.0))


def test_too_many_dead_wires_fail(tmp_path):
    run_dir, _ = syn.write_forced_run(tmp_path / "raw")
    data = ingest.ingest_run(run_dir)
    data.dead_wires = list(range(10))
    with pytest.raises(ProcessingError, match="only 6 usable hot-wires"):
        pipeline.process_run(data, syn.king_fits(), mean_radius_m=syn.R_MEAN)


@pytest.mark.parametrize("drift_ppm,offset", [(60.0, 0.3001234), (-71.0, -0.4123), (3.0, 0.0123)])
def test_agv_clock_alignment_from_command_steps(tmp_path, drift_ppm, offset):
    """Drift and offset of the controllers' clock recovered from the held commands (trigger alone cannot)."""
    from analysis.rigdata import formats as rf

    run_dir, _ = syn.write_forced_run(tmp_path / "raw", drift_ppm=drift_ppm, clock_offset=offset, duration_s=20)
    hw, agv = rf.read_hotwire_log(run_dir / "hotwire.h5"), rf.read_agv_log(run_dir / "agv.h5")
    c = ingest.align_agv_clock(
        agv.time, agv.commanded_deg, agv.trigger_time, hw.trigger_time, hw.time[0], 500.0, 2000.0
    )
    assert c.method == "command steps"
    t = np.linspace(0, 20, 5)
    err = c.offset + c.rate * t - (t * (1 + drift_ppm * 1e-6) + offset)
    assert np.max(np.abs(err)) < 2.6e-4  # within half a controller tick over the record
    assert abs(c.drift_ppm - drift_ppm) < 15
