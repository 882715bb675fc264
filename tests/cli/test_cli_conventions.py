"""Conventions every `stallscope` subcommand shares (issue 13 item 5, docs/cli.md): help text on every option,
``--json [FILE]`` the same everywhere, config paths against the config's folder, phase in ``model tf``."""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.cli import build_parser, config_base, main, resolve_config_paths

REPO = Path(__file__).resolve().parents[2]


def _walk(parser, prefix="stallscope"):
    """(command path, parser) for the top parser and every sub(sub)command."""
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _walk(sub, f"{prefix} {name}")


COMMANDS = dict(_walk(build_parser()))
LEAVES = {name: p for name, p in COMMANDS.items() if p.get_default("func") is not None}


def test_every_option_and_subcommand_has_help():
    missing = []
    for name, parser in COMMANDS.items():
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                helped = {a.dest for a in action._choices_actions if a.help}
                missing += [f"{name} {c}" for c in action.choices if c not in helped]
            elif not action.help or action.help == argparse.SUPPRESS:
                missing.append(f"{name} {'/'.join(action.option_strings) or action.dest}")
    assert not missing, f"options without help text: {missing}"
    assert len(LEAVES) >= 13  # model x4, control x3, simulate x4, fit, process: the walk saw them all


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_json_option_is_the_same_everywhere(name):
    """`--json [FILE]`: optional value, no value = stdout ('-')."""
    parser = LEAVES[name]
    action = next((a for a in parser._actions if "--json" in a.option_strings), None)
    assert action is not None, f"{name} has no --json"
    assert (action.nargs, action.const, action.default, action.metavar) == ("?", "-", None, "FILE")


def test_json_without_value_file_and_dash(tmp_path, capsys):
    """The three forms on `model steady` at uniform flow: phi(theta) = the mean flow at every angle (no distortion)."""
    argv = ["model", "steady", "--phi", "0.5", "--points", "8", "--n-steady", "4"]
    assert main(argv + ["--json"]) == 0
    bare = json.loads(capsys.readouterr().out)
    assert main(argv + ["--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out) == bare
    out = tmp_path / "steady.json"
    assert main(argv + ["--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("k_t = ") and json.loads(out.read_text()) == bare
    assert np.allclose(bare["phi_face"], 0.5, atol=1e-12) and np.allclose(bare["phi_xm"], 0.5, atol=1e-12)


def test_model_tf_prints_magnitude_and_phase(capsys):
    """The text columns are 20 log10|g_pp| and arg g_pp (deg) of the complex values the JSON carries."""
    argv = [
        "model",
        "tf",
        "--phi",
        "0.5",
        "--distortion",
        "1.9",
        "--freq",
        "0.2,0.7",
        "--harmonics",
        "0,1",
        "--n-steady",
        "8",
        "--n-perturbation",
        "4",
    ]
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["freq", "|g00|", "dB", "arg", "g00", "|g11|", "dB", "arg", "g11"]
    assert main(argv + ["--json"]) == 0
    resp = np.array(json.loads(capsys.readouterr().out)["response"])  # [p][q][k] = [re, im]
    g = resp[..., 0] + 1j * resp[..., 1]
    for k, line in enumerate(lines[1:3]):
        cols = [float(v) for v in line.split()]
        assert cols[0] == pytest.approx([0.2, 0.7][k])
        for i in range(2):
            assert cols[1 + 2 * i] == pytest.approx(20 * np.log10(abs(g[i, i, k])), abs=6e-3)
            assert cols[2 + 2 * i] == pytest.approx(np.degrees(np.angle(g[i, i, k])), abs=6e-3)


# ---------------------------------------------------------------------------- config paths
def test_config_base_is_the_config_folder_or_the_workflow_folder(tmp_path):
    assert config_base(REPO / "config" / "config.yaml") == REPO  # config/ beside the Snakefile: Snakemake's folder
    (tmp_path / "config").mkdir()
    assert config_base(tmp_path / "config" / "my.yaml") == tmp_path / "config"  # no Snakefile: the file's folder
    cfg = {
        "model": {"compressor": "comp.yaml", "n_steady": 8},
        "campaign": {"kind": "recorded", "path": "/abs/c"},
        "sysid": {"measured": {"a": "frd/a.npz"}},
    }
    out = resolve_config_paths(cfg, tmp_path)
    assert out["model"] == {"compressor": str(tmp_path / "comp.yaml"), "n_steady": 8}
    assert out["campaign"]["path"] == "/abs/c" and out["sysid"]["measured"]["a"] == str(tmp_path / "frd/a.npz")
    assert cfg["model"]["compressor"] == "comp.yaml"  # the input is not changed


def test_config_paths_resolve_against_the_config_file(tmp_path):
    """A config elsewhere with paths relative to itself works from any working directory; --out is the user's
    path (against the cwd). The sheet planned equals the committed sample campaign's (data/raw/sample/runs.tsv)."""
    from analysis.rigdata.formats import read_run_sheet

    elsewhere = tmp_path / "elsewhere"
    (elsewhere / "files").mkdir(parents=True)
    shutil.copy(REPO / "config/compressors/mit_three_stage.yaml", elsewhere / "files" / "comp.yaml")
    shutil.copy(REPO / "config/rigs/mit_three_stage.yaml", elsewhere / "files" / "rig.yaml")
    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    cfg["model"]["compressor"] = "files/comp.yaml"
    cfg["simulation"]["rig"] = "files/rig.yaml"
    cfg["simulation"]["campaigns_dir"] = "sheets"
    (elsewhere / "my.yaml").write_text(yaml.safe_dump(cfg))
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "analysis.cli",
            "simulate",
            "plan",
            "--config",
            str(elsewhere / "my.yaml"),
            "--campaign",
            "sample",
            "--out",
            "sample.tsv",
            "--json",
            "-",
        ],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)  # progress went to stderr: stdout is only the JSON
    assert Path(summary["run_sheet"]) == Path("sample.tsv") and (cwd / "sample.tsv").is_file()
    planned, committed = read_run_sheet(cwd / "sample.tsv"), read_run_sheet(REPO / "data/raw/sample/runs.tsv")
    assert planned["run_id"].tolist() == committed["run_id"].tolist()
    assert np.allclose(planned["mean_flow"], committed["mean_flow"], rtol=1e-5)
    assert summary["n_runs"] == len(committed)


def test_tracked_files_are_not_gitignored():
    """`.gitignore` lists no tracked file (issue 13: it listed config/config.yaml)."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    r = subprocess.run(["git", "ls-files", "-ci", "--exclude-standard"], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0 and r.stdout == "", r.stdout


def test_help_lists_every_command_without_importing_its_module():
    """``stallscope --help`` lists each subcommand with the same help its module registers, from the table
    (``analysis.cli.SUBCOMMANDS``) and without importing the heavy modules (scipy, python-control, the model)."""
    import subprocess
    import sys

    from analysis.cli import SUBCOMMANDS

    top = COMMANDS["stallscope"]
    (subs,) = [a for a in top._actions if isinstance(a, argparse._SubParsersAction)]
    registered = {a.dest: a.help for a in subs._choices_actions}
    assert registered == {name: help_text for name, (_, help_text) in SUBCOMMANDS.items()}
    code = (
        "import sys; from analysis.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "heavy = [m for m in ('scipy', 'control', 'pandas', 'matplotlib', 'analysis.model') if m in sys.modules]\n"
        "print('HEAVY', heavy, file=sys.stderr)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert "HEAVY []" in r.stderr, r.stderr[-2000:]
    for name in SUBCOMMANDS:
        assert name in r.stdout
