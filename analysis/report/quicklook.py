"""Quick-look figures of the run reports as SVG, drawn without matplotlib (issue 11).

A batch job writes one page per run (657 in the thesis campaign), so each page's figures must cost milliseconds,
not the ~0.5 s of a matplotlib draw. A figure here is a column of panels sharing one x axis: the axes, grid,
ticks (the 1-2-5 rule of :func:`nice_ticks`, as matplotlib's ``MaxNLocator``), labels, legends and title are SVG
lines and text; the dense traces of a long record are a palette PNG rasterised with numpy (:func:`column_spans`:
the vertical extent of the polyline within each pixel column, one span per column, filled by :func:`raster`) and
placed as an ``<image>`` at one image pixel per screen pixel; sparse curves (a PSD) are SVG paths rounded to
0.1 px. Colours are matplotlib's default cycle (``tab10``), so the pages keep the colours of the other figures.

Geometry (pixels): every figure is :data:`FIG_WIDTH` wide with fixed margins; the plotting area of a panel is
:data:`PLOT_WIDTH` columns wide (one envelope bin per column, :func:`analysis.processing.run_report.envelope`).
"""

from __future__ import annotations

import base64
import html
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "TAB10",
    "PLOT_WIDTH",
    "Curve",
    "Panel",
    "nice_ticks",
    "tick_labels",
    "axis_limits",
    "column_spans",
    "span_rows",
    "raster",
    "palette_png",
    "raster_panel",
    "svg_figure",
]

#: matplotlib's default colour cycle (``tab10``, ``rcParams["axes.prop_cycle"]``): line n of a panel has colour
#: ``TAB10[n % 10]``
TAB10 = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)
#: figure width and margins, px (96 dpi: 9 in wide, 0.9 in on the left for tick labels and the y label)
FIG_WIDTH, LEFT, RIGHT, TOP, BOTTOM, GAP = 864, 86, 14, 28, 46, 22
#: pixel columns of a panel's plotting area
PLOT_WIDTH = FIG_WIDTH - LEFT - RIGHT
#: font sizes (px) of tick labels and axis labels, of the title and of legends
FONT, TITLE_FONT, LEGEND_FONT = 12, 12, 10
#: length of a tick mark outside the frame, px
TICK = 4
_FONT_FAMILY = "DejaVu Sans, Verdana, Arial, sans-serif"


@dataclass
class Curve:
    """A sparse curve of a panel, drawn as an SVG path (data coordinates; NaN breaks the line).

    Attributes
    ----------
    x, y : (n,) arrays
        Abscissae (increasing) and ordinates, in the units of the figure's axes.
    colour : str
        SVG colour.
    dashed : bool
        Dashed line (e.g. the negative frequencies of a PSD).
    """

    x: np.ndarray
    y: np.ndarray
    colour: str
    dashed: bool = False


@dataclass
class Panel:
    """One panel of a quick-look figure.

    Attributes
    ----------
    ylim : (float, float)
        The y axis (bottom, top), data units.
    ylabel : str
        Label of the y axis.
    image : (height, PLOT_WIDTH) uint8 array, optional
        Palette indices of the rasterised traces (:func:`raster`; 0 transparent, ``k`` colour ``TAB10[k - 1]``).
    curves : list of Curve
        Vector curves drawn over the image.
    legend : list of (str, str, bool)
        Entries (label, colour, dashed), in one row.
    legend_right : bool
        Legend in the upper right corner (else upper left).
    """

    ylim: tuple[float, float]
    ylabel: str
    image: np.ndarray | None = None
    curves: list = field(default_factory=list)
    legend: list = field(default_factory=list)
    legend_right: bool = False


def nice_ticks(lo: float, hi: float, max_intervals: int) -> np.ndarray:
    """Tick values of an axis by the 1-2-5 rule: multiples of the smallest step ``{1, 2, 5} × 10^k`` that cuts
    ``lo..hi`` into at most ``max_intervals`` intervals, or of the next smaller step while fewer than two ticks
    fall on the axis (matplotlib's ``MaxNLocator(max_intervals, steps=[1, 2, 5, 10])``, ticks outside the axis
    left out).

    Parameters
    ----------
    lo, hi : float
        The axis range, data units (``lo < hi``; otherwise no ticks).
    max_intervals : int
        Largest number of intervals between the ticks (>= 1).

    Returns
    -------
    (n_ticks,) array
        Increasing tick values in ``lo..hi`` (exact multiples of the step, as ``index × step``).
    """
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        return np.empty(0)
    raw = (hi - lo) / max(int(max_intervals), 1)
    ladder = np.array([1.0, 2.0, 5.0, 10.0]) * 10.0 ** np.floor(np.log10(raw))
    ladder = np.r_[ladder[:3] / 10, ladder]  # a smaller step when the first one leaves under two ticks
    i = int(np.argmax(ladder >= raw * (1 - 1e-10)))
    while True:
        step = ladder[i]
        tol = 1e-10 * (hi - lo) / step
        ticks = np.arange(np.ceil(lo / step - tol), np.floor(hi / step + tol) + 1) * step
        if ticks.size >= 2 or i == 0:
            return ticks
        i -= 1


def tick_labels(ticks: np.ndarray) -> list[str]:
    """Labels of tick values with the decimals their step needs (``0.000, 0.005, 0.010``), minus as ``−``.

    Parameters
    ----------
    ticks : (n,) array
        Equally spaced tick values (:func:`nice_ticks`).

    Returns
    -------
    list of str
        One label per tick; values of 10⁶ and above or a step under 10⁻⁵ in ``%.3g`` notation.
    """
    ticks = np.asarray(ticks, float)
    if ticks.size == 0:
        return []
    step = np.diff(ticks).min() if ticks.size > 1 else abs(ticks[0]) or 1.0
    decimals = max(0, int(np.ceil(-np.log10(step) - 1e-9)))
    if decimals > 5 or np.abs(ticks).max() >= 1e6:
        labels = [f"{v:.3g}" for v in ticks]
    else:
        labels = [f"{v:.{decimals}f}" for v in ticks]
    return [s.replace("-", "−") if s.strip("-0.") else s.lstrip("-") for s in labels]


def axis_limits(lo: float, hi: float) -> tuple[float, float]:
    """Axis limits of data from ``lo`` to ``hi`` with matplotlib's default 5 % margins.

    Parameters
    ----------
    lo, hi : float
        Smallest and largest datum (NaN or infinite: no data).

    Returns
    -------
    (float, float)
        ``lo``, ``hi`` widened by 5 % of ``hi - lo``; a constant widened by 5 % of its size (0.05 when it is 0);
        ``(0, 1)`` without data (as matplotlib).
    """
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return 0.0, 1.0
    if hi == lo:
        d = 0.05 * abs(lo) or 0.05
        lo, hi = lo - d, hi + d
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def column_spans(x: np.ndarray, y: np.ndarray, xlim: tuple[float, float], width: int) -> tuple[np.ndarray, np.ndarray]:
    """The vertical extent of polylines within each pixel column: what a one-pixel line through the points covers.

    Column ``c`` is ``x`` in ``[x0 + c d, x0 + (c + 1) d)``, ``d = (x1 - x0) / width``. Its span is the minimum and
    maximum of the points in it and of the lines' values at its two edges (linear interpolation between the
    neighbouring points), so that consecutive columns join; a line through a NaN is not drawn (a gap).

    Parameters
    ----------
    x : (n,) array
        Abscissae, increasing (points outside ``xlim`` fall in the first or last column).
    y : (n,) or (n, m) array
        Ordinates of one or ``m`` polylines (NaN allowed).
    xlim : (float, float)
        The x axis (left, right), in the units of ``x``.
    width : int
        Pixel columns.

    Returns
    -------
    lo, hi : (width,) or (width, m) arrays
        Per column, the lowest and highest value the line covers (NaN: the column is empty).
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    y2 = y.reshape(y.shape[0], -1)
    lo = np.full((width, y2.shape[1]), np.nan)
    hi = lo.copy()
    if x.size:
        cx = (x - xlim[0]) * (width / (xlim[1] - xlim[0]))
        cols, starts = np.unique(np.clip(np.floor(cx), 0, width - 1).astype(int), return_index=True)
        with np.errstate(invalid="ignore"):
            lo[cols] = np.fmin.reduceat(y2, starts, axis=0)
            hi[cols] = np.fmax.reduceat(y2, starts, axis=0)
        edges = np.arange(1, width, dtype=float)
        inside = (edges >= cx[0]) & (edges <= cx[-1])
        e = np.full((width - 1, y2.shape[1]), np.nan)
        for j in range(y2.shape[1]):  # one interpolation per polyline
            e[inside, j] = np.interp(edges[inside], cx, y2[:, j])
        for out, pick in ((lo, np.fmin), (hi, np.fmax)):
            out[1:] = pick(out[1:], e)
            out[:-1] = pick(out[:-1], e)
    return (lo, hi) if y.ndim > 1 else (lo[:, 0], hi[:, 0])


def span_rows(lo: np.ndarray, hi: np.ndarray, ylim: tuple[float, float], height: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel rows (0 at the top) that the spans ``lo..hi`` of :func:`column_spans` cover in a panel.

    Parameters
    ----------
    lo, hi : arrays, same shape
        Lowest and highest value per column (NaN: nothing).
    ylim : (float, float)
        The y axis (bottom, top), data units.
    height : int
        Pixel rows of the panel.

    Returns
    -------
    top, bottom : int arrays, shape of ``lo``
        First and last row covered, clipped to ``0..height - 1`` (``top > bottom``: nothing to draw; a span
        entirely above or below the panel is nothing).
    """
    scale = height / (ylim[1] - ylim[0])
    with np.errstate(invalid="ignore"):
        r_top = np.floor((ylim[1] - hi) * scale)
        r_bottom = np.floor((ylim[1] - lo) * scale)
    empty = ~(np.isfinite(r_top) & np.isfinite(r_bottom)) | (r_bottom < 0) | (r_top > height - 1)
    top = np.where(empty, height, np.clip(np.nan_to_num(r_top), 0, height - 1)).astype(int)
    bottom = np.where(empty, -1, np.clip(np.nan_to_num(r_bottom), 0, height - 1)).astype(int)
    return top, bottom


def raster(top: np.ndarray, bottom: np.ndarray, colours: np.ndarray, height: int) -> np.ndarray:
    """Fill each trace's column spans with its colour, later traces over earlier ones.

    Parameters
    ----------
    top, bottom : (width, m) int arrays
        First and last row per column and trace (:func:`span_rows`).
    colours : (m,) int array
        Palette index of each trace (1..255; 0 is the transparent background).
    height : int
        Pixel rows.

    Returns
    -------
    (height, width) uint8 array
        Palette indices: the colour of the last trace covering each pixel, 0 where none does.
    """
    width = top.shape[0]
    image = np.zeros((height, width), np.uint8)
    flat = image.reshape(-1)
    columns = np.arange(width)
    for j, colour in enumerate(np.asarray(colours)):  # one pass per trace (painter's order)
        length = np.maximum(bottom[:, j] - top[:, j] + 1, 0)
        first = np.cumsum(length) - length  # where each column's rows start in the list of pixels
        # pixel i of the list (column c, row top_c + i - first_c) is flat[(top_c - first_c) width + c + i width]
        start = (top[:, j] - first) * width + columns
        flat[np.repeat(start, length) + np.arange(0, int(length.sum()) * width, width)] = colour
    return image


def palette_png(image: np.ndarray, palette) -> bytes:
    """A palette PNG (colour type 3; 4 bits a pixel for up to 15 colours, else 8) of an index image, index 0
    transparent.

    Parameters
    ----------
    image : (height, width) uint8 array
        Palette indices (0..``len(palette)``).
    palette : sequence of str
        ``#rrggbb`` colours of indices 1, 2, ... (index 0 is a transparent white).

    Returns
    -------
    bytes
        The PNG file (zlib level 4, no row filter: fast, and small for a few lines on a blank ground).
    """

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    image = np.asarray(image, np.uint8)
    h, w = image.shape
    depth = 4 if len(palette) < 16 else 8
    if depth == 4:  # two pixels a byte, the first in the high nibble
        image = np.pad(image, ((0, 0), (0, w % 2)))
        image = (image[:, 0::2] << 4) | image[:, 1::2]
    plte = b"\xff\xff\xff" + b"".join(bytes.fromhex(c.lstrip("#")) for c in palette)
    rows = np.hstack([np.zeros((h, 1), np.uint8), image])  # filter type 0 on every row
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, 3, 0, 0, 0))
        + chunk(b"PLTE", plte)
        + chunk(b"tRNS", b"\x00")
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 4))
        + chunk(b"IEND", b"")
    )


def raster_panel(x, y, xlim, height: int, ylabel: str, legend=None) -> Panel:
    """A panel of dense traces (e.g. min/max envelopes of a long record) rasterised at one span per column, trace
    ``j`` in colour ``TAB10[j % 10]``.

    Parameters
    ----------
    x : (n,) array
        Abscissae, increasing, in the units of ``xlim``.
    y : (n, m) array
        ``m`` traces (NaN allowed); the y axis spans their extremes with 5 % margins (:func:`axis_limits`).
    xlim : (float, float)
        The figure's x axis.
    height : int
        Pixel rows of the panel.
    ylabel : str
        Label of the y axis.
    legend : list of str, optional
        One label per trace, shown in the upper left corner.

    Returns
    -------
    Panel
        With its ``image`` and, with ``legend``, the legend entries.
    """
    y = np.asarray(y, float).reshape(len(x), -1)
    colours = np.arange(y.shape[1]) % len(TAB10)  # trace j in colour j of the cycle, as matplotlib
    with np.errstate(invalid="ignore"):
        ylim = axis_limits(np.nanmin(y, initial=np.inf), np.nanmax(y, initial=-np.inf))
    top, bottom = span_rows(*column_spans(x, y, xlim, PLOT_WIDTH), ylim, height)
    entries = [(label, TAB10[c], False) for label, c in zip(legend or [], colours)]
    return Panel(ylim=ylim, ylabel=ylabel, image=raster(top, bottom, colours + 1, height), legend=entries)


def _text(x: float, y: float, s: str, size: int = FONT, anchor: str = "middle", extra: str = "") -> str:
    """An SVG text element (``s`` escaped), vertically centred on ``y``."""
    return (
        f'<text x="{x:.1f}" y="{y:.1f}" font-size="{size}" text-anchor="{anchor}" dy=".35em"{extra}>'
        f"{html.escape(s)}</text>"
    )


def _path(curve: Curve, xlim, ylim, box) -> str:
    """The SVG path of a curve in the panel ``box`` (x, y, w, h px): points outside ``xlim`` dropped but for
    the neighbours of the inside ones, NaN as a break, coordinates to 0.1 px."""
    x, y = np.asarray(curve.x, float), np.asarray(curve.y, float)
    near = (x >= xlim[0]) & (x <= xlim[1])
    near[:-1] |= near[1:]
    near[1:] |= near[:-1].copy()
    px = box[0] + (x[near] - xlim[0]) * (box[2] / (xlim[1] - xlim[0]))
    py = box[1] + (ylim[1] - y[near]) * (box[3] / (ylim[1] - ylim[0]))
    ok = np.isfinite(px) & np.isfinite(py)
    runs = np.flatnonzero(np.diff(np.r_[0, ok.astype(np.int8), 0]))
    pts = np.column_stack([px, py])
    d = "".join(
        "M" + ("%.1f,%.1f " * (b - a) % tuple(pts[a:b].ravel())).rstrip() for a, b in zip(runs[::2], runs[1::2])
    )
    dash = ' stroke-dasharray="5,3"' if curve.dashed else ""
    return f'<path d="{d}" fill="none" stroke="{curve.colour}" stroke-width="1.2"{dash}/>'


def _legend(panel: Panel, box) -> str:
    """The panel's legend entries in one row, in a white box in its upper left (or right) corner."""
    widths = [28 + 0.62 * LEGEND_FONT * len(label) + 12 for label, _, _ in panel.legend]
    w, h = sum(widths) + 4, LEGEND_FONT + 10
    x0 = box[0] + box[2] - w - 5 if panel.legend_right else box[0] + 5
    y0 = box[1] + 5
    out = [
        f'<rect x="{x0:.1f}" y="{y0:.1f}" width="{w:.1f}" height="{h}" fill="#fff" fill-opacity=".8" stroke="#ccc"/>'
    ]
    x, ym = x0 + 6, y0 + h / 2
    for (label, colour, dashed), dw in zip(panel.legend, widths):
        dash = ' stroke-dasharray="5,3"' if dashed else ""
        out.append(f'<path d="M{x:.1f},{ym:.1f}h20" stroke="{colour}" stroke-width="1.5"{dash}/>')
        out.append(_text(x + 25, ym, label, LEGEND_FONT, "start"))
        x += dw
    return "".join(out)


def _panel_svg(panel: Panel, box, xlim, xticks, show_xlabels: bool, clip: str) -> str:
    """One panel: grid, image, curves (clipped to the frame, clip path id ``clip``), frame, ticks, tick labels,
    y label and legend."""
    bx, by, bw, bh = box
    yticks = nice_ticks(*panel.ylim, max(3, bh // 28))
    tx = bx + (xticks - xlim[0]) * (bw / (xlim[1] - xlim[0]))
    ty = by + (panel.ylim[1] - yticks) * (bh / (panel.ylim[1] - panel.ylim[0]))
    grid = "".join(f"M{x:.1f},{by}v{bh}" for x in tx) + "".join(f"M{bx},{y:.1f}h{bw}" for y in ty)
    out = [f'<path d="{grid}" stroke="#b0b0b0" stroke-opacity=".3" stroke-width="1"/>']
    if panel.image is not None:
        uri = base64.b64encode(palette_png(panel.image, TAB10)).decode("ascii")
        out.append(f'<image x="{bx}" y="{by}" width="{bw}" height="{bh}" href="data:image/png;base64,{uri}"/>')
    if panel.curves:
        out.append(f'<clipPath id="{clip}"><rect x="{bx}" y="{by}" width="{bw}" height="{bh}"/></clipPath>')
        out.append(f'<g clip-path="url(#{clip})">')
        out += [_path(c, xlim, panel.ylim, box) for c in panel.curves]
        out.append("</g>")
    out.append(f'<rect x="{bx}" y="{by}" width="{bw}" height="{bh}" fill="none" stroke="#000" stroke-width=".8"/>')
    marks = "".join(f"M{x:.1f},{by + bh}v{TICK}" for x in tx) + "".join(f"M{bx},{y:.1f}h-{TICK}" for y in ty)
    out.append(f'<path d="{marks}" stroke="#000" stroke-width=".8"/>')
    out += [_text(bx - TICK - 3, y, s, anchor="end") for y, s in zip(ty, tick_labels(yticks))]
    if show_xlabels:
        out += [_text(x, by + bh + TICK + 10, s) for x, s in zip(tx, tick_labels(xticks))]
    out.append(_text(18, by + bh / 2, panel.ylabel, extra=f' transform="rotate(-90 18 {by + bh / 2:.1f})"'))
    if panel.legend:
        out.append(_legend(panel, box))
    return "".join(out)


def svg_figure(panels: list, xlim: tuple[float, float], xlabel: str, title: str, panel_height: int) -> str:
    """A column of panels sharing the x axis, as a standalone SVG document (white background, fixed margins).

    Parameters
    ----------
    panels : list of Panel
        Top to bottom.
    xlim : (float, float)
        The shared x axis (left, right), data units.
    xlabel : str
        Label of the x axis (under the last panel, which alone has tick labels).
    title : str
        Above the first panel ("" for none).
    panel_height : int
        Pixel rows of each panel's plotting area (the height of its ``image``).

    Returns
    -------
    str
        ``<svg xmlns=...>...</svg>``, :data:`FIG_WIDTH` px wide (a page embeds it as an ``<img>``,
        :func:`analysis.report.render.svg_data_uri`).
    """
    n = len(panels)
    height = TOP + n * panel_height + (n - 1) * GAP + BOTTOM
    xticks = nice_ticks(*xlim, max(3, PLOT_WIDTH // 80))
    body = [f'<rect width="{FIG_WIDTH}" height="{height}" fill="#fff"/>']
    for i, p in enumerate(panels):
        box = (LEFT, TOP + i * (panel_height + GAP), PLOT_WIDTH, panel_height)
        body.append(_panel_svg(p, box, xlim, xticks, i == n - 1, f"clip{i}"))
    if title:
        body.append(_text(LEFT + PLOT_WIDTH / 2, TOP / 2, title, TITLE_FONT))
    body.append(_text(LEFT + PLOT_WIDTH / 2, height - 12, xlabel))
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{FIG_WIDTH}" height="{height}" '
        f'viewBox="0 0 {FIG_WIDTH} {height}" font-family="{_FONT_FAMILY}">' + "".join(body) + "</svg>"
    )
