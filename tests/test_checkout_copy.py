"""tools/checkout_copy.py: the scratch copy behind the workflow tests, the workflow benchmark and the SLURM test.

Checked against what a clean clone of the same repository holds (``git clone``, independent of the copy).
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from checkout_copy import copy_checkout  # noqa: E402


def _git(cwd, *args):
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


@pytest.fixture
def repo(tmp_path):
    r = tmp_path / "repo"
    (r / "workflow" / "schemas").mkdir(parents=True)
    (r / "workflow" / "schemas" / "config.schema.yaml").write_text("type: object\n")
    (r / "analysis" / "resources").mkdir(parents=True)
    os.symlink("../../workflow/schemas", r / "analysis" / "resources" / "schemas")
    (r / "run.sh").write_text("#!/bin/sh\n")
    os.chmod(r / "run.sh", 0o755)
    _git(r, "init", "-q")
    _git(r, "add", ".")
    _git(r, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x")
    (r / "untracked.txt").write_text("not in a clone\n")
    (r / "data").mkdir()
    (r / "data" / "raw.h5").write_bytes(b"\x89HDF")
    return r


def _listing(root):
    out = {}
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if x != ".git"]
        for name in dirs + files:
            p = Path(d) / name
            rel = p.relative_to(root).as_posix()
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_file():
                out[rel] = ("file", p.read_bytes(), os.stat(p).st_mode & 0o777)
    return out


def test_copy_holds_what_a_clone_holds_links_as_links(repo, tmp_path):
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(repo), str(clone)], check=True)
    copy = tmp_path / "copy"
    copy_checkout(copy, root=repo)
    assert _listing(copy) == _listing(clone)
    assert (copy / "analysis" / "resources" / "schemas").is_symlink()
    assert (copy / "analysis" / "resources" / "schemas" / "config.schema.yaml").read_text() == "type: object\n"


def test_command_line_copies_this_checkout(tmp_path):
    dest = tmp_path / "dest"
    subprocess.run([sys.executable, str(ROOT / "tools" / "checkout_copy.py"), str(dest)], check=True)
    assert (dest / "analysis" / "resources" / "schemas").is_symlink()
    assert (dest / "analysis" / "resources" / "schemas" / "config.schema.yaml").is_file()
    assert (dest / "Snakefile").read_bytes() == (ROOT / "Snakefile").read_bytes()
