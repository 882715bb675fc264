"""requirements.lock (issue 13 item 6): the exact versions of the dependency closure, used by make and the conda env.

The versions are compared with what ``importlib.metadata`` finds installed (the lock is written from ``pip freeze``),
so the test fails when the environment drifts from the lock: reinstall (``make test``) or refresh (``make lock``).
"""

from __future__ import annotations

import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
LOCK = REPO / "requirements.lock"


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        if not line or line.startswith("#"):
            continue
        m = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([0-9][^\s;]*)", line)
        assert m, f"requirements.lock: expected name==version, got {line!r}"
        pins[_canonical(m[1])] = m[2]
    return pins


def test_lock_pins_the_installed_closure():
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import lock
    finally:
        sys.path.pop(0)
    pins = _pins()
    assert "stallscope" not in pins and "hypothesis" not in pins
    assert set(pins) == lock.closure(), "requirements.lock is not the dependency closure: run `make lock`"
    drift = {n: (v, metadata.version(n)) for n, v in pins.items() if metadata.version(n) != v}
    assert not drift, f"installed versions differ from requirements.lock (locked, installed): {drift}"
    # every direct dependency of pyproject.toml is pinned, inside its floor
    spec = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    from packaging.requirements import Requirement

    for text in spec["dependencies"] + spec["optional-dependencies"]["test"]:
        req = Requirement(text)
        assert req.specifier.contains(pins[_canonical(req.name)], prereleases=True), (text, pins[_canonical(req.name)])


def test_make_and_conda_install_from_the_lock():
    make = (REPO / "Makefile").read_text()
    assert "pip install -q -c requirements.lock -e '.[test]'" in make and "\nlock:" in make
    env = (REPO / "workflow/envs/stallscope.yaml").read_text()
    made_with = re.search(r"made with Python (\S+)", LOCK.read_text())[1]
    assert f"- python={made_with}\n" in env and "- -c ../../requirements.lock\n" in env


def test_no_test_imports_hypothesis():
    """hypothesis was a test dependency nothing imported: dropped from the test extra and the lock."""
    users = [
        str(p.relative_to(REPO))
        for p in REPO.joinpath("tests").rglob("*.py")
        if re.search(r"^\s*(import|from)\s+hypothesis\b", p.read_text(), re.M)
    ]
    assert users == []
    extra = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]["test"]
    assert not any(r.startswith("hypothesis") for r in extra)
