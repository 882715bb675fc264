"""A campaign written with h5py/yaml/text from docs/raw-formats.md alone validates and ingests cleanly.

Independent of the simulator: :mod:`docwriter` never imports ``analysis.rig`` or the project's writers. The
numbers checked against the writer's ground truth: rotor speed from the pick-up, the trigger pairing, the
AGV clock alignment (within its claimed uncertainty), the encoder deflection amplitude, and the Bessel
filter written out from the document against the project's (scipy) definition.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import docwriter as dw
from analysis.processing import ingest
from analysis.rigdata import formats as rf


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("recorded") / "docwriter"
    truth = dw.write_campaign(root, dw.standard_spec(11))
    return root, truth


def test_docwriter_imports_no_simulator_or_project_writer():
    tree = ast.parse(Path(dw.__file__).read_text())
    mods = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)] + [
        a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names
    ]
    assert not [m for m in mods if m and m.startswith("analysis")], mods


def test_every_file_validates(campaign):
    root, truth = campaign
    sheet = rf.read_run_sheet(root / "runs.tsv")
    assert set(sheet["run_id"]) == set(truth["runs"])
    n_files = 0
    for rid in truth["runs"]:
        out = rf.validate_run(root / rid)
        n_files += len(out["files"])
        assert out["manifest"]["run_id"] == rid
    # 3 calibration runs x (8 scans + 8 records) + steady (2) + noise (2) + 3 forced (2 each)
    assert n_files == 48 + 2 + 2 + 6


def test_calibration_files_in_documented_order(campaign):
    root, _ = campaign
    m = rf.read_manifest(root / "cal_600")
    steps = [(e["step"], e["file"], e["screen_angle_deg"]) for e in m["files"]]
    assert steps[:4] == [
        ("1a", "scanivalve_0.txt", 0.0),
        ("1b", "hotwire_0.h5", -5.0),
        ("1c", "scanivalve_1.txt", -22.5),
        ("1d", "hotwire_1.h5", -27.5),
    ]
    assert steps[-1] == ("4d", "hotwire_7.h5", 270.0 - 27.5)


def test_ingest_reads_without_flags(campaign):
    root, truth = campaign
    for rid, tr in truth["runs"].items():
        d = ingest.ingest_run(root / rid)
        assert d.dead_wires == [], (rid, d.dead_wires)
        if tr["kind"] == "noise":
            # documented: no command steps in an unforced run -> the trigger alone aligns the clocks (noted)
            assert len(d.flags) == 1 and "trigger only" in d.flags[0], d.flags
        else:
            assert d.flags == [], (rid, d.flags)
        # rotor speed from the 60-tooth pick-up, not the nominal rpm (the writer's shaft is 0-0.3 % off)
        assert d.rotor_hz == pytest.approx(tr["rotor_hz"], rel=2e-4)
        if tr["kind"] == "forced":
            r = d.records[0]
            c = r.clock
            assert c.method == "command steps" and c.n_steps > 1000
            tmid = r.time.mean()
            err = (c.offset + c.rate * tmid) - (tr["clock_offset_s"] + (1 + tr["clock_drift"]) * tmid)
            assert abs(err) < 3 * c.timing_std_s + 1e-6, (rid, err, c.timing_std_s)
            # encoder deflection of a vane (deg): the actual servo amplitude within a count
            amp = np.sqrt(2) * np.nanstd(r.agv_deg, axis=0)
            np.testing.assert_allclose(amp, tr["vane_amplitudes_deg"], atol=dw.Q_DEG)


def test_written_filter_matches_project_definition():
    from analysis.rigdata.description import bessel_response

    f = np.array([-150.0, -16.0, 0.0, 16.0, 200.0])
    np.testing.assert_allclose(dw.bessel4(f), bessel_response(f, 4, 200.0), rtol=1e-9, atol=1e-12)
    assert abs(dw.bessel4(200.0)) == pytest.approx(2**-0.5, rel=1e-9)


def test_quantizer_describing_function_is_the_sampled_gain():
    # independent check of the formula: the fundamental of a finely sampled rounded sine
    t = np.linspace(0, 1, 400001)[:-1]
    for A in (1.9, 2.0, 2.05):
        y = dw.Q_DEG * np.round(A * np.cos(2 * np.pi * t) / dw.Q_DEG)
        assert 2 * np.mean(y * np.cos(2 * np.pi * t)) / A == pytest.approx(dw.quantizer_gain(A), abs=2e-6)
    assert dw.quantizer_gain(2.0) - 1 == pytest.approx(0.00151, abs=2e-5)  # +0.15 % at 2 deg, 4096 counts/rev
