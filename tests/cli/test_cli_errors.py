"""`stallscope` on bad input (issue 9, issue 13): one line ``stallscope: error: ...`` naming the file and key,
exit status 1 (2 only for argparse's usage errors), no traceback for any OSError; a broken stdout pipe is quiet
(exit 141); ``--version``.

Every command runs as a subprocess (``python -m analysis.cli``), most of them from a folder outside the checkout.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config" / "config.yaml"


def run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "analysis.cli", *map(str, args)], capture_output=True, text=True, timeout=120, cwd=cwd
    )


def assert_user_error(r, *fragments):
    """Exit 1, one ``stallscope: error:`` line on stderr holding every fragment, nothing on stdout."""
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("stallscope: error: "), r.stderr
    for f in fragments:
        assert str(f) in lines[0], (f, lines[0])
    assert r.stdout == ""
    return lines[0]


def write_frd(path: Path, pole: complex = -0.05 + 0.33j) -> Path:
    """A one-pole complex-harmonic FRD (docs/frd-format.md): g(i w) = 1 / (i w - pole), w in [-3, 3]."""
    w = np.linspace(-3.0, 3.0, 61)
    g = 1.0 / (1j * w - pole)
    np.savez(path, frequency=w, response=g[None, None, :], std=np.full((1, 1, w.size), 1e-3))
    return path


# ---------------------------------------------------------------------------- stallscope model --compressor
@pytest.mark.parametrize(
    "content,expected",
    [
        (b"frequency,re,im\n0.1,1.0,0.0\n", "expected a compressor file (YAML mapping"),  # text, but a YAML scalar
        (b"\x89HDF\r\n\x1a\n\x00\xff\xfe binary", "non-UTF-8 file"),  # a binary file
        (b"geometry: {a: 1\n", "found invalid YAML"),  # broken YAML
        (b"", "found an empty file"),
    ],
)
def test_model_compressor_not_yaml(tmp_path, content, expected):
    bad = tmp_path / "not_a_compressor.csv"
    bad.write_bytes(content)
    assert_user_error(run("model", "stall-point", "--compressor", bad, cwd=tmp_path), bad, expected)


def test_model_compressor_duplicate_key_names_line_and_key(tmp_path):
    text = (REPO / "config/compressors/mit_three_stage.yaml").read_text().splitlines()
    k = next(i for i, line in enumerate(text) if line.strip().startswith("tau_f:"))
    text.insert(k + 1, text[k])  # the same key twice in the `losses` mapping
    bad = tmp_path / "dup.yaml"
    bad.write_text("\n".join(text) + "\n")
    assert_user_error(
        run("model", "stall-point", "--compressor", bad, cwd=tmp_path),
        bad,
        f"line {k + 2}: duplicate key 'tau_f' (first at line {k + 1})",
    )


def test_model_compressor_missing(tmp_path):
    assert_user_error(
        run("model", "modes", "--phi", "0.5", "--compressor", tmp_path / "nope.yaml", cwd=tmp_path),
        tmp_path / "nope.yaml",
        "not found",
    )


# ---------------------------------------------------------------------------- stallscope fit
def test_fit_json_to_a_directory(tmp_path):
    frd = write_frd(tmp_path / "g.npz")
    out_dir = tmp_path / "results"
    out_dir.mkdir()
    msg = assert_user_error(run("fit", frd, "--order", "1", "--json", out_dir, cwd=tmp_path), out_dir, "directory")
    assert "--json" in msg
    assert list(out_dir.iterdir()) == []  # nothing half-written inside it


def test_fit_missing_file(tmp_path):
    assert_user_error(run("fit", tmp_path / "nope.npz", cwd=tmp_path), tmp_path / "nope.npz")


def test_fit_broken_pipe_is_quiet(tmp_path):
    """`stallscope fit ... --json - | head`: the reader closes early; no BrokenPipeError traceback."""
    frd = write_frd(tmp_path / "g.npz")
    p = subprocess.Popen(
        [sys.executable, "-m", "analysis.cli", "fit", str(frd), "--orders", "1-3", "--json", "-"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
    )
    p.stdout.close()  # the reader is gone before the command writes (it is still importing numpy)
    err = p.stderr.read().decode()
    code = p.wait(timeout=120)
    assert err == "", err
    assert code == 141  # 128 + SIGPIPE, as a C tool killed by the signal


def test_json_into_head_exits_141_quietly(tmp_path):
    """`stallscope model tf ... --json | head -2` with ~6 MB of JSON: the reader leaves long before the end; exit
    141 (128 + SIGPIPE), nothing on stderr, and head got the start of the JSON."""
    import shutil

    if shutil.which("head") is None:
        pytest.skip("no head(1)")
    cmd = (
        f"'{sys.executable}' -m analysis.cli model tf --phi 0.5 --freq 0.05:3:4000 --n-steady 8 "
        "--n-perturbation 4 --json 2>err.txt | head -2; echo ${PIPESTATUS[0]} > status.txt"
    )
    r = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.stdout.splitlines() == ["{", '  "compressor": "MIT three-stage compressor",']
    assert (tmp_path / "status.txt").read_text().strip() == "141"
    assert (tmp_path / "err.txt").read_text() == ""


def test_fit_json_stdout_recovers_the_pole(tmp_path):
    """The same command with a reader: the JSON on stdout holds the pole of the analytic FRD."""
    import json

    pole = -0.05 + 0.33j
    r = run("fit", write_frd(tmp_path / "g.npz", pole), "--order", "1", "--json", "-", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    ((re, im),) = json.loads(r.stdout)["poles"]
    assert abs(complex(re, im) - pole) < 1e-8


# ---------------------------------------------------------------------------- stallscope simulate
def test_simulate_plan_outside_the_checkout(tmp_path):
    """The default --config is relative to the working directory: outside the checkout it does not exist."""
    msg = assert_user_error(run("simulate", "plan", cwd=tmp_path), "config/config.yaml", "no such config file")
    assert "--config" in msg


def test_simulate_plan_missing_config(tmp_path):
    missing = tmp_path / "no" / "config.yaml"
    assert_user_error(run("simulate", "plan", "--config", missing, cwd=tmp_path), missing, "no such config file")


def test_simulate_plan_config_is_a_directory(tmp_path):
    assert_user_error(run("simulate", "plan", "--config", tmp_path, cwd=tmp_path), tmp_path, "directory")


def _edited_config(tmp_path, old, new):
    text = CONFIG.read_text()
    assert old in text, f"the test's anchor {old!r} is not in {CONFIG}"
    path = tmp_path / "config.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_simulate_misspelt_top_level_section(tmp_path):
    cfg = _edited_config(tmp_path, "\nsimulation:\n", "\nsimulaton:\n")
    assert_user_error(
        run("simulate", "plan", "--config", cfg, "--out", tmp_path / "x.tsv", cwd=REPO),
        cfg,
        "unknown top-level section 'simulaton'",
        "did you mean 'simulation'",
    )
    assert not (tmp_path / "x.tsv").exists()


def test_simulate_duplicate_key_in_config(tmp_path):
    cfg = _edited_config(tmp_path, "\n  n_steady: 32", "\n  n_steady: 32\n  n_steady: 24")
    lines = cfg.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("  n_steady:")) + 1
    assert_user_error(
        run("simulate", "plan", "--config", cfg, "--out", tmp_path / "x.tsv", cwd=REPO),
        cfg,
        f"line {first + 1}: duplicate key 'n_steady' (first at line {first})",
    )


def test_simulate_applies_the_section_schemas(tmp_path):
    """A value of the wrong type inside `simulation` (simulation.schema.yaml) is refused, naming the key."""
    cfg = _edited_config(tmp_path, "  sim_rate_hz: 1000.0", "  sim_rate_hz: fast")
    assert_user_error(
        run("simulate", "plan", "--config", cfg, "--out", tmp_path / "x.tsv", cwd=REPO),
        cfg,
        "key 'simulation.sim_rate_hz'",
        "'fast'",
        "simulation.schema.yaml",
    )


def test_simulate_unknown_key_inside_a_section(tmp_path):
    cfg = _edited_config(tmp_path, "\n  n_perturbation:", "\n  n_perturbaton:")
    assert_user_error(
        run("simulate", "plan", "--config", cfg, "--out", tmp_path / "x.tsv", cwd=REPO),
        cfg,
        "key 'model': unknown key 'n_perturbaton'",
        "did you mean 'n_perturbation'",
    )


# ---------------------------------------------------------------------------- --version
def test_version_is_the_project_version(tmp_path):
    expected = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    r = run("--version", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"stallscope {expected}"


# ---------------------------------------------------------------------------- exit status: usage vs user errors
def test_usage_error_is_exit_2_user_error_exit_1(tmp_path):
    """argparse's usage errors keep exit 2 (its usage line + message); a bad value the program finds is exit 1."""
    r = run("model", "modes", cwd=tmp_path)  # --phi missing: a usage error
    assert r.returncode == 2 and "the following arguments are required: --phi" in r.stderr
    assert "Traceback" not in r.stderr
    assert_user_error(run("model", "modes", "--phi", "0.5", "--extent", "400", cwd=tmp_path), "extent")


def test_permission_error_is_one_line(tmp_path, monkeypatch, capsys):
    """Any OSError (here PermissionError: root can read a chmod-0 file, so the reader is made to refuse) is one line."""
    import errno

    from analysis.cli import main
    from analysis.rigdata import frd as frd_module

    frd = write_frd(tmp_path / "g.npz")

    def refuse(path):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(frd_module, "read_frd", refuse)
    assert main(["fit", str(frd), "--order", "1"]) == 1
    err = capsys.readouterr().err
    assert err == f"stallscope: error: {frd}: Permission denied\n"


def test_is_a_directory_is_one_line(tmp_path):
    d = tmp_path / "comp.yaml"
    d.mkdir()
    assert_user_error(run("model", "stall-point", "--compressor", d, cwd=tmp_path), d, "directory")
    assert_user_error(run("fit", d, cwd=tmp_path), d, "directory")


def test_json_into_a_missing_folder_is_refused_before_the_work(tmp_path):
    target = tmp_path / "no" / "fit.json"
    assert_user_error(
        run("fit", write_frd(tmp_path / "g.npz"), "--order", "1", "--json", target, cwd=tmp_path),
        "--json",
        target,
        "existing folder",
    )
