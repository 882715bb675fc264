"""Benchmark of the rig simulator: a 16-sensor / 12-vane open-loop run, reported as x real time.

Run with ``make bench`` (pytest-benchmark). The simulated record is 60 s (2400 rotor revolutions at
2400 rpm) plus the 2 s pre-roll, at the default simulation rate; the timing covers the whole run: model
linearization, exact discretization, process/measurement noise, sensor chain (King's law, Bessel filters,
ADC), AGV servos and encoders, and writing the HDF5 files and the truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
RECORD_S = 60.0


@pytest.fixture(scope="module")
def simulator():
    from analysis.rig.campaign import load_config, make_simulator

    cfg = load_config(REPO / "config" / "config.yaml")
    return make_simulator(cfg, "bench", REPO)


def _row(kind="forced"):
    return dict(
        run_id="bench",
        kind=kind,
        distortion="d19",
        distortion_magnitude=1.9,
        distortion_extent_deg=120.0,
        screen_angle_deg=0.0,
        mean_flow=0.48,
        end_flow=np.nan,
        flow_label="",
        controller="none",
        excitation_harmonic=1,
        excitation_frequency=0.4,
        excitation_amplitude_deg=2.0,
        excitation_direction="counter",
        rotor_speed_rpm=2400.0,
        screen_step_deg=np.nan,
        duration_s=RECORD_S,
        settle_s=0.0,
        seed=1,
    )


@pytest.mark.parametrize("kind", ["forced", "noise"])
def test_bench_open_loop_run(benchmark, simulator, tmp_path, kind):
    row = _row(kind)
    result = benchmark.pedantic(simulator.run, args=(row, tmp_path / "raw", tmp_path / "truth"), rounds=3, iterations=1)
    simulated = RECORD_S + simulator.s["preroll_s"]
    speed = simulated / benchmark.stats.stats.mean
    benchmark.extra_info["simulated_s"] = simulated
    benchmark.extra_info["x_real_time"] = round(speed, 1)
    print(f"\n{kind}: {simulated:.0f} s of rig time in {benchmark.stats.stats.mean:.2f} s -> {speed:.0f}x real time")
    assert result["run_id"] == "bench"
