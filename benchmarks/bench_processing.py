"""Benchmarks of the measurement processing (issue 4): one 60 s noise run (ingest -> PSDs) and one forced run
(ingest -> sine-correlation transfer-function point), reported in seconds and hot-wire samples per second.

The raw runs are generated once by the rig simulator (not timed); the King's-law calibration comes from the
simulated ``ci`` calibration runs. Run with ``make bench`` or ``.venv/bin/python -m pytest benchmarks/bench_processing.py
--benchmark-enable -s``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
PROC = {
    "compressor": str(REPO / "config/compressors/mit_three_stage.yaml"),
    "rig": str(REPO / "config/rigs/mit_three_stage.yaml"),
}


def _row(run_id, kind, duration, **kw):
    row = dict(
        run_id=run_id,
        kind=kind,
        distortion="d19",
        distortion_magnitude=1.9,
        distortion_extent_deg=120.0,
        screen_angle_deg=0.0,
        mean_flow=0.48,
        end_flow=np.nan,
        flow_label="",
        controller="none",
        excitation_harmonic=-1,
        excitation_frequency=np.nan,
        excitation_amplitude_deg=np.nan,
        excitation_direction="none",
        rotor_speed_rpm=2400.0,
        screen_step_deg=np.nan,
        duration_s=duration,
        settle_s=0.0,
        seed=7,
    )
    row.update(kw)
    return row


@pytest.fixture(scope="module")
def raw(tmp_path_factory):
    """Calibration (3 flows), a 60 s noise run and a 10 s forced run, simulated; plus the calibration JSON."""
    from analysis.processing import stages
    from analysis.rig.campaign import load_config, make_simulator
    from analysis.rigdata.formats import read_run_sheet

    root = tmp_path_factory.mktemp("bench_processing")
    cfg = load_config(REPO / "config" / "config.yaml")
    sim = make_simulator(cfg, "bench", REPO)
    sheet = read_run_sheet(REPO / cfg["simulation"]["campaigns_dir"] / "ci.tsv")
    cal_rows = [r for r in sheet.to_dict("records") if r["kind"] == "calibration"]
    for i, row in enumerate(cal_rows):
        sim.run(row, root / "raw", root / "truth", i)
    sim.run(_row("bench_noise", "noise", 60.0), root / "raw", root / "truth", 5)
    sim.run(
        _row(
            "bench_forced",
            "forced",
            10.0,
            excitation_harmonic=1,
            excitation_frequency=0.4,
            excitation_amplitude_deg=2.0,
            excitation_direction="counter",
            mean_flow=0.55,
        ),
        root / "raw",
        root / "truth",
        6,
    )
    rig = stages.rig_settings(PROC)
    cal = []
    for row in cal_rows:
        stages.run_ingest(root / "raw" / row["run_id"], root / "interim" / f"{row['run_id']}.h5")
        cal.append(root / "interim" / f"{row['run_id']}.h5")
    stages.run_calibration(
        cal, root / "calibration.json", pitot_angles_deg=rig["pitot_angles_deg"], hw_cfg=rig["hotwire"]
    )
    return root, rig


def _chain(root, rig, run_id):
    from analysis.processing import stages

    stages.run_ingest(root / "raw" / run_id, root / "interim" / f"{run_id}.h5")
    p = stages.run_process(
        root / "interim" / f"{run_id}.h5",
        root / "calibration.json",
        root / "runs" / f"{run_id}.h5",
        mean_radius_m=rig["mean_radius_m"],
        hw_cfg=rig["hotwire"],
        vane_sector_deg=rig["vane_sector_deg"],
    )
    return p


def test_bench_noise_run_ingest_to_psd(benchmark, raw):
    from analysis.processing import stages

    root, rig = raw

    def run():
        p = _chain(root, rig, "bench_noise")
        stages.run_spectra_stage(root / "runs" / "bench_noise.h5", root / "spectra" / "bench_noise.npz")
        return p.time.size

    n = benchmark.pedantic(run, rounds=3, iterations=1)
    t = benchmark.stats.stats.mean
    benchmark.extra_info.update({"samples": n, "seconds": round(t, 3), "samples_per_s": round(n / t)})
    print(f"\nnoise run 60 s ({n} samples x 16 wires): ingest -> PSDs in {t:.3f} s, {n / t:,.0f} samples/s")


def test_bench_forced_run_to_tf_point(benchmark, raw):
    from analysis.processing import pipeline
    from analysis.processing.transfer import assemble_frequency_response

    root, rig = raw

    def run():
        p = _chain(root, rig, "bench_forced")
        rc, _ = pipeline.correlate_forced_run(p, anti_alias={"order": 4, "cutoff_hz": 200.0})
        frd = assemble_frequency_response([rc])
        return p.time.size, frd

    n, frd = benchmark.pedantic(run, rounds=3, iterations=1)
    t = benchmark.stats.stats.mean
    benchmark.extra_info.update({"samples": n, "seconds": round(t, 3), "samples_per_s": round(n / t)})
    print(f"\nforced run 10 s ({n} samples): ingest -> TF point in {t:.3f} s, {n / t:,.0f} samples/s")
    assert np.isfinite(frd.response[1, 1]).any()
