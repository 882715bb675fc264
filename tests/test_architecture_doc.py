"""The map is true (issue 12): ``docs/ARCHITECTURE.md`` is one page and names every package and rule file;
``docs/modules.md`` (the reference behind it) names every module of ``analysis/`` in its package's section and
every rule file of ``workflow/rules/``; neither names a module or rule file that does not exist.

"One page": at most 90 lines of text (tables and the data-flow sketch included) — what fits a printed page at the
width of the file (lines up to ~120 characters; a table row may be longer and then counts for the lines it wraps
to at 120 columns).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "analysis"
RULES = ROOT / "workflow" / "rules"
ARCH = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
MODULES = (ROOT / "docs" / "modules.md").read_text(encoding="utf-8")
PAGE_LINES = 90


def _packages() -> list[str]:
    return sorted(p.parent.name for p in PKG.glob("*/__init__.py"))


def _sections(text: str) -> list[tuple[str, str]]:
    """``(heading, body)`` of each ``## `` section."""
    parts = re.split(r"^## (.*)$", text, flags=re.M)
    return list(zip(parts[1::2], parts[2::2]))


def _section_of(package: str) -> str:
    """The text of ``docs/modules.md`` that documents ``analysis.<package>``: its own section (the heading names
    ``analysis/<package>/``), else the table row of the package section that starts with ``analysis.<package>``."""
    for heading, body in _sections(MODULES):
        if f"analysis/{package}/" in heading:
            return body
    rows = [l for l in MODULES.splitlines() if l.startswith(f"| `analysis.{package}`")]
    assert rows, f"docs/modules.md has no section or row for analysis.{package}"
    return "\n".join(rows)


def _names_module(text: str, package: str | None, stem: str, sub: str | None = None) -> bool:
    dotted = ".".join(x for x in (package, sub, stem) if x)
    forms = [f"`{stem}.py`", f"`{dotted}`", f"`analysis.{dotted}`", f"`{stem}`", f"{stem}.py"]
    if sub:
        forms = [f"{sub}/{stem}.py", f"`{sub}.{stem}`", f"`analysis.{dotted}`"]
    return any(f in text for f in forms)


def test_architecture_is_one_page():
    n = sum(max(1, -(-len(line) // 120)) for line in ARCH.splitlines())
    assert n <= PAGE_LINES, f"docs/ARCHITECTURE.md is {n} printed lines (a page: {PAGE_LINES})"


def test_architecture_names_every_package_and_rule_file():
    missing = [f"analysis.{p}" for p in _packages() if f"analysis.{p}" not in ARCH and f"analysis/{p}" not in ARCH]
    missing += [p.name for p in sorted(RULES.glob("*.smk")) if p.name not in ARCH]
    assert not missing, f"docs/ARCHITECTURE.md does not name {missing}"


def test_modules_reference_names_every_module_in_its_package_section():
    missing = []
    top = _sections(MODULES)[0][1]  # "Package analysis": the top-level modules
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG)
        if path.stem == "__init__" or "templates" in rel.parts:
            continue
        if len(rel.parts) == 1:
            ok = f"`analysis.{path.stem}`" in top
        elif len(rel.parts) == 2:
            ok = _names_module(_section_of(rel.parts[0]), rel.parts[0], path.stem)
        else:
            ok = _names_module(_section_of(rel.parts[0]), rel.parts[0], path.stem, sub=rel.parts[1])
        if not ok:
            missing.append(str(rel))
    missing += [p.name for p in sorted(RULES.glob("*.smk")) if f"`{p.name}`" not in MODULES]
    assert not missing, f"docs/modules.md does not name {missing} in their package's section"


def test_docs_name_no_module_or_rule_file_that_does_not_exist():
    """Every ``analysis.<a>.<b>`` dotted name and every ``*.smk`` the two documents mention exists."""
    stale = []
    for doc, text in (("ARCHITECTURE.md", ARCH), ("modules.md", MODULES)):
        for name in set(re.findall(r"`(analysis(?:\.[a-z_]+)+)", text)):
            parts = name.split(".")[1:]
            # a dotted name may continue into a function or class: some prefix of it must be a module or package
            found = any(
                (PKG.joinpath(*parts[:k]).with_suffix(".py")).is_file()
                or (PKG.joinpath(*parts[:k]) / "__init__.py").is_file()
                for k in range(1, len(parts) + 1)
            )
            if not found:
                stale.append(f"{doc}: {name}")
        for smk in set(re.findall(r"`([a-z_]+\.smk)`", text)):
            if not (RULES / smk).is_file():
                stale.append(f"{doc}: {smk}")
    assert not stale, stale
