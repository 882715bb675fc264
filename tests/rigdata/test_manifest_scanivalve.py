"""Manifests, Scanivalve scans, manifest vs run sheet, atomic writes (issue 9 items 4-5, issue 15 item 3).

Every bad file is written here (a run of the ``ci`` campaign copied to ``tmp_path`` and corrupted, or text by hand);
each message must name the file, the key/field and expected vs found. Numbers are checked against independent
physics: a scan in inH2O read as Pa gives phi / sqrt(249.089) (the pressure ratio enters phi under a square root).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.rigdata import consistency as C
from analysis.rigdata import formats as F
from analysis.rigdata.description import RigConfig, scanivalve_ports
from analysis.rigdata.formats import RawFormatError

REPO = Path(__file__).resolve().parents[2]
FORCED = "forced_d19_p7.0_h1_w0.4000"
STEADY = "steady_d19_0.500"
CAL = "cal_d19_1"


# ------------------------------------------------------------------------------------------ helpers
def _copy(ci_campaign, tmp_path, run_id, *, with_sheet=True) -> Path:
    camp = tmp_path / "campaign"
    camp.mkdir(exist_ok=True)
    dst = camp / run_id
    shutil.copytree(ci_campaign.raw / run_id, dst)
    if with_sheet:
        shutil.copy(ci_campaign.run_sheet, camp / "runs.tsv")
    return dst


def _manifest(run_dir) -> dict:
    return yaml.safe_load((run_dir / "manifest.yaml").read_text())


def _write_manifest(run_dir, m) -> None:
    (run_dir / "manifest.yaml").write_text(yaml.safe_dump(m, sort_keys=False))


def _row(ci_campaign, run_id) -> dict:
    sheet = ci_campaign.sheet
    return sheet[sheet["run_id"] == run_id].iloc[0].to_dict()


def _raises(fn, *patterns):
    with pytest.raises(RawFormatError) as exc:
        fn()
    msg = str(exc.value)
    for p in patterns:
        assert re.search(p, msg), f"{p!r} not in {msg!r}"
    return msg


# ------------------------------------------------------------------------------------------ no false alarms
def test_every_ci_run_validates_with_its_sheet_row(ci_campaign):
    """The clean simulated campaign: every run passes validate_run with its sheet row, no error and no flag."""
    n_files = n_scans = 0
    for row in ci_campaign.sheet.to_dict("records"):
        out = F.validate_run(ci_campaign.raw / row["run_id"], row, sheet_path=ci_campaign.run_sheet)
        assert out["flags"] == [], (row["run_id"], out["flags"])
        n_files += len(out["files"])
        n_scans += sum(isinstance(o, F.ScanivalveScan) for o in out["files"].values())
    assert n_files >= len(ci_campaign.sheet) and n_scans >= 8


def test_sense_check_recovers_the_operating_point(ci_campaign):
    """The orifice and Pitot flow coefficients of the steady scans are the run sheet's phi (to the distortion)."""
    rig = RigConfig.from_yaml(REPO / "config/rigs/mit_three_stage.yaml")
    for run_id in ci_campaign.runs("steady"):
        row = _row(ci_campaign, run_id)
        for e in F.read_manifest(ci_campaign.raw / run_id)["files"]:
            if e["instrument"] != "scanivalve":
                continue
            scan = F.read_scanivalve(ci_campaign.raw / run_id / e["file"])
            uw = 2 * math.pi * rig["nominal"]["mean_radius_m"] * row["rotor_speed_rpm"] / 60
            phi_p, phi_o, _ = C._phi_values(scan, uw, 1.0)
            assert phi_o == pytest.approx(row["mean_flow"], rel=0.02)  # Baratron noise 0.08 %, wheel speed nominal
            assert phi_p == pytest.approx(
                row["mean_flow"], rel=0.1
            )  # mean of 8 probes in the 1.9-dynamic-head distortion


# ------------------------------------------------------------------------------------------ case 1: confinement
@pytest.mark.parametrize("how", ["dotdot", "absolute", "symlink"])
def test_manifest_file_outside_the_run_folder_is_refused_unopened(ci_campaign, tmp_path, how):
    run = _copy(ci_campaign, tmp_path, FORCED)
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET first line\n")
    if how == "dotdot":
        name = "../" * (len(run.resolve().parts) + 2) + str(secret.resolve()).lstrip("/")  # ../../../../<any file>
    elif how == "absolute":
        name = str(secret.resolve())
    else:
        (run / "link.txt").symlink_to(secret)
        name = "link.txt"
    m = _manifest(run)
    m["files"].append({"file": name, "instrument": "scanivalve"})
    _write_manifest(run, m)
    expected = {
        "dotdot": r"expected a path inside the run folder \(no '\.\.'\), found '(\.\./)+.*secret\.txt' \(not opened\)",
        "absolute": r"expected a path relative to the run folder, found the absolute path '.*secret\.txt' \(not opened\)",
        "symlink": r"expected a file inside the run folder, found 'link\.txt', a symbolic link to a file outside it",
    }[how]
    msg = _raises(lambda: F.validate_run(run), r"manifest\.yaml: files\[2\] key 'file': " + expected)
    assert "TOPSECRET" not in msg


def test_readers_are_not_called_before_the_manifest_is_accepted(ci_campaign, tmp_path, monkeypatch):
    run = _copy(ci_campaign, tmp_path, FORCED)
    m = _manifest(run)
    m["files"].append({"file": "../../../../etc/hostname", "instrument": "scanivalve"})
    _write_manifest(run, m)
    opened = []
    monkeypatch.setitem(F._READERS, "hotwire", lambda p: opened.append(p))
    monkeypatch.setattr(F, "read_scanivalve", lambda p, **k: opened.append(p))
    with pytest.raises(RawFormatError, match=r"files\[2\] key 'file'"):
        F.validate_run(run)
    assert opened == []


# ------------------------------------------------------------------------------------------ case 2: one gate
def test_unknown_instrument_stops_validation_and_ingest(ci_campaign, tmp_path):
    from analysis.processing.ingest import ingest_run

    run = _copy(ci_campaign, tmp_path, CAL)
    m = _manifest(run)
    m["files"][3]["instrument"] = "hot-wire"
    _write_manifest(run, m)
    pat = (
        r"manifest\.yaml: files\[3\] \(hotwire_1\.h5\) key 'instrument': "
        r"expected one of \['hotwire', 'agv', 'scanivalve'\], found 'hot-wire'"
    )
    _raises(lambda: F.read_manifest(run), pat)
    _raises(lambda: ingest_run(run), pat)  # ingest depends on validate_run: the record is not silently skipped


def test_ingest_reads_each_file_once_through_validate_run(ci_campaign, tmp_path, monkeypatch):
    from analysis.processing.ingest import ingest_run

    run = _copy(ci_campaign, tmp_path, FORCED)
    calls = []
    for inst in ("hotwire", "agv"):
        real = F._READERS[inst]
        monkeypatch.setitem(F._READERS, inst, lambda p, real=real: calls.append(Path(p).name) or real(p))
    monkeypatch.setattr(F, "read_hotwire_log", lambda p: pytest.fail("ingest re-read hotwire.h5"))
    monkeypatch.setattr(F, "read_agv_log", lambda p: pytest.fail("ingest re-read agv.h5"))
    data = ingest_run(run)
    assert sorted(calls) == ["agv.h5", "hotwire.h5"] and len(data.records) == 1


def test_ingest_checks_the_manifest_against_the_campaign_sheet(ci_campaign, tmp_path):
    from analysis.processing.ingest import ingest_run

    run = _copy(ci_campaign, tmp_path, FORCED)
    m = _manifest(run)
    m["run"]["excitation_frequency"] = 0.45
    _write_manifest(run, m)
    _raises(
        lambda: ingest_run(run),
        r"key 'run\.excitation_frequency': expected 0\.4 \(the run sheet .*campaign/runs\.tsv, "
        rf"row '{FORCED}'\), found 0\.45",
    )


# ------------------------------------------------------------------------------------------ case 3: manifest form
@pytest.mark.parametrize(
    "edit, pattern",
    [
        (
            lambda m: m.update(files=[]),
            r"key 'files': expected the run's files \(a forced run has hotwire and agv files\), "
            r"found an empty list",
        ),
        (lambda m: m.update(files=None), r"key 'files': expected a list of \{file, instrument\} entries .*found null"),
        (
            lambda m: m.update(run="forced at 0.4"),
            r"key 'run': expected a mapping \(the run-sheet row.*found str 'forced at 0\.4'",
        ),
        (
            lambda m: m["files"].append(dict(m["files"][0])),
            r"files\[2\] \(hotwire\.h5\): expected each file listed once, found a second entry for the file of files\[0\]",
        ),
        (
            lambda m: m["files"].append({"file": "./hotwire.h5", "instrument": "hotwire"}),
            r"files\[2\] \(\./hotwire\.h5\): expected each file listed once, found a second entry for the file of files\[0\]",
        ),
        (
            lambda m: m.update(files=m["files"][:1]),
            r"key 'files': expected hotwire and agv files for a forced run \(docs/raw-formats\.md\), found no agv file",
        ),
        (lambda m: m.update(kind="surge"), r"key 'kind': expected one of \[.*\], found 'surge'"),
        (
            lambda m: m["files"][0].update(screen_angle_deg=1e308),
            r"files\[0\] \(hotwire\.h5\) key 'screen_angle_deg': expected a value in \[-720, 720\] deg \(physical range\), found 1e\+308 deg",
        ),
        (
            lambda m: m["conditions"].update(ambient_temperature_K=-5.0),
            r"key 'conditions\.ambient_temperature_K': expected a value in \[200, 350\] K \(physical range\), found -5\.0 K",
        ),
    ],
)
def test_manifest_form_errors(ci_campaign, tmp_path, edit, pattern):
    run = _copy(ci_campaign, tmp_path, FORCED)
    m = _manifest(run)
    edit(m)
    _write_manifest(run, m)
    _raises(lambda: F.validate_run(run), r"manifest\.yaml: " + pattern)


def test_manifest_duplicate_key_and_bad_bytes(ci_campaign, tmp_path):
    run = _copy(ci_campaign, tmp_path, FORCED)
    text = (run / "manifest.yaml").read_text()
    (run / "manifest.yaml").write_text(text.replace("kind: forced\n", "kind: forced\nkind: noise\n", 1))
    _raises(lambda: F.read_manifest(run), r"manifest\.yaml: line 5: duplicate key 'kind' \(first at line 4\)")
    (run / "manifest.yaml").write_bytes(text.encode().replace(b"campaign: ci", b"campaign: \xe9t\xe9"))
    _raises(
        lambda: F.read_manifest(run),
        r"manifest\.yaml: expected a run manifest \(YAML, UTF-8 text\), found a binary or non-UTF-8 file \(byte \d+",
    )


# ------------------------------------------------------------------------------------------ case 4: truncated scans
def _scan_text(ci_campaign, run_id=STEADY, name="scanivalve.txt") -> str:
    return (ci_campaign.raw / run_id / name).read_text()


def test_every_truncation_of_a_scan_is_refused_or_harmless(ci_campaign, tmp_path):
    """Cut the file at every byte of its last three rows: each cut is an error or reads the original numbers."""
    ports = scanivalve_ports(RigConfig.from_yaml(REPO / "config/rigs/mit_three_stage.yaml"))
    text = _scan_text(ci_campaign)
    full = F.read_scanivalve(ci_campaign.raw / STEADY / "scanivalve.txt").table
    start = len(text) - len("".join(text.splitlines(keepends=True)[-3:]))
    n_err = n_ok = 0
    p = tmp_path / "scanivalve.txt"
    for cut in range(start, len(text)):
        p.write_text(text[:cut])
        try:
            scan = F.read_scanivalve(p)
            C.check_scan_ports(scan, ports)
        except RawFormatError as exc:
            assert str(p) in str(exc)
            n_err += 1
            continue
        n_ok += 1
        assert scan.table[["port", "channel", "pressure"]].equals(full[["port", "channel", "pressure"]]), cut
    assert n_err >= len(text) - start - 1 and n_ok <= 1  # only the cut of the final newline keeps every number


@pytest.mark.parametrize(
    "cut, pattern",
    [
        (
            lambda t: t[:-2],
            r"line 47 column 'pressure': expected a complete last row \(about 6 significant digits, \d decimals as "
            r"the other rows\) and a final newline, found '37\\torifice_dp\\t\d\.\d+' with \d digit\(s\), \d decimal\(s\) "
            r"\(the file ends there without a newline: a truncated write\?\)",
        ),
        (
            lambda t: t[: t.rindex("\t") + 1],
            r"line 47: expected 3 tab-separated fields \(port, channel, pressure\), found "
            r"'37\\torifice_dp\\t' \(the file ends there without a newline",
        ),
        (
            lambda t: t[: t.rindex("37\t")],
            r"column 'channel' \(port 37\): expected every channel of the rig's port map \(37 channels, "
            r"ports 1-37\), found no row for channel 'orifice_dp' \(last row: port 36 'screen_static_02'",
        ),
    ],
)
def test_truncated_scan_messages(ci_campaign, tmp_path, cut, pattern):
    run = _copy(ci_campaign, tmp_path, STEADY)
    text = (run / "scanivalve.txt").read_text()
    assert re.search(r"\n37\torifice_dp\t\d\.\d{5}\n$", text), text[
        -30:
    ]  # last row: orifice dp (phi = 0.5: ~3.1 inH2O)
    (run / "scanivalve.txt").write_text(cut(text[:-1]))
    _raises(lambda: F.validate_run(run), r"scanivalve\.txt: " + pattern)


def test_missing_channel_and_wrong_port(ci_campaign, tmp_path):
    run = _copy(ci_campaign, tmp_path, STEADY)
    lines = (run / "scanivalve.txt").read_text().splitlines()
    (run / "scanivalve.txt").write_text("\n".join(line for line in lines if "pitot_static_03" not in line) + "\n")
    _raises(
        lambda: F.validate_run(run),
        r"scanivalve\.txt: column 'channel' \(port 22\): expected every channel of the rig's port map"
        r".*found no row for channel 'pitot_static_03'",
    )
    swapped = [line.replace("21\tpitot_total_03", "49\tpitot_total_03") for line in lines]
    (run / "scanivalve.txt").write_text("\n".join(swapped) + "\n")
    _raises(
        lambda: F.validate_run(run),
        r"scanivalve\.txt: column 'port' \(channel 'pitot_total_03'\): expected port 21 "
        r"\(the rig's port map\), found port 49",
    )


def test_calibration_scan_needs_only_the_pitot_channels(ci_campaign, tmp_path):
    run = _copy(ci_campaign, tmp_path, CAL)
    p = run / "scanivalve_2.txt"
    lines = p.read_text().splitlines()
    p.write_text(
        "\n".join(line for line in lines if "orifice_dp" not in line and "upstream_static_04" not in line) + "\n"
    )
    flags = F.validate_run(run, _row(ci_campaign, CAL))["flags"]
    assert flags == [
        "scanivalve_2.txt: 2 channel(s) of the port map not logged (not needed for this run): upstream_static_04, orifice_dp"
    ]
    p.write_text("\n".join(line for line in lines if "pitot_total_02" not in line) + "\n")
    _raises(
        lambda: F.validate_run(run),
        r"scanivalve_2\.txt: column 'channel' \(port 19\): expected the pitot_total/pitot_static "
        r"channels of the rig's port map, found no row for channel 'pitot_total_02'$",
    )


# ------------------------------------------------------------------------------------------ case 5: unit vs physics
@pytest.mark.parametrize("true_unit, label", [("inH2O", "Pa"), ("kPa", "Pa"), ("Pa", "kPa"), ("psi", "inH2O")])
def test_scan_unit_is_checked_against_physics(ci_campaign, tmp_path, true_unit, label):
    """Numbers in ``true_unit`` labelled ``label``: phi is off by sqrt(factor) -> error naming both units."""
    run = _copy(ci_campaign, tmp_path, STEADY)
    scan = F.read_scanivalve(run / "scanivalve.txt")
    F.write_scanivalve(
        run / "scanivalve.txt",
        ports=scan.table["port"],
        channels=scan.table["channel"],
        pressures_Pa=scan.table["pressure_Pa"],
        unit=true_unit,
        screen_angle_deg=0.0,
        ambient_pressure_Pa=scan.ambient_pressure_Pa,
        ambient_temperature_K=scan.ambient_temperature_K,
        run_id=STEADY,
        timestamp="t",
    )
    text = (run / "scanivalve.txt").read_text().replace(f"# unit: {true_unit}\n", f"# unit: {label}\n")
    (run / "scanivalve.txt").write_text(text)
    row = _row(ci_campaign, STEADY)
    msg = _raises(
        lambda: F.validate_run(run, row),
        rf"scanivalve\.txt: column 'pressure' \(header unit '{label}'\): expected a flow coefficient in 0\.2-1 .*"
        rf"found values that look like {true_unit}: implied phi = ([0-9.e+-]+) \(orifice\) at 2400 rpm",
    )
    phi = float(re.search(r"implied phi = ([0-9.e+-]+)", msg).group(1))
    expected = row["mean_flow"] * math.sqrt(F.PRESSURE_UNITS_PA[label] / F.PRESSURE_UNITS_PA[true_unit])
    assert phi == pytest.approx(expected, rel=0.02)  # inH2O as Pa: 0.5 / sqrt(249.09) = 0.0317
    as_true = float(re.search(rf"read as {true_unit} phi = ([0-9.e+-]+)", msg).group(1))
    assert as_true == pytest.approx(row["mean_flow"], rel=0.02)


def test_pitot_and_orifice_must_agree_and_sheet_flow_is_flagged(ci_campaign, tmp_path):
    run = _copy(ci_campaign, tmp_path, STEADY)
    text = (run / "scanivalve.txt").read_text()
    head, value = text.rstrip("\n").rsplit("\t", 1)
    (run / "scanivalve.txt").write_text(f"{head}\t{float(value) * 2.5:.6g}\n")  # orifice_dp x 2.5: orifice phi x 1.58
    _raises(
        lambda: F.validate_run(run),
        r"scanivalve\.txt: channels 'pitot_total_\*'/'pitot_static_\*' vs 'orifice_dp': "
        r"expected Pitot and orifice flow coefficients within 30 %, found Pitot phi = 0\.48\d, "
        r"orifice phi = 0\.79\d \(-39 %\) at 2400 rpm",
    )
    (run / "scanivalve.txt").write_text(text)
    row = _row(ci_campaign, STEADY) | {"mean_flow": 0.6}
    m = _manifest(run)
    m["run"]["mean_flow"] = 0.6
    _write_manifest(run, m)
    flags = F.validate_run(run, row)["flags"]
    assert len(flags) == 1 and re.search(
        r"scanivalve\.txt: orifice flow coefficient 0\.501 vs run sheet mean_flow 0\.6 \(-16\.\d %, "
        r"more than 10 %\) with unit 'inH2O'",
        flags[0],
    ), flags


# ------------------------------------------------------------------------------------------ case 6: physical ranges
@pytest.mark.parametrize(
    "old, new, pattern",
    [
        (
            "# ambient_pressure: {p} Pa",
            "# ambient_pressure: 0 Pa",
            r"header field 'ambient_pressure': expected a value in \[50000, 110000\] Pa \(physical range\), found 0 Pa",
        ),
        (
            "# ambient_pressure: {p} Pa",
            "# ambient_pressure: 1e308 Pa",
            r"header field 'ambient_pressure': .*found 1e308 Pa",
        ),
        ("# ambient_pressure: {p} Pa", "# ambient_pressure: 101.3 kPa", None),  # another unit: converted, accepted
        (
            "# ambient_temperature: {t} K",
            "# ambient_temperature: -5 K",
            r"header field 'ambient_temperature': expected a value in \[200, 350\] K \(physical range\), found -5 K",
        ),
        (
            "# screen_angle: 0.000 deg",
            "# screen_angle: 1e308 deg",
            r"header field 'screen_angle': expected a value in \[-720, 720\] deg \(physical range\), found 1e308 deg",
        ),
    ],
)
def test_scan_header_physical_ranges(ci_campaign, tmp_path, old, new, pattern):
    src = ci_campaign.raw / STEADY / "scanivalve.txt"
    scan = F.read_scanivalve(src)
    old = old.format(p=f"{scan.ambient_pressure_Pa:.1f}", t=f"{scan.ambient_temperature_K:.2f}")
    text = src.read_text()
    assert old in text
    p = tmp_path / "scanivalve.txt"
    p.write_text(text.replace(old, new))
    if pattern is None:
        assert F.read_scanivalve(p).ambient_pressure_Pa == pytest.approx(101300.0)
    else:
        _raises(lambda: F.read_scanivalve(p), re.escape(str(p)) + ": " + pattern)


def test_hotwire_screen_angle_range(ci_campaign, tmp_path):
    import h5py

    run = _copy(ci_campaign, tmp_path, FORCED)
    with h5py.File(run / "hotwire.h5", "r+") as f:
        f["general/screen_angle"][()] = 1e308
    _raises(
        lambda: F.validate_run(run),
        r"hotwire\.h5: dataset 'general/screen_angle': expected a value in \[-720, 720\] deg "
        r"\(physical range\), found 1e\+308 deg",
    )


def test_scan_not_utf8(ci_campaign, tmp_path):
    p = tmp_path / "scanivalve.txt"
    p.write_bytes(_scan_text(ci_campaign).encode().replace(b"scanner:", b"scanner \xb0:"))
    _raises(
        lambda: F.read_scanivalve(p),
        r"scanivalve\.txt: file: expected UTF-8 text, found a byte that is not UTF-8 at offset \d+",
    )


# ------------------------------------------------------------------------------------------ case 7: manifest vs sheet
def test_manifest_and_run_sheet_disagree(ci_campaign, tmp_path):
    run = _copy(ci_campaign, tmp_path, FORCED)
    row = _row(ci_campaign, FORCED)
    m = _manifest(run)
    m["run"]["excitation_frequency"] = 0.45
    m["run"]["controller"] = "DF"
    m["run"]["mean_flow"] = row["mean_flow"] * (1 + 3e-6)  # within the 6-digit rounding of the sheet: agrees
    _write_manifest(run, m)
    sheet = ci_campaign.run_sheet
    msg = _raises(
        lambda: F.validate_run(run, row, sheet_path=sheet),
        rf"manifest\.yaml: key 'run\.controller': expected 'none' \(the run sheet {re.escape(str(sheet))}, row '{FORCED}'\), "
        r"found 'DF' — the manifest and the run sheet disagree \(numbers compared to a relative tolerance of 1e-05\); "
        r"also key 'run\.excitation_frequency': expected 0\.4 .*found 0\.45",
    )
    assert "mean_flow" not in msg
    m["run"] = {**_manifest(ci_campaign.raw / FORCED)["run"], "excitaton_frequency": 0.4}
    _write_manifest(run, m)
    _raises(
        lambda: F.validate_run(run, row),
        r"key 'run' field\(s\) 'excitaton_frequency' \(did you mean 'excitation_frequency'\?\): "
        r"expected only run-sheet columns",
    )


def test_nan_and_null_agree_and_recorded_sheet_defaults_are_skipped(ci_campaign):
    m = F.read_manifest(ci_campaign.raw / STEADY)
    row = _row(ci_campaign, STEADY) | {"seed": -1, "rig_variant": "nominal"}  # a recorded sheet without these columns
    assert m["run"]["excitation_frequency"] is None and np.isnan(row["excitation_frequency"])
    C.check_manifest_against_sheet(m, row, manifest_path="manifest.yaml", sheet_path="runs.tsv")
    with pytest.raises(RawFormatError, match=r"key 'run\.end_flow': expected nan .*found 0\.3"):
        C.check_manifest_against_sheet({**m, "run": {**m["run"], "end_flow": 0.3}}, row, manifest_path="manifest.yaml")


# ------------------------------------------------------------------------------------------ case 8: atomic writes
@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_outputs_get_umask_permissions(tmp_path, mask):
    import pandas as pd

    from analysis.report import io

    old = os.umask(mask)
    try:
        io.write_json({"a": 1}, tmp_path / "a.json")
        io.write_table(pd.DataFrame({"x": [1.0]}), tmp_path / "t.csv")
    finally:
        os.umask(old)
    for name in ("a.json", "t.csv", "t.md"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o666 & ~mask, name


_WRITER = """
import sys, time
sys.path.insert(0, {repo!r})
from analysis.report.io import atomic_path
with atomic_path({target!r}) as tmp:
    tmp.write_text("half a product")
    print(tmp, flush=True)
    time.sleep(120)
"""


def _start_writer(target: Path):
    proc = subprocess.Popen(
        [sys.executable, "-c", _WRITER.format(repo=str(REPO), target=str(target))], stdout=subprocess.PIPE, text=True
    )
    tmp = Path(proc.stdout.readline().strip())
    assert tmp.exists() and tmp.parent == target.parent and tmp.name.startswith(f".{target.name}.")
    return proc, tmp


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killed_writer_leaves_no_temp_file_after_the_next_write(tmp_path, sig):
    from analysis.report import io

    target = tmp_path / "out" / "summary.json"
    proc, tmp = _start_writer(target)
    # a second, live writer of the same target: its temp file must survive the rerun below
    live, live_tmp = _start_writer(target)
    proc.send_signal(sig)
    proc.wait(timeout=30)
    assert tmp.exists() and not target.exists()  # killed: it could not clean up, the product never appeared
    try:
        io.write_json({"ok": True}, target)  # the next run of the same write
        left = sorted(p.name for p in target.parent.glob(f".{target.name}.*"))
        assert left == [live_tmp.name]  # the dead writer's file is gone, the live one's is not
        assert yaml.safe_load(target.read_text()) == {"ok": True}
    finally:
        live.kill()
        live.wait(timeout=30)
    io.write_json({"ok": 2}, target)
    assert not list(target.parent.glob(f".{target.name}.*"))


def test_failed_block_removes_its_temp_file(tmp_path):
    from analysis.report.io import atomic_path

    with pytest.raises(RuntimeError):
        with atomic_path(tmp_path / "x.csv") as tmp:
            tmp.write_text("partial")
            raise RuntimeError("writer failed")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------------------ case 9: reproducible SVG
def test_svg_rebuild_changes_no_byte(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.report.io import save_figure

    def build():
        fig, ax = plt.subplots(figsize=(4, 3))
        theta = np.linspace(0, 2 * np.pi, 100)
        ax.fill_between(theta, np.sin(theta), alpha=0.3)  # clip paths and ids: the hash salt matters
        ax.plot(theta, np.cos(theta), label="cos")
        ax.legend()
        return fig

    out = []
    for k in range(2):
        save_figure(build(), tmp_path / f"{k}" / "fig.png")
        out.append(((tmp_path / f"{k}" / "fig.svg").read_bytes(), (tmp_path / f"{k}" / "fig.png").read_bytes()))
        time.sleep(1.1)  # a date in the file would differ
    assert out[0][0] == out[1][0] and out[0][1] == out[1][1]
    assert b"<dc:date>" not in out[0][0] and b'id="' in out[0][0]
