"""numpydoc on every public function of ``analysis/`` (issue 12, item 7).

A public function is a module-level ``def`` or a method of a module-level class whose name (and whose class's
name) does not start with ``_``; dunder methods and ``@property`` getters (documented by their class) are not
counted. Each one has a docstring; if it takes parameters (besides ``self``/``cls``) the docstring has a numpydoc
``Parameters`` section that names every one of them (``x, y : float`` names both; ``*args``/``**kwargs`` are
named with or without their stars); if its body returns a value, a ``Returns`` (or, for a generator, ``Yields``)
section. Units and array shapes cannot be checked by a program: they are the reviewer's part.

Run ``python tests/test_docstrings.py [folder-or-file ...]`` to list what is missing under a part of the package.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "analysis"
SECTION = re.compile(r"^(?P<name>[A-Z][a-z]+(?: [A-Z][a-z]+)?)\n-{3,}\s*$", re.M)
ENTRY = re.compile(r"^(?P<names>\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::|$)")


def sections(doc: str) -> dict[str, str]:
    """numpydoc sections of a (dedented) docstring: ``{title: body}``."""
    marks = list(SECTION.finditer(doc))
    return {
        m["name"]: doc[m.end() : (marks[i + 1].start() if i + 1 < len(marks) else len(doc))]
        for i, m in enumerate(marks)
    }


def documented_names(body: str) -> set[str]:
    """Parameter names a ``Parameters`` section documents (entries start in the section's first column)."""
    names = set()
    for line in body.splitlines():
        if line and not line[0].isspace():
            m = ENTRY.match(line)
            if m:
                names |= {n.strip().lstrip("*") for n in m["names"].split(",")}
    return names


def _returns_value(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> tuple[bool, bool]:
    """(returns a value, is a generator), from the function's own body (nested functions and classes excluded)."""
    value = gen = False
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        if isinstance(node, ast.Return) and node.value is not None:
            if not (isinstance(node.value, ast.Constant) and node.value.value is None):
                value = True
        if isinstance(node, (ast.Yield, ast.YieldFrom)):
            gen = True
        stack.extend(ast.iter_child_nodes(node))
    return value, gen


def _public_functions(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            yield node.name, node
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for m in node.body:
                if not isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) or m.name.startswith("_"):
                    continue
                decorators = {d.id if isinstance(d, ast.Name) else getattr(d, "attr", "") for d in m.decorator_list}
                if decorators & {"property", "setter", "cached_property"}:
                    continue
                yield f"{node.name}.{m.name}", m


def problems(source: str, name: str = "<string>") -> list[str]:
    """``file:line: function: what is missing`` for each public function of ``source``."""
    out = []
    for qualname, fn in _public_functions(ast.parse(source)):
        where = f"{name}:{fn.lineno}: {qualname}"
        doc = ast.get_docstring(fn)
        if not doc:
            out.append(f"{where}: no docstring")
            continue
        sec = sections(doc)
        a = fn.args
        params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
        params += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
        if params:
            if "Parameters" not in sec:
                out.append(f"{where}: no 'Parameters' section (parameters: {', '.join(params)})")
            else:
                missing = [p for p in params if p not in documented_names(sec["Parameters"])]
                if missing:
                    out.append(f"{where}: 'Parameters' does not name {', '.join(missing)}")
        value, gen = _returns_value(fn)
        if gen and "Yields" not in sec and "Returns" not in sec:
            out.append(f"{where}: a generator without a 'Yields' section")
        elif value and not gen and "Returns" not in sec:
            out.append(f"{where}: returns a value but has no 'Returns' section")
    return out


def scan(paths) -> list[str]:
    found = []
    for base in paths:
        base = Path(base).resolve()
        files = [base] if base.is_file() else sorted(base.rglob("*.py"))
        for path in files:
            found += problems(path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)))
    return found


def test_every_public_function_has_numpydoc_sections():
    found = scan([PKG])
    assert not found, f"{len(found)} public functions without numpydoc sections:\n" + "\n".join(found)


def test_the_check_reads_numpydoc_as_numpydoc():
    """The scan itself, on cases with a known answer (a missing name, a generator, ``x, y : float``, stars)."""
    src = '''
def good(x, y, *args, **kw):
    """One line.

    Parameters
    ----------
    x, y : float
        Two numbers [m].
    *args, **kw
        Passed on.

    Returns
    -------
    float
    """
    return x + y


def no_name(a, b):
    """Summary.

    Parameters
    ----------
    a : int
    """
    return None


def gen(n):
    """Summary.

    Parameters
    ----------
    n : int
    """
    yield n


def _private(q):
    return q


class Thing:
    def method(self):
        return 1

    @property
    def size(self):
        return 2
'''
    found = problems(src)
    assert found == [
        "<string>:19: no_name: 'Parameters' does not name b",
        "<string>:29: gen: a generator without a 'Yields' section",
        "<string>:44: Thing.method: no docstring",
    ], found


if __name__ == "__main__":
    result = scan(sys.argv[1:] or [PKG])
    print("\n".join(result) or "nothing missing")
    print(f"{len(result)} problems", file=sys.stderr)
