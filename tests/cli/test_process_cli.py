"""`stallscope process RUN_DIR --calibration CAL.json` on the committed recorded sample (data/raw/sample/, only read).

The calibration is made as the workflow's rule processing_calibration makes it: the sample's three calibration runs
ingested (stages.run_ingest) and calibrated (stages.run_calibration). The numbers checked come from the run sheet
(the rig's set points), not from the processing: the rotor speed measured by the pick-up against
``rotor_speed_rpm / 60``, the mean flow coefficient of the calibrated wires against ``mean_flow``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from analysis.cli import main

REPO = Path(__file__).resolve().parents[2]
SAMPLE = REPO / "data" / "raw" / "sample"
CONFIG = REPO / "config" / "config.yaml"


def _digest(folder: Path) -> dict:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def sample():
    """The sample's SHA-256 digests before the tests (checked after), and its run sheet."""
    from analysis.rigdata.formats import read_run_sheet

    before = _digest(SAMPLE)
    yield read_run_sheet(SAMPLE / "runs.tsv").set_index("run_id")
    assert _digest(SAMPLE) == before, "stallscope process wrote into the recorded sample"


@pytest.fixture(scope="module")
def calibration(tmp_path_factory, sample):
    """calibration.json from the sample's calibration runs, exactly as analysis.processing.steps.processing_calibration."""
    from analysis.processing.cli import processing_settings
    from analysis.processing.stages import rig_settings, run_calibration, run_ingest

    tmp = tmp_path_factory.mktemp("calibration")
    proc = processing_settings(CONFIG)
    interim = []
    for run in sample.index[sample["kind"] == "calibration"]:
        interim.append(tmp / f"{run}.h5")
        run_ingest(
            SAMPLE / run,
            interim[-1],
            checks=proc.get("consistency"),
            rig=proc["rig"],
            plausibility=proc.get("plausibility"),
        )
    assert len(interim) == 3
    rig = rig_settings(proc)
    run_calibration(
        interim,
        tmp / "calibration.json",
        pitot_angles_deg=rig["pitot_angles_deg"],
        hw_cfg=rig["hotwire"],
        max_rel_error=proc["calibration"]["max_rel_error"],
    )
    return tmp / "calibration.json"


def test_noise_run(tmp_path, monkeypatch, capsys, sample, calibration):
    """Default --out (./<run_id>), the repository's config: every product, rotor speed and mean flow as set."""
    from analysis.processing.pipeline import read_processed
    from analysis.processing.stages import load_spectrum

    run = "noise_d19_p7.0"
    monkeypatch.chdir(tmp_path)
    assert main(["process", str(SAMPLE / run), "--calibration", str(calibration), "--config", str(CONFIG)]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f"{run} (noise): ")
    out = tmp_path / run
    assert sorted(p.name for p in out.iterdir()) == ["interim.h5", "processed.h5", "report.html", "spectrum.npz"]
    p = read_processed(out / "processed.h5")
    assert p.unusable in (None, "")
    row = sample.loc[run]
    assert p.f_rotor_hz == pytest.approx(row["rotor_speed_rpm"] / 60.0, rel=5e-3)
    assert float(np.nanmean(p.mean_phi)) == pytest.approx(row["mean_flow"], rel=0.03)
    spec = load_spectrum(out / "spectrum.npz")
    assert spec.frequency.size > 0 and spec.meta["run_id"] == run
    page = (out / "report.html").read_text()
    assert f"Run {run}" in page and "PSD of the complex harmonics" in page


def test_forced_run_json_and_packaged_defaults(tmp_path, capsys, sample, calibration):
    """No --config: the packaged rig and compressor; --json - on stdout; the report has the transfer-function point."""
    run = "forced_d19_p7.0_h1_w0.4000"
    out = tmp_path / "f"
    assert main(["process", str(SAMPLE / run), "--calibration", str(calibration), "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["run_id"] == run and res["kind"] == "forced" and res["unusable"] is None
    assert set(res["outputs"]) == {"interim", "processed", "report"}  # no spectrum for a forced run (as the workflow)
    from analysis.processing.pipeline import read_processed

    p = read_processed(out / "processed.h5")
    assert p.f_rotor_hz == pytest.approx(sample.loc[run, "rotor_speed_rpm"] / 60.0, rel=5e-3)
    assert "Transfer-function point (sine correlation)" in (out / "report.html").read_text()


def test_steady_run_with_an_explicit_run_sheet(tmp_path, capsys, sample, calibration):
    sheet = tmp_path / "elsewhere.tsv"
    shutil.copy(SAMPLE / "runs.tsv", sheet)
    run = "steady_d19_0.500"
    assert (
        main(
            [
                "process",
                str(SAMPLE / run),
                "--calibration",
                str(calibration),
                "--out",
                str(tmp_path / "s"),
                "--run-sheet",
                str(sheet),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["interim.h5", "report.html"]
    lines = sheet.read_text().splitlines()
    sheet.write_text("\n".join(line for line in lines if not line.startswith(run + "\t")) + "\n")
    capsys.readouterr()
    assert (
        main(
            [
                "process",
                str(SAMPLE / run),
                "--calibration",
                str(calibration),
                "--out",
                str(tmp_path / "s2"),
                "--run-sheet",
                str(sheet),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert err.startswith("stallscope: error: ") and str(sheet) in err and repr(run) in err
    assert len(err.strip().splitlines()) == 1


def test_refuses_outputs_inside_the_campaign(capsys, sample, calibration):
    target = SAMPLE / "out"
    assert (
        main(["process", str(SAMPLE / "noise_d19_p7.0"), "--calibration", str(calibration), "--out", str(target)]) == 1
    )
    assert "expected a folder outside the campaign folder" in capsys.readouterr().err
    assert not target.exists()


@pytest.mark.parametrize("what", ["calibration", "run_dir"])
def test_missing_inputs_are_one_line(tmp_path, capsys, calibration, what):
    run_dir = SAMPLE / "noise_d19_p7.0" if what == "calibration" else tmp_path / "no_run"
    cal = tmp_path / "none.json" if what == "calibration" else calibration
    assert main(["process", str(run_dir), "--calibration", str(cal), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    missing = cal if what == "calibration" else run_dir
    assert (
        err
        == f"stallscope: error: {missing}: no such {'calibration file' if what == 'calibration' else 'run folder'}\n"
    )
