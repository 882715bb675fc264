"""The package's import graph (issue 9): measurement never imports the simulator, the simulator never imports
measurement or system identification, the neutral rig-data package imports neither, and only validation code
reads the simulator's ground truth.

Every ``import`` statement of every module is read with :mod:`ast` (function-local imports included), so the
rule holds for code paths that a test run may not reach.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "analysis"

# (package whose modules are checked, forbidden import prefixes)
RULES = [
    ("analysis.processing", ("analysis.rig",)),
    ("analysis.sysid", ("analysis.rig",)),
    ("analysis.rig", ("analysis.processing", "analysis.sysid")),
    ("analysis.rigdata", ("analysis.rig", "analysis.processing", "analysis.sysid", "analysis.model")),
    ("analysis.model", ("analysis.rig", "analysis.rigdata", "analysis.processing", "analysis.sysid")),
    ("analysis.control", ("analysis.rig", "analysis.processing", "analysis.sysid")),
]
# the simulator's ground truth: written by the simulator, read only by the ground-truth report
TRUTH = "analysis.rigdata.truth"
TRUTH_READERS = {"analysis.rig.simulator", "analysis.processing.recovery", "analysis.sysid.validation"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported module) for every import statement; ``from a import b`` yields ``a.b`` and ``a``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return found


def _matches(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


MODULES = sorted(PKG.rglob("*.py"))


def test_the_rules_see_the_package():
    names = {_module_name(p) for p in MODULES}
    for pkg, _ in RULES:
        assert any(_matches(n, pkg) for n in names), f"no module of {pkg}: the rule would check nothing"


@pytest.mark.parametrize("pkg,forbidden", RULES, ids=[r[0] for r in RULES])
def test_package_imports_respect_the_layers(pkg, forbidden):
    bad = []
    for path in MODULES:
        mod = _module_name(path)
        if not _matches(mod, pkg):
            continue
        for line, name in _imports(path):
            if any(_matches(name, f) for f in forbidden):
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    assert not bad, "import rule broken:\n" + "\n".join(bad)


def test_only_validation_code_reads_the_truth():
    bad = []
    for path in MODULES:
        mod = _module_name(path)
        if mod in TRUTH_READERS or mod == TRUTH:
            continue
        for line, name in _imports(path):
            if _matches(name, TRUTH):
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    assert not bad, "only " + ", ".join(sorted(TRUTH_READERS)) + " may read the ground truth:\n" + "\n".join(bad)


def test_the_checker_catches_a_function_local_import(tmp_path):
    """The checker itself: an import inside a function body is found (an independent, known case)."""
    src = tmp_path / "m.py"
    src.write_text("def f():\n    from analysis.rig.simulator import Simulator\n    return Simulator\n")
    assert (2, "analysis.rig.simulator") in _imports(src)


# figures (issue 12): object-oriented matplotlib only, through the shared helpers
PLOTS = "analysis.report.plots"
#: modules that draw figures; each builds them with analysis.report.plots
FIGURE_MODULES = {
    "analysis.rig.figures",
    "analysis.processing.figures",
    "analysis.processing.recovery",
    "analysis.processing.run_report",
    "analysis.sysid.figures",
    "analysis.control.products",
    "analysis.model.figures",
}


def _backend_switches(path: Path) -> list[int]:
    """Lines that call ``matplotlib.use(...)`` (or ``mpl.use`` / a bare ``use`` imported from matplotlib)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    aliases = {"matplotlib"}
    bare = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            aliases |= {a.asname for a in node.names if a.name == "matplotlib" and a.asname}
        elif isinstance(node, ast.ImportFrom) and node.module == "matplotlib":
            bare |= {a.asname or a.name for a in node.names if a.name == "use"}
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if (
                isinstance(f, ast.Attribute)
                and f.attr == "use"
                and isinstance(f.value, ast.Name)
                and f.value.id in aliases
            ) or (isinstance(f, ast.Name) and f.id in bare):
                lines.append(node.lineno)
    return lines


def test_figures_are_object_oriented_matplotlib():
    """No module of analysis imports pyplot or switches the backend; every figure module uses analysis.report.plots."""
    bad = []
    names = {_module_name(p): p for p in MODULES}
    for mod, path in names.items():
        for line, name in _imports(path):
            if _matches(name, "matplotlib.pyplot") or _matches(name, "pylab") or name == "matplotlib.pylab":
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {name} (use {PLOTS})")
        bad += [f"{path.relative_to(ROOT)}:{line} switches the matplotlib backend" for line in _backend_switches(path)]
    for mod in sorted(FIGURE_MODULES):
        assert mod in names, f"figure module {mod} not found: update FIGURE_MODULES"
        if not any(_matches(name, PLOTS) for _, name in _imports(names[mod])):
            bad.append(f"{names[mod].relative_to(ROOT)} draws figures without {PLOTS}")
    assert not bad, "figure rule broken:\n" + "\n".join(bad)


def test_the_figure_checker_catches_pyplot_and_a_backend_switch(tmp_path):
    """The checker itself, on known cases: a function-local pyplot import and three spellings of ``use``."""
    src = tmp_path / "m.py"
    src.write_text(
        "import matplotlib as mpl\nfrom matplotlib import use\n\ndef f():\n    import matplotlib.pyplot as plt\n"
        "    import matplotlib\n    matplotlib.use('Agg')\n    mpl.use('Agg')\n    use('Agg')\n    return plt\n"
    )
    assert (5, "matplotlib.pyplot") in _imports(src)
    assert _backend_switches(src) == [7, 8, 9]
