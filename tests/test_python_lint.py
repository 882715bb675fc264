"""Python lint of the package (issue 12): ``ruff check analysis`` with the rules of ``[tool.ruff.lint]`` in
pyproject.toml, and ``ruff format --check`` of every Python folder (pyflakes: unused names and imports, undefined names; pycodestyle's statement rules). The known
defect classes it guards against were real: unused locals hiding a dropped result, a lambda bound to a name,
several statements per line."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_analysis_passes_ruff_check():
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    assert ruff, "ruff is not installed (it is in the test extra: pip install -e '.[test]')"
    r = subprocess.run([ruff, "check", "--no-cache", "analysis"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]


FORMATTED = ("analysis", "tests", "benchmarks", "workflow", "tools")


def test_python_sources_are_ruff_formatted():
    """``ruff format --check`` (the formatter of ``[tool.ruff]``: 120 columns) over every Python folder."""
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    r = subprocess.run(
        [ruff, "format", "--check", "--no-cache", *FORMATTED], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, "run `ruff format " + " ".join(FORMATTED) + "`:\n" + r.stdout[-4000:] + r.stderr[-2000:]


def test_the_lint_catches_an_unused_import(tmp_path):
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    bad = tmp_path / "bad.py"
    bad.write_text("import os\nx = 1; y = 2\n")
    r = subprocess.run(
        [ruff, "check", "--no-cache", "--config", str(ROOT / "pyproject.toml"), str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 1 and "F401" in r.stdout and "E702" in r.stdout, r.stdout
