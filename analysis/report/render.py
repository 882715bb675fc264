"""HTML pages of the report from the Jinja2 templates in ``analysis/report/templates/``.

Every page (campaign index, run reports, recovery page) extends ``base.html`` and carries the one stylesheet
``style.css`` inline, and its figures as ``data:`` URIs (PNG, or SVG for the run reports' quick looks,
:mod:`analysis.report.quicklook`): a page opens on its own (e-mailed, copied) with every
figure; only links to *other* files (run reports, CSV/SVG files, logs) need the reports folder beside it.
"""

from __future__ import annotations

import base64
import csv
import io
import math
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = [
    "environment",
    "precompile",
    "render_page",
    "png_data_uri",
    "svg_data_uri",
    "figure_data_uri",
    "read_table",
    "fmt",
    "relative_link",
]

TEMPLATES = Path(__file__).parent / "templates"

#: the numbering every page, flag and figure uses (the thesis counts from "the first hot-wire ... at 0°", §2.4.1);
#: stated once, in the legend of the run reports (and docs/raw-formats.md)
NUMBERING = (
    "Numbering: hot-wires from 1 (probe ids HW01–HW16) and AGV vanes from 1, in the order of the rig description "
    "(hot-wire 1 at 0°, as in the thesis, §2.4.1), in every flag, table and figure; harmonics n and mode numbers "
    "from 0 (n = 0 the mean flow)."
)


@lru_cache(maxsize=1)
def environment():
    """The Jinja2 environment (autoescaping on; filters ``fmt`` and ``fmt_db``).

    Returns
    -------
    jinja2.Environment
        Loading ``templates/``, undefined names an error, filters ``fmt``, ``fmt_db``, ``fmt_signed`` and the
        global ``numbering`` (:data:`NUMBERING`); built once (cached).
    """
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        autoescape=jinja2.select_autoescape(["html"]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["fmt"] = fmt
    env.filters["fmt_db"] = fmt_db
    env.filters["fmt_signed"] = lambda v, digits=4: fmt(v, digits, signed=True)
    env.globals["numbering"] = NUMBERING
    return env


def precompile(*templates: str) -> None:
    """Compile templates now (and the templates they extend or import), into :func:`environment`'s cache.

    A page's module calls it at import: the warm job server (:mod:`analysis.jobserver`) imports every module once,
    so the jobs forked from it render at once instead of compiling the template first (40-110 ms a template).

    Parameters
    ----------
    *templates : str
        Template names in ``templates/`` (``"run_report.html"``, ...).
    """
    env = environment()
    for name in templates:
        env.get_template(name)


def stylesheet() -> str:
    """The one stylesheet of every page (``templates/style.css``).

    Returns
    -------
    str
        The CSS text, inlined in each page.
    """
    return (TEMPLATES / "style.css").read_text()


def render_page(template: str, out_path: str | os.PathLike, **context) -> Path:
    """Render ``template`` with ``context`` (plus ``css``) and write it atomically to ``out_path``.

    Parameters
    ----------
    template : str
        Template name in ``templates/`` (``"index.html"``, ``"run_report.html"``, ``"recovery.html"``).
    out_path : str or os.PathLike
        The page written.
    **context
        The template's variables (every name it uses must be given: undefined names are an error).

    Returns
    -------
    Path
        ``out_path``.
    """
    from analysis.report.io import atomic_path

    page = environment().get_template(template).render(css=stylesheet(), **context)
    out_path = Path(out_path)
    with atomic_path(out_path) as tmp:
        tmp.write_text(page)
    return out_path


def png_data_uri(source: str | os.PathLike | bytes) -> str:
    """A PNG file (path) or PNG bytes as a ``data:image/png;base64,...`` URI.

    Parameters
    ----------
    source : str, os.PathLike or bytes
        The PNG file, or its bytes.

    Returns
    -------
    str
        The data URI (base64, ASCII).
    """
    data = source if isinstance(source, (bytes, bytearray)) else Path(source).read_bytes()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def svg_data_uri(svg: str) -> str:
    """An SVG document as a ``data:image/svg+xml;base64,...`` URI (an ``<img>`` of a page: drawn, scaled and
    checked as the PNG figures are; the SVG's own ``data:`` images load inside it).

    Parameters
    ----------
    svg : str
        The document (``<svg xmlns="http://www.w3.org/2000/svg" ...>``).

    Returns
    -------
    str
        The data URI (base64 of the UTF-8 text, ASCII).
    """
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode("ascii")


def figure_data_uri(fig, dpi: int = 96) -> str:
    """A matplotlib figure (:mod:`analysis.report.plots`, no pyplot) as a PNG data URI.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (saved with a tight bounding box).
    dpi : int
        Resolution of the PNG (dots per inch).

    Returns
    -------
    str
        ``data:image/png;base64,...`` (:func:`png_data_uri`).
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return png_data_uri(buf.getvalue())


def fmt(value, digits: int = 4, signed: bool = False) -> str:
    """A value for a table cell: floats to ``digits`` significant digits, NaN/None as an em dash, numpy scalars plain
    (also inside a list, tuple or array, shown as ``[a, b, ...]``).

    Parameters
    ----------
    value : object
        ``None``, a bool, an int, a float, a string, a list/tuple/array of these, or anything with a ``str``.
    digits : int
        Significant digits of a float.
    signed : bool
        Show the sign of numbers (``+0.5``).

    Returns
    -------
    str
        ``—`` for None, NaN and the string ``"nan"``; ``yes``/``no`` for booleans; ``∞``/``−∞``; an empty string
        stays empty; other values as ``str``.
    """
    if value is None:
        return "—"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return f"{int(value):+d}" if signed else str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "—"
        if math.isinf(v):
            return "∞" if v > 0 else "−∞"
        return format(v, f"+.{digits}g" if signed else f".{digits}g")
    if isinstance(value, str) and value.strip().lower() in ("nan", ""):
        return "—" if value.strip() else ""
    if isinstance(value, (list, tuple, np.ndarray)):  # str() of a list shows its numpy scalars as np.int64(4)
        return "[" + ", ".join(fmt(v, digits, signed) for v in np.asarray(value, dtype=object).ravel()) + "]"
    return str(value)


def fmt_db(magnitude: float, reference: float | None = None, rel_zero: float = 1e-12) -> str:
    """Magnitude in dB; exact zero (or below ``rel_zero`` × ``reference``, i.e. zero to rounding) as ``0 (exact)``.

    Parameters
    ----------
    magnitude : float or complex
        An amplitude (its modulus is used); dB = ``20 log10 |magnitude|``.
    reference : float, optional
        The scale of the quantity (e.g. the largest entry of the table), for the zero-to-rounding test.
    rel_zero : float
        Relative threshold (dimensionless) under which ``|magnitude|`` counts as zero.

    Returns
    -------
    str
        ``"0 (exact)"`` or the dB value to one decimal.
    """
    m = (
        abs(complex(magnitude))
        if not isinstance(magnitude, (float, int, np.floating, np.integer))
        else abs(float(magnitude))
    )
    ref = abs(float(reference)) if reference is not None else 0.0
    if m == 0.0 or (ref > 0 and m < rel_zero * ref):
        return "0 (exact)"
    return f"{20 * math.log10(m):.1f}"


def read_table(path: str | os.PathLike, max_rows: int | None = None) -> dict:
    """A CSV or Markdown (pipe) table as ``{"columns", "rows", "n_rows", "truncated"}`` with cells formatted.

    CSV is read with the standard library (cells that parse as numbers are formatted with :func:`fmt`); a
    Markdown table is read from its first ``|``-delimited block. ``max_rows`` keeps the first rows only.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` file (first row the header) or any other suffix read as Markdown.
    max_rows : int, optional
        Rows kept (the first ones); all without it.

    Returns
    -------
    dict
        ``columns`` (list of str), ``rows`` (list of lists of formatted cell strings; integers kept as written,
        other numbers through :func:`fmt`, Markdown bold removed), ``n_rows`` (rows in the file), ``truncated``
        (bool: rows were left out).

    Raises
    ------
    ValueError
        The file holds no table (naming the file).
    """
    path = Path(path)
    text = path.read_text()
    if path.suffix.lower() == ".csv":
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            raise ValueError(f"{path}: empty table")
        columns, body = rows[0], rows[1:]
    else:
        lines = [ln.strip() for ln in text.splitlines() if ln.strip().startswith("|")]
        if len(lines) < 2:
            raise ValueError(f"{path}: no Markdown table (no '|' lines)")

        def cells(ln):
            return [c.strip() for c in ln.strip().strip("|").split("|")]

        columns = cells(lines[0])
        body = [cells(ln) for ln in lines[1:] if not set(ln.replace("|", "").strip()) <= set("-: ")]
    n = len(body)
    if max_rows is not None:
        body = body[:max_rows]
    return {"columns": columns, "rows": [[_cell(c) for c in r] for r in body], "n_rows": n, "truncated": n > len(body)}


def _cell(text: str) -> str:
    t = text.strip()
    try:
        v = float(t)
    except ValueError:
        return t.replace("**", "")
    if t.lstrip("+-").isdigit():
        return t
    return fmt(v)


def relative_link(target: str | os.PathLike, page: str | os.PathLike) -> str:
    """Link from the page ``page`` to the file ``target`` (both paths), POSIX separators.

    Parameters
    ----------
    target : str or os.PathLike
        The file linked to.
    page : str or os.PathLike
        The page the link is written into.

    Returns
    -------
    str
        ``target`` relative to the folder of ``page`` (both resolved), e.g. ``runs/R001/report.html``.
    """
    return Path(os.path.relpath(Path(target).resolve(), Path(page).resolve().parent)).as_posix()
