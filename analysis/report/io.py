"""Atomic writing of report products (figures, tables, JSON).

Every output is written to a temporary file in the destination folder and renamed into place, so an
interrupted rule never leaves a half-written product that looks complete.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Iterator

import numpy as np


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds.

    The temporary name keeps the final suffix so that writers that dispatch on the extension
    (matplotlib, pandas, h5py) behave as for the real file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def save_figure(fig, path: str | os.PathLike, *, also_svg: bool = True, dpi: int = 120) -> list[Path]:
    """Save a matplotlib figure atomically as PNG (and SVG beside it). Returns the written paths."""
    import matplotlib.pyplot as plt

    path = Path(path)
    written = []
    targets = [path]
    if also_svg and path.suffix.lower() == ".png":
        targets.append(path.with_suffix(".svg"))
    for target in targets:
        with atomic_path(target) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=target.suffix.lstrip("."))
        written.append(target)
    plt.close(fig)
    return written


def write_table(df, path: str | os.PathLike, *, markdown: bool = True, floatfmt: str = ".4g") -> list[Path]:
    """Write a pandas DataFrame atomically as CSV (and Markdown beside it)."""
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
    """Render a DataFrame as a GitHub-flavoured Markdown table (no optional dependency)."""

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
    """Write JSON atomically (numpy scalars and arrays are converted)."""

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
