"""Atomic writing of report products (figures, tables, JSON).

Every output is written to a temporary file in the destination folder and renamed into place, so an
interrupted rule never leaves a half-written product that looks complete.

What :func:`atomic_path` guarantees:

* the final name appears only complete (``os.replace`` of a temporary file in the same folder);
* the product gets the usual permissions, ``0o666 & ~umask`` (the temporary file is created with
  ``os.open(..., 0o666)``, so the kernel applies the umask; ``mkstemp`` would leave ``0o600``);
* an exception or a normal exit removes the temporary file; a writer *killed* mid-write (SIGKILL, SIGTERM,
  power loss) cannot clean up, and leaves ``.<name>.<host>.<pid>.<token><suffix>``: the next atomic write of
  the same target removes every such file of this host whose writer process no longer exists (and any such
  file older than :data:`STALE_AFTER_S`, whatever its host). A temporary file never has the product's name.

:func:`save_figure` writes reproducible SVG: a fixed ``svg.hashsalt`` (element ids) and no date metadata, so
the same figure rebuilt gives the same bytes (PNG from Agg carries no timestamp).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import socket
import sys
import time
from pathlib import Path
from typing import Iterator

import numpy as np

#: a temporary file of a dead writer older than this (s) is removed whatever host wrote it
STALE_AFTER_S = 24 * 3600.0
#: element ids of the SVG figures (matplotlib ``svg.hashsalt``): fixed, so a rebuild changes no byte
SVG_HASHSALT = "stallscope"


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:40] or "host"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists (another user's) or cannot tell: keep its file
    return True


def _remove_stale(path: Path) -> list[Path]:
    """Remove leftovers of killed writers of ``path`` (``.<name>.<host>.<pid>.<token><suffix>``); returns them.

    The folder's names are listed as strings and only those starting with ``.<name>.`` are matched: a folder of a
    campaign's interim files holds hundreds, and each run writes several of them."""
    prefix = f".{path.name}."
    try:
        names = [name for name in os.listdir(path.parent) if name.startswith(prefix)]
    except OSError:
        return []
    if not names:
        return []
    pat = re.compile(
        r"^\."
        + re.escape(path.name)
        + r"\.(?P<host>[A-Za-z0-9-]+)\.(?P<pid>\d+)\.[0-9a-f]+"
        + re.escape(path.suffix)
        + "$"
    )
    removed, host, now = [], _host(), time.time()
    with contextlib.suppress(OSError):
        for cand in (path.parent / name for name in names):
            m = pat.match(cand.name)
            if not m:
                continue
            pid = int(m["pid"])
            try:
                old = now - cand.lstat().st_mtime > STALE_AFTER_S
            except OSError:
                continue
            mine = m["host"] == host
            if (mine and pid != os.getpid() and not _alive(pid)) or old:
                with contextlib.suppress(OSError):
                    cand.unlink()
                    removed.append(cand)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds.

    The temporary name keeps the final suffix so that writers that dispatch on the extension
    (matplotlib, pandas, h5py) behave as for the real file. The file exists (empty) when the block starts,
    with mode ``0o666 & ~umask``; leftovers of killed writers of the same target are removed first (module
    docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The final file; its folder is created if missing.

    Yields
    ------
    Path
        The temporary file ``<folder>/.<name>.<host>.<pid>.<token><suffix>`` to write; renamed onto ``path`` when
        the block exits normally, removed when it raises.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale(path)
    while True:
        tmp_path = path.parent / f".{path.name}.{_host()}.{os.getpid()}.{secrets.token_hex(4)}{path.suffix}"
        try:
            fd = os.open(tmp_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # the umask applies
        except FileExistsError:
            continue
        os.close(fd)
        break
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


@contextlib.contextmanager
def _without_predraw(fig) -> Iterator[None]:
    """Skip the draw that ``savefig(bbox_inches="tight")`` makes before measuring the tight bounding box.

    matplotlib's ``FigureCanvasBase.print_figure`` draws the figure once (drawing disabled) so that a layout
    engine can place the axes, then measures ``Figure.get_tightbbox`` and draws again for the file. Without a
    layout engine that runs at draw time (none, or the placeholder that ``Figure.tight_layout()`` leaves) the
    first draw changes nothing the measurement does not recompute itself (ticks, label and title positions,
    aspect), so it is skipped: the file's bytes are unchanged and a PNG + SVG figure costs 2 draws, not 4
    (tests/report/test_B2_save_figure_bytes.py compares with plain ``savefig``). A figure with a working layout
    engine (``"tight"``, ``"constrained"``) is saved as matplotlib does it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure about to be saved by one ``savefig`` call.

    Yields
    ------
    None
        Inside the block the first ``fig.draw`` call (the pre-draw) returns at once.
    """
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    engine = fig.get_layout_engine()
    if not (engine is None or isinstance(engine, PlaceHolderLayoutEngine)):
        yield
        return
    calls = []

    def draw(renderer):
        calls.append(renderer)
        if len(calls) > 1:  # the draw that writes the file
            type(fig).draw(fig, renderer)

    fig.draw = draw
    try:
        yield
    finally:
        del fig.draw


def save_figure(fig, path: str | os.PathLike, *, also_svg: bool = True, dpi: int = 120) -> list[Path]:
    """Save a matplotlib figure atomically as PNG (and SVG beside it). Returns the written paths.

    The SVG is reproducible (fixed ``svg.hashsalt``, no ``Date`` metadata): the same figure gives the same bytes.
    ``fig`` is a :class:`matplotlib.figure.Figure` (:mod:`analysis.report.plots`); it renders through the Agg
    canvas whatever backend is configured, and pyplot is never imported here (a figure that a caller made with
    pyplot is released from pyplot's registry after saving).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        The file; its suffix chooses the format (``.png``, ``.svg``, ``.pdf``).
    also_svg : bool
        For a ``.png`` path, write ``<path>.svg`` beside it too.
    dpi : int
        Resolution of the raster output (dots per inch).

    Returns
    -------
    list of Path
        The files written: ``path``, then the SVG if one was written.
    """
    import matplotlib

    path = Path(path)
    written = []
    targets = [path]
    if also_svg and path.suffix.lower() == ".png":
        targets.append(path.with_suffix(".svg"))
    for target in targets:
        fmt = target.suffix.lstrip(".").lower()
        meta = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(fmt)  # no wall-clock date in the file
        with (
            atomic_path(target) as tmp,
            matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}),
            _without_predraw(fig),
        ):
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=fmt, metadata=meta)
        written.append(target)
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:  # only if someone imported it: a pyplot figure must be closed, an OO one is a no-op
        pyplot.close(fig)
    return written


def write_table(df, path: str | os.PathLike, *, markdown: bool = True, floatfmt: str = ".4g") -> list[Path]:
    """Write a pandas DataFrame atomically as CSV (and Markdown beside it).

    Parameters
    ----------
    df : pandas.DataFrame
        The table; written without its index, floats in full precision in the CSV.
    path : str or os.PathLike
        The CSV file (``tables/<name>.csv``).
    markdown : bool
        Also write ``<path>.md`` (:func:`dataframe_to_markdown`).
    floatfmt : str
        Format specification of the floats in the Markdown table (``format(x, floatfmt)``).

    Returns
    -------
    list of Path
        The files written: the CSV, then the Markdown file if one was written.
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
    written = [path]
    if markdown:
        md = path.with_suffix(".md")
        with atomic_path(md) as tmp:
            tmp.write_text(dataframe_to_markdown(df, floatfmt=floatfmt) + "\n")
        written.append(md)
    return written


def dataframe_to_markdown(df, floatfmt: str = ".4g") -> str:
    """Render a DataFrame as a GitHub-flavoured Markdown table (no optional dependency).

    Parameters
    ----------
    df : pandas.DataFrame
        The table (its index is not shown).
    floatfmt : str
        Format specification of float cells (``format(x, floatfmt)``); NaN is an empty cell.

    Returns
    -------
    str
        The header row, the ``|---|`` rule and one row per line, without a final newline.
    """

    def fmt(value):
        if isinstance(value, (float, np.floating)):
            return "" if np.isnan(value) else format(float(value), floatfmt)
        return str(value)

    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(fmt(v) for v in row) + " |")
    return "\n".join(lines)


def write_json(obj, path: str | os.PathLike) -> Path:
    """Write JSON atomically (numpy scalars and arrays are converted).

    Parameters
    ----------
    obj : object
        JSON-serialisable data; numpy arrays become lists, numpy scalars Python numbers and complex numbers
        ``[real, imag]``.
    path : str or os.PathLike
        The file; written with an indent of 2 and a final newline.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TypeError
        A value that is none of these and not serialisable by :mod:`json`.
    """

    def default(o):
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        if isinstance(o, complex):
            return [o.real, o.imag]
        raise TypeError(f"not JSON serialisable: {type(o).__name__}")

    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, default=default) + "\n")
    return path
