"""Code shape (issue 12): no function in ``analysis/`` is over 100 lines or takes more than 10 parameters without
a note in the code saying why.

Convention: such a function carries a comment ``# shape: <why>`` either on the comment lines directly above its
``def`` (or above its first decorator) or in its body (not inside a nested function). Lines count from the
``def`` line to the function's last line, its docstring left out (documentation is not length: numpydoc sections
must not push a function over the bar, nor the formatter's one-argument-per-line calls be confused with it); parameters are positional-only, positional, keyword-only, ``*args`` and
``**kwargs``, without ``self`` and ``cls``.

Every function of every module is read with :mod:`ast` (methods and nested functions included) and the notes with
:mod:`tokenize` (real comments, not text in a string).
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "analysis"
MAX_LINES = 100
MAX_PARAMETERS = 10
NOTE = re.compile(r"#\s*shape:\s*\S")


def _n_parameters(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    return sum(n not in ("self", "cls") for n in names) + (a.vararg is not None) + (a.kwarg is not None)


def _docstring_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of the function's docstring (0 without one): documentation does not count towards the length."""
    first = fn.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        return first.end_lineno - first.lineno + 1
    return 0


def offenders(source: str, name: str = "<string>") -> list[str]:
    """``file: function: <why>`` for each function over the limits without a ``# shape:`` note."""
    tree = ast.parse(source)
    lines = source.splitlines()
    notes = {
        tok.start[0]
        for tok in tokenize.generate_tokens(io.StringIO(source).readline)
        if tok.type == tokenize.COMMENT and NOTE.match(tok.string)
    }
    functions = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]

    def first_line(fn):
        return min([fn.lineno] + [d.lineno for d in fn.decorator_list])

    def owner(line):
        """The innermost function whose lines hold ``line`` (None: module level)."""
        inside = [f for f in functions if first_line(f) <= line <= f.end_lineno]
        return min(inside, key=lambda f: f.end_lineno - first_line(f), default=None)

    out = []
    for fn in functions:
        n_lines = fn.end_lineno - fn.lineno + 1 - _docstring_lines(fn)
        n_par = _n_parameters(fn)
        why = [f"{n_lines} lines"] if n_lines > MAX_LINES else []
        why += [f"{n_par} parameters"] if n_par > MAX_PARAMETERS else []
        if not why:
            continue
        noted = any(owner(line) is fn for line in notes)
        k = first_line(fn) - 1  # 1-based line above the def / decorator
        while not noted and k >= 1 and lines[k - 1].strip().startswith("#"):
            noted = k in notes
            k -= 1
        if not noted:
            out.append(
                f"{name}: {fn.name}: {', '.join(why)} (limits {MAX_LINES} lines, {MAX_PARAMETERS} parameters) "
                "and no '# shape: <why>' note"
            )
    return out


def test_no_unexplained_long_or_wide_function():
    found = []
    for path in sorted(PKG.rglob("*.py")):
        found += offenders(path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)))
    assert not found, "split these functions or say why in a '# shape:' comment:\n" + "\n".join(found)


def test_the_scan_itself():
    """Limits, both note places, nested functions and notes inside strings."""
    long_body = "".join(f"    x{i} = {i}\n" for i in range(MAX_LINES))
    wide = "def wide(self, a, b, c, d, e, f, g, h, i, j, *k, **kw):\n    pass\n"
    assert offenders(f"def ok():\n{long_body[: -len('    x99 = 99') - 1]}") == []
    assert offenders(f"def long():\n{long_body}") == [
        "<string>: long: 101 lines (limits 100 lines, 10 parameters) and no '# shape: <why>' note"
    ]
    assert len(offenders(wide)) == 1 and "12 parameters" in offenders(wide)[0]
    assert offenders("def fine(self, a, b, c, d, e, f, g, h, i, j):\n    pass\n") == []
    assert offenders("# shape: the file's fields\n" + wide) == []
    assert offenders("# shape: the file's fields\n# more words\n@staticmethod\n" + wide) == []
    assert offenders(wide.replace("pass", "# shape: one per dataset\n    pass")) == []
    assert len(offenders("# shape: x\n\n" + wide)) == 1  # not directly above
    assert len(offenders(wide.replace("pass", "'''# shape: in a string'''"))) == 1
    nested = "def outer():\n    " + wide.replace("\n    pass", "\n        # shape: inner's\n        pass")
    assert offenders(nested) == []
    outer_note_only = "def outer():\n    # shape: outer's\n    x = 1\n    " + wide.replace(
        "\n    pass", "\n        pass"
    )
    assert len(offenders(outer_note_only)) == 1
