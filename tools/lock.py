"""Write ``requirements.lock``: the versions installed in this environment of stallscope's dependency closure.

Run by ``make lock`` (``.venv/bin/python tools/lock.py``). The closure starts from the ``dependencies`` and the ``test``
extra of ``pyproject.toml`` and follows the installed packages' requirements (``importlib.metadata``) recursively, with environment markers evaluated for this interpreter (and the extras each
requirement asks for). The versions are those ``pip freeze --all`` reports, so the lock is what ``pip freeze``
shows, filtered to what the project needs: no editable stallscope itself, nothing installed by hand beside it.
``make`` installs with ``pip install -c requirements.lock -e '.[test]'``.
"""

from __future__ import annotations

import os
import platform
import re
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from packaging.markers import default_environment
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
PROJECT = "stallscope"
EXTRAS = ("test",)


def canonical(name: str) -> str:
    """PEP 503 normalised name (``PyYAML`` -> ``pyyaml``, ``typing_extensions`` -> ``typing-extensions``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _wanted(req: Requirement, extras) -> bool:
    if req.marker is None:
        return True
    env = default_environment()
    return any(req.marker.evaluate({**env, "extra": e}) for e in (extras or {""}))


def project_requirements(pyproject=ROOT / "pyproject.toml", extras=EXTRAS) -> list[Requirement]:
    """The project's own requirements from ``pyproject.toml`` (the installed metadata can be older)."""
    import tomllib

    spec = tomllib.loads(Path(pyproject).read_text())["project"]
    texts = list(spec.get("dependencies", []))
    for extra in extras:
        texts += spec.get("optional-dependencies", {}).get(extra, [])
    return [Requirement(t) for t in texts]


def closure(extras=EXTRAS) -> set[str]:
    """Canonical names of every distribution stallscope (with ``extras``) needs, stallscope itself excluded."""
    seen: set[str] = set()
    todo = []

    def visit(reqs, want):
        for req in reqs:
            if not _wanted(req, want):
                continue
            key = canonical(req.name)
            if key not in seen or req.extras:
                seen.add(key)
                todo.append((req.name, set(req.extras)))

    visit(project_requirements(extras=extras), set())
    while todo:
        name, want = todo.pop()
        try:
            dist = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            raise SystemExit(f"tools/lock.py: {name} is required but not installed; run `make` first") from None
        visit([Requirement(t) for t in dist.requires or []], want)
    seen.discard(canonical(PROJECT))
    return seen


def frozen() -> dict[str, str]:
    """``pip freeze --all`` of this interpreter: canonical name -> the ``name==version`` line."""
    out = subprocess.run(
        [sys.executable, "-m", "pip", "freeze", "--all"], check=True, capture_output=True, text=True
    ).stdout
    lines = {}
    for line in out.splitlines():
        if "==" in line and not line.startswith(("#", "-")):
            lines[canonical(line.split("==", 1)[0])] = line.strip()
    return lines


def lock_text() -> str:
    """The lock file's content: a header, then one ``name==version`` line per package, sorted."""
    names, pins = closure(), frozen()
    missing = sorted(names - set(pins))
    if missing:
        raise SystemExit(f"tools/lock.py: not in `pip freeze`: {missing}")
    header = [
        "# requirements.lock: the exact versions of stallscope's dependency closure (dependencies + the test extra)",
        f"# made with Python {platform.python_version()} on {sys.platform}-{platform.machine()} by `make lock`",
        "# (tools/lock.py: `pip freeze --all` filtered to the closure). Used as constraints by the Makefile:",
        "#   pip install -c requirements.lock -e '.[test]'",
    ]
    return "\n".join(header + [pins[n] for n in sorted(names)]) + "\n"


def main(argv=None) -> int:
    target = Path((argv or sys.argv[1:] or [ROOT / "requirements.lock"])[0])
    text = lock_text()
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, target)
    print(f"{target}: {text.count(chr(10)) - 4} packages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
