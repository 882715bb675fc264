"""Shared plot helpers of every figure module (object-oriented matplotlib only).

A figure is a :class:`matplotlib.figure.Figure` created here (:func:`new_figure`, :func:`figure`), drawn on by the
stage's ``figures.py`` and saved once by :func:`save_figure` (:func:`analysis.report.io.save_figure`: atomic PNG +
reproducible SVG). No module imports :mod:`matplotlib.pyplot` or switches the backend: a ``Figure`` has no GUI
manager, and saving renders through the Agg canvas whatever backend is configured (``tests/test_import_rules.py``
checks the rule). Pixels are those of ``pyplot.subplots`` with the same arguments. The first figure made installs
one process-wide cache of parsed math text and of text metrics in place of matplotlib's per-renderer ones
(:func:`share_text_caches`): a job's figures parse and measure each label once, not once per figure and file. It also
installs one cache of the glyph layouts of strings (:func:`share_glyph_layouts`) and makes new ticks without
deep-copying markers (:func:`share_tick_markers`); the bytes are matplotlib's own.

Thesis conventions of the axes: magnitudes in dB (``20 log10 |g|`` of a transfer function, ``10 log10`` of a power
density), phases in degrees on a fixed ``-190..190`` range, angles around the annulus in degrees from 0 to 360,
positive with the rotor.
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING

import numpy as np

from analysis.report.io import save_figure

if TYPE_CHECKING:  # matplotlib is imported when a figure is made: db_power / db_magnitude need numpy only
    from matplotlib.figure import Figure

__all__ = [
    "figure",
    "new_figure",
    "db_power",
    "db_magnitude",
    "finish_axes",
    "phase_axis",
    "degrees_axis",
    "shade_sector",
    "axes_note",
    "panel_title",
    "placeholder_figure",
    "freeze_ticks",
    "memoise_passes",
    "finished",
    "tight_layout",
    "save_figure",
    "share_text_caches",
    "text_cache_stats",
    "unshare_text_caches",
    "share_tick_markers",
    "unshare_tick_markers",
    "share_glyph_layouts",
    "unshare_glyph_layouts",
]

#: grid of every line plot (alpha of the grid lines)
GRID_ALPHA = 0.3


# ------------------------------------------------------------------------------------------ the shared text caches
#: entries kept by the shared math-text cache (parsed ``$...$`` strings; a raster entry holds its glyph image, a
#: few kB at 120 dpi): the least recently used is dropped first
MATHTEXT_CACHE_SIZE = 512
#: entries kept by the shared text-metric cache (three floats each), as matplotlib's per-renderer cache (4096)
METRICS_CACHE_SIZE = 8192
#: the rcParams that parsing math text and measuring text read when they run, not through their arguments: the
#: hinting of raster glyphs, the kerning, the font fallback, the generic families' font lists and the math fonts
_TEXT_RC = (
    "text.hinting",
    "text.kerning_factor",
    "font.enable_last_resort",
    "font.serif",
    "font.sans-serif",
    "font.cursive",
    "font.fantasy",
    "font.monospace",
    "mathtext.default",
    "mathtext.fallback",
    "mathtext.cal",
    "mathtext.rm",
    "mathtext.tt",
    "mathtext.it",
    "mathtext.bf",
    "mathtext.sf",
    "mathtext.bfit",
)


class _LRU:
    """A dict of at most ``size`` entries, the least recently used dropped first, counting its hits and misses."""

    def __init__(self, size: int):
        self.size, self.data, self.hits, self.misses = int(size), {}, 0, 0

    def get(self, key, compute):
        """The value of ``key``, ``compute()`` when absent (then kept)."""
        data = self.data
        try:
            value = data.pop(key)
            self.hits += 1
        except KeyError:
            value = compute()
            self.misses += 1
            if len(data) >= self.size:
                del data[next(iter(data))]
        data[key] = value
        return value


#: what :func:`share_text_caches` installed: the caches, matplotlib's originals, the renderer types shared
_SHARED: dict = {}
#: the values of :data:`_TEXT_RC` seen (lists copied); a key holds the index of the current one
_RC_SEEN: list = []


def _text_rc_generation() -> int:
    """The index in :data:`_RC_SEEN` of the current values of :data:`_TEXT_RC` (appended when new)."""
    from matplotlib import rcParams

    now = [rcParams._get(name) for name in _TEXT_RC]
    if _RC_SEEN and _RC_SEEN[-1] == now:
        return len(_RC_SEEN) - 1
    for k, seen in enumerate(_RC_SEEN):
        if seen == now:
            return k
    _RC_SEEN.append([list(v) if isinstance(v, list) else v for v in now])
    return len(_RC_SEEN) - 1


def _font_key(prop) -> tuple | None:
    """A ``FontProperties`` as a key: its state (what its hash is made of), compared by value, not by hash."""
    return None if prop is None else tuple(vars(prop).items())


def _parse_key(output_type: str, s: str, dpi, prop, antialiased, load_glyph_flags) -> tuple:
    """The key of a math-text parse (:func:`_shared_parse`): matplotlib's key without the parser, with the text
    rcParams (:func:`_text_rc_generation`)."""
    return (output_type, s, dpi, _font_key(prop), antialiased, load_glyph_flags, _text_rc_generation())


def _shared_parse(parser, s, dpi, prop, antialiased, load_glyph_flags):
    """``MathTextParser._parse_cached`` through the process-wide cache (:func:`share_text_caches`)."""
    key = _parse_key(parser._output_type, s, dpi, prop, antialiased, load_glyph_flags)
    return _SHARED["mathtext"].get(key, lambda: _SHARED["parse"](parser, s, dpi, prop, antialiased, load_glyph_flags))


def _metrics_renderer(renderer) -> tuple | None:
    """What text metrics measured by ``renderer`` depend on of it: its kind and resolution; None for one not shared.

    An Agg renderer measures at its ``dpi`` (``font.set_size(size, dpi)``, math text parsed at ``dpi``); an SVG
    renderer (inside the ``MixedModeRenderer`` of ``savefig``) measures through its ``TextToPath`` at 72 dpi
    whatever the figure's, in points (``points_to_pixels`` is ``image_dpi / 72``, kept in the key all the same).
    The ``MixedModeRenderer`` drawing a rasterised artist (its Agg renderer in place of the SVG one), and every other
    kind of renderer, are left to matplotlib's own per-renderer cache.
    """
    kind = type(renderer)
    if kind is _SHARED["agg"]:
        return (kind, renderer.dpi)
    if kind is _SHARED["mixed"]:
        vector = renderer._renderer
        if vector is renderer._vector_renderer and type(vector) is _SHARED["svg"]:
            return (kind, type(vector), vector.image_dpi)
    return None


def _shared_text_metrics(renderer, text, fontprop, ismath, dpi):
    """``matplotlib.text._get_text_metrics_with_cache`` through the process-wide cache (:func:`share_text_caches`)."""
    kind = _metrics_renderer(renderer) if ismath != "TeX" else None
    if kind is None:
        return _SHARED["metrics_function"](renderer, text, fontprop, ismath, dpi)
    key = (kind, text, _font_key(fontprop), ismath, dpi, _text_rc_generation())
    return _SHARED["metrics"].get(key, lambda: renderer.get_text_width_height_descent(text, fontprop.copy(), ismath))


def share_text_caches() -> None:
    """Share matplotlib's math-text parse cache and text-metric cache between every renderer of the process.

    matplotlib caches both per renderer: the parse of a ``$...$`` string by ``functools.lru_cache(50)`` on the
    method ``MathTextParser._parse_cached`` (the parser instance is part of the key, and every Agg renderer — one per
    figure and dpi — and every SVG ``TextToPath`` has its own parser), the width, height and descent of a string
    by an ``lru_cache`` per renderer instance (``matplotlib.text._get_text_metrics_function``). Each figure of a
    job thus parses each math label again (~13 ms with pyparsing) and measures each string again. Here both are
    looked up in one process-wide cache (:class:`_LRU`, at most :data:`MATHTEXT_CACHE_SIZE` and
    :data:`METRICS_CACHE_SIZE` entries), installed once, when the first figure is made (:func:`figure`).

    Why the keys are complete:

    * math text: matplotlib's own key without the parser — output type (``"vector"`` / ``"raster"``, the only state
      of a parser the parse reads; the pyparsing grammar is a class attribute shared already), string, dpi, font
      (a copy, compared by its state), antialiasing and the glyph-loading flags (the hinting of a raster parse);
    * metrics: the renderer's kind and resolution (:func:`_metrics_renderer`: all that Agg's and SVG's
      ``get_text_width_height_descent`` read of the renderer), string, font, math or not, the figure's dpi
      (matplotlib's own key without the renderer instance); TeX strings are left to matplotlib;
    * both: the rcParams read at call time, not through the arguments (:data:`_TEXT_RC`; matplotlib's own caches
      ignore them, a renderer's entries outliving a change), as the index of their current values.

    The cached values are immutable (tuples of floats) or, for a parse, the ``VectorParse`` / ``RasterParse`` that
    matplotlib's own cache already hands to every caller of the same key, read and never changed. No key or value
    refers to a renderer, so a renderer garbage-collected leaves no entry that a later one (even at the same
    address) could get wrongly: an entry depends on what its key holds and nothing else. A rasterised artist in an
    SVG, the one case measured by a ``MixedModeRenderer`` drawing through Agg, is left to matplotlib (the package
    draws none). The figures are byte-identical with and without the shared caches
    (``tests/report/test_T5_text_caches.py``).
    """
    if _SHARED:
        return
    import matplotlib.text as mtext
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.backends.backend_mixed import MixedModeRenderer
    from matplotlib.backends.backend_svg import RendererSVG
    from matplotlib.mathtext import MathTextParser

    _SHARED.update(
        mathtext=_LRU(MATHTEXT_CACHE_SIZE),
        metrics=_LRU(METRICS_CACHE_SIZE),
        parse_cached=MathTextParser._parse_cached,
        parse=MathTextParser._parse_cached.__wrapped__,
        metrics_function=mtext._get_text_metrics_with_cache,
        agg=RendererAgg,
        mixed=MixedModeRenderer,
        svg=RendererSVG,
    )
    MathTextParser._parse_cached = _shared_parse
    mtext._get_text_metrics_with_cache = _shared_text_metrics


def unshare_text_caches() -> None:
    """Put matplotlib's own per-renderer caches back (:func:`share_text_caches` undone; its caches dropped)."""
    if not _SHARED:
        return
    import matplotlib.text as mtext
    from matplotlib.mathtext import MathTextParser

    MathTextParser._parse_cached = _SHARED["parse_cached"]
    mtext._get_text_metrics_with_cache = _SHARED["metrics_function"]
    _SHARED.clear()


def text_cache_stats() -> dict:
    """Hits, misses and entries of the shared text caches (:func:`share_text_caches`); empty when not installed.

    Returns
    -------
    dict
        ``{"mathtext": {"hits": int, "misses": int, "entries": int}, "metrics": {...}}``.
    """
    return {
        name: {"hits": c.hits, "misses": c.misses, "entries": len(c.data)}
        for name in ("mathtext", "metrics")
        if (c := _SHARED.get(name)) is not None
    }


# ------------------------------------------------------------------------------------------ the new ticks' markers
#: the line properties ``Line2D.update_from`` copies besides the artist's own (``Artist.update_from``), the marker
#: and the draw style: matplotlib 3.11's list
_LINE_PROPS = (
    "_linestyle",
    "_linewidth",
    "_color",
    "_gapcolor",
    "_markersize",
    "_markerfacecolor",
    "_markerfacecoloralt",
    "_markeredgecolor",
    "_markeredgewidth",
    "_unscaled_dash_pattern",
    "_dash_pattern",
    "_dashcapstyle",
    "_dashjoinstyle",
    "_solidcapstyle",
    "_solidjoinstyle",
)
#: the matplotlib release whose code :func:`share_glyph_layouts` (``draw_text``, ``get_glyphs_with_font``) and
#: :func:`share_tick_markers` (``Axis._copy_tick_props``) copy: with another release matplotlib's own methods stay (a
#: copy of other code could draw differently)
COPIED_MATPLOTLIB = (3, 11)


def _is_matplotlib(release: tuple[int, int]) -> bool:
    """Whether the installed matplotlib is ``release`` (major, minor)."""
    import matplotlib

    return tuple(int(p) for p in matplotlib.__version__.split(".")[:2]) == release


#: what :func:`share_tick_markers` replaced: matplotlib's ``Axis._copy_tick_props``
_TICK_COPY: dict = {}


def _copy_line(dest, src) -> None:
    """``dest.update_from(src)`` of two lines (``Line2D.update_from``), the marker copied shallowly.

    matplotlib's ``Line2D.update_from`` gives ``dest`` a ``MarkerStyle(src's marker)``, which deep-copies the
    marker's state: its paths, transforms and the bound method that built them (and through it the marker once
    more). Here the new ``MarkerStyle`` holds the same state objects as ``src``'s, as attributes of its own: a
    line's marker is never changed in place (``Line2D.set_marker`` makes a new one; the polar ticks assign a new
    ``_transform`` to their marker, not change the one it holds; ``MarkerStyle.get_transform`` hands out frozen
    copies), so the two lines draw the same and neither sees a later change of the other.
    """
    from matplotlib.artist import Artist

    Artist.update_from(dest, src)
    state = vars(dest)
    for name in _LINE_PROPS:
        state[name] = getattr(src, name)
    dest._marker = copy.copy(src._marker)
    dest._drawstyle = src._drawstyle


def _copy_tick_props(axis, src, dest) -> None:
    """matplotlib's ``Axis._copy_tick_props`` (a new tick made like the axis's first), its lines copied by
    :func:`_copy_line`."""
    if src is None or dest is None:
        return
    dest.label1.update_from(src.label1)
    dest.label2.update_from(src.label2)
    _copy_line(dest.tick1line, src.tick1line)
    _copy_line(dest.tick2line, src.tick2line)
    _copy_line(dest.gridline, src.gridline)
    dest.update_from(src)
    for name in ("_loc", "_size", "_width", "_base_pad", "_labelrotation", "_zorder", "_tickdir"):
        setattr(dest, name, getattr(src, name))


def share_tick_markers() -> None:
    """Make each new tick of an axis without deep-copying the markers of the first tick's lines.

    An axis makes a tick for each position it draws beyond those it has (``Axis.get_major_ticks``): a new
    ``Tick`` whose labels, tick lines and grid line then copy the first tick's properties
    (``Axis._copy_tick_props``). matplotlib's copy of a line deep-copies its marker (a third of the cost of a new
    tick, ~1 ms); here each line's copy holds the same marker state (:func:`_copy_line`). Installed once, when the
    first figure is made (:func:`figure`), in place of ``matplotlib.axis.Axis._copy_tick_props`` (with matplotlib
    :data:`COPIED_MATPLOTLIB` only); the figures are
    byte-identical with and without it (``tests/report/test_F6_tick_markers.py``).
    """
    if _TICK_COPY or not _is_matplotlib(COPIED_MATPLOTLIB):
        return
    from matplotlib.axis import Axis

    _TICK_COPY["copy_tick_props"] = vars(Axis)["_copy_tick_props"]
    Axis._copy_tick_props = _copy_tick_props


def unshare_tick_markers() -> None:
    """Put matplotlib's own ``Axis._copy_tick_props`` back (:func:`share_tick_markers` undone)."""
    if not _TICK_COPY:
        return
    from matplotlib.axis import Axis

    Axis._copy_tick_props = _TICK_COPY.pop("copy_tick_props")


# ------------------------------------------------------------------------------------------ the shared glyph layouts
#: entries kept by the shared glyph-layout cache (a string's glyphs and their offsets in one font at one size)
GLYPH_LAYOUT_CACHE_SIZE = 4096
#: what :func:`share_glyph_layouts` installed: the cache and matplotlib's originals
_GLYPHS: dict = {}


def _glyph_layout(font, size: float, dpi: float, s: str, flags, features, language) -> tuple:
    """``font._layout(s, ...)`` of a font just sized ``set_size(size, dpi)``, as ``(ft_object, glyph_index, x,
    y)`` per glyph, through the process-wide cache (:func:`share_glyph_layouts`)."""
    key = (font, size, dpi, s, flags, features, language)
    return _GLYPHS["cache"].get(
        key,
        lambda: tuple(
            (item.ft_object, item.glyph_index, item.x, item.y)
            for item in font._layout(s, flags=flags, features=features, language=language)
        ),
    )


def _agg_draw_text(renderer, gc, x, y, s, prop, angle, ismath=False, mtext=None):
    """``RendererAgg.draw_text`` with the glyphs' layout from :func:`_glyph_layout`."""
    if ismath:
        return renderer.draw_mathtext(gc, x, y, s, prop, angle)
    from matplotlib.backends.backend_agg import get_hinting_flag

    font = renderer._prepare_font(prop)  # cleared and sized (size, dpi): the state its layout depends on
    size = prop.get_size_in_points()
    items = _glyph_layout(
        font,
        size,
        renderer.dpi,
        s,
        get_hinting_flag(),
        mtext.get_fontfeatures() if mtext is not None else None,
        mtext.get_language() if mtext is not None else None,
    )
    renderer._draw_text_glyphs_and_boxes(
        gc, x, y, angle, ((ft_object, size, index, 0, 1, dx, dy) for ft_object, index, dx, dy in items), []
    )


def _text_path_glyphs(
    text2path, font, s, glyph_map=None, return_new_glyphs_only=False, *, features=None, language=None
):
    """``TextToPath.get_glyphs_with_font`` with the glyphs' layout from :func:`_glyph_layout`; a glyph's outline is
    loaded (unhinted, as ``matplotlib._text_helpers.layout`` loads it) when the glyph map lacks it."""
    from collections import OrderedDict

    from matplotlib.ft2font import LoadFlags

    if glyph_map is None:
        glyph_map = OrderedDict()
    glyph_map_new = OrderedDict() if return_new_glyphs_only else glyph_map
    items = _glyph_layout(font, text2path.FONT_SCALE, text2path.DPI, s, LoadFlags.NO_HINTING, features, language)
    glyph_info = []
    for ft_object, index, dx, dy in items:
        glyph_repr = text2path._get_glyph_repr(ft_object, index)
        glyph_info.append((glyph_repr, dx, dy, 1.0))
        if glyph_repr not in glyph_map:
            ft_object.load_glyph(index, flags=LoadFlags.NO_HINTING)
            glyph_map_new[glyph_repr] = ft_object.get_path()
    return glyph_info, glyph_map_new, []


def share_glyph_layouts() -> None:
    """Lay out each string's glyphs once per font and size for the process, not once per drawing of it.

    Drawing a (non-math) text, Agg and the SVG backend's text-to-path first ask FreeType and libraqm for the
    glyphs of the string and their offsets (``FT2Font._layout``, ~40 us a glyph), then render or outline each
    glyph. A job's figures draw the same strings many times over (tick labels repeat on every panel and figure,
    each figure is drawn for its PNG and for its SVG). Here the layout is looked up in one process-wide cache
    (:class:`_LRU`, at most :data:`GLYPH_LAYOUT_CACHE_SIZE` entries) in place of the call, in
    ``RendererAgg.draw_text`` and ``TextToPath.get_glyphs_with_font`` (replaced by :func:`_agg_draw_text` and
    :func:`_text_path_glyphs`: matplotlib 3.11's code with the layout looked up). Installed once, when the first
    figure is made (:func:`figure`), and only with that matplotlib release (:data:`COPIED_MATPLOTLIB`).

    Why the key is complete: the layout is a function of the font object (``font_manager.get_font``'s, whose key
    holds the font files, the hinting and kerning factors; the cached entry keeps it alive, so its identity is
    never reused), the size it was set to (``set_size(size, dpi)``: Agg's ``_prepare_font`` sets the text's size at
    the renderer's dpi; ``TextToPath._get_font`` sets ``FONT_SCALE`` at ``DPI`` before every
    ``get_glyphs_with_font`` of matplotlib), the string, the load flags (the hinting) and the font features and
    language. ``set_size`` also resets the transform that rendering a rotated glyph leaves on the font (and on its
    fallback fonts), the one state of a font besides its size that changes a layout. The entries are tuples,
    never changed. A glyph's outline for the SVG is loaded when the SVG's glyph map lacks it (with the same flags),
    which is when ``get_path`` reads it. The figures are byte-identical with and without the shared layouts
    (``tests/report/test_F6_glyph_layouts.py``).
    """
    if _GLYPHS or not _is_matplotlib(COPIED_MATPLOTLIB):
        return
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.textpath import TextToPath

    _GLYPHS.update(
        cache=_LRU(GLYPH_LAYOUT_CACHE_SIZE),
        draw_text=vars(RendererAgg)["draw_text"],
        get_glyphs_with_font=vars(TextToPath)["get_glyphs_with_font"],
    )
    RendererAgg.draw_text = _agg_draw_text
    TextToPath.get_glyphs_with_font = _text_path_glyphs


def unshare_glyph_layouts() -> None:
    """Put matplotlib's own ``RendererAgg.draw_text`` and ``TextToPath.get_glyphs_with_font`` back
    (:func:`share_glyph_layouts` undone; its cache dropped)."""
    if not _GLYPHS:
        return
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.textpath import TextToPath

    RendererAgg.draw_text = _GLYPHS["draw_text"]
    TextToPath.get_glyphs_with_font = _GLYPHS["get_glyphs_with_font"]
    _GLYPHS.clear()


def figure(figsize: tuple[float, float]) -> Figure:
    """An empty figure (for layouts built by hand: grid specs, polar axes, ``add_axes``).

    Parameters
    ----------
    figsize : (float, float)
        Width and height in inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    share_text_caches()
    share_tick_markers()
    share_glyph_layouts()
    return Figure(figsize=figsize)


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **subplots_kw):
    """A figure and its grid of axes, as ``pyplot.subplots`` but without pyplot's global state.

    Parameters
    ----------
    nrows, ncols : int
        Rows and columns of axes (>= 1).
    figsize : (float, float)
        Width and height in inches.
    **subplots_kw
        Passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``sharey``, ``squeeze``,
        ``gridspec_kw``, ``subplot_kw``).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : Axes or ndarray of Axes
        One Axes for a 1 x 1 grid, else an array of shape (nrows,), (ncols,) or (nrows, ncols) as ``squeeze``
        says.
    """
    if int(nrows) < 1 or int(ncols) < 1:
        raise ValueError(f"a figure needs at least one row and one column of axes; got {nrows} x {ncols}")
    fig = figure(figsize)
    return fig, fig.subplots(int(nrows), int(ncols), **subplots_kw)


def db_power(x, floor: float = 1e-300) -> np.ndarray:
    """``10 log10 x`` of a power quantity (a PSD, a power ratio), ``x`` clipped below at ``floor``.

    Parameters
    ----------
    x : array_like, real, any shape
        Power (e.g. a density per rotor frequency).
    floor : float
        Smallest value taken (keeps zeros finite).

    Returns
    -------
    ndarray, same shape, dB
    """
    return 10 * np.log10(np.maximum(np.asarray(x, float), floor))


def db_magnitude(g, floor: float = 1e-12) -> np.ndarray:
    """``20 log10 |g|`` of an amplitude quantity (a transfer function), ``|g|`` clipped below at ``floor``.

    Parameters
    ----------
    g : array_like, complex or real, any shape
    floor : float
        Smallest magnitude taken.

    Returns
    -------
    ndarray, same shape, dB
    """
    return 20 * np.log10(np.maximum(np.abs(g), floor))


def finish_axes(
    ax,
    xlabel: str | None = None,
    ylabel: str | None = None,
    title: str | None = None,
    *,
    legend: str | None = "best",
    legend_size: float | None = 8,
    title_size: float | None = 10,
    grid: bool = True,
) -> None:
    """Labels, grid, legend and title of a line plot (call after the last artist with a label).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    xlabel, ylabel, title : str, optional
        Left unchanged when None.
    legend : str or None
        Legend location (``"best"``, ``"lower left"``, ...); None draws no legend.
    legend_size, title_size : float
        Font sizes (points); None keeps the rcParams default.
    grid : bool
        Light grid (alpha :data:`GRID_ALPHA`).
    """
    if xlabel is not None:
        ax.set_xlabel(xlabel)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if grid:
        ax.grid(alpha=GRID_ALPHA)
    if legend is not None:
        ax.legend(loc=legend, fontsize=legend_size)
    if title is not None:
        ax.set_title(title, **({} if title_size is None else {"fontsize": title_size}))


def phase_axis(ax, limit: float = 190.0, label: str | None = "phase [deg]") -> None:
    """Phase axis in degrees over ``-limit..limit`` (the principal branch with a margin).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    limit : float
        Half-range of the y axis, degrees (> 0).
    label : str or None
        y label; None leaves it unchanged.
    """
    if not limit > 0:
        raise ValueError(f"phase axis limit must be positive degrees; got {limit!r}")
    if label is not None:
        ax.set_ylabel(label)
    ax.set_ylim(-limit, limit)


def degrees_axis(ax, label: str | None = r"$\theta$ [deg]", step: float = 60) -> None:
    """x axis around the annulus: 0..360 degrees, ticks every ``step`` degrees.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    label : str or None
        x label; None leaves it unchanged.
    step : float
        Tick spacing, degrees.
    """
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, step))
    if label is not None:
        ax.set_xlabel(label)


def shade_sector(ax, start_deg: float, extent_deg: float, *, color: str = "0.9", label: str | None = None) -> None:
    """Shade a sector of the annulus, ``extent_deg`` from ``start_deg`` (degrees, wrapping past 360), behind the data.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        x axis in degrees around the annulus (0..360).
    start_deg : float
        Start of the sector (taken modulo 360).
    extent_deg : float
        Width of the sector (> 0); a sector past 360 is drawn as two spans.
    color : str
        Fill colour.
    label : str, optional
        Legend entry (on the first span only).
    """
    if not extent_deg > 0:
        raise ValueError(f"sector extent must be positive degrees; got {extent_deg!r}")
    lo = start_deg % 360.0
    hi = lo + extent_deg
    spans = [(lo, min(hi, 360.0))] + ([(0.0, hi - 360.0)] if hi > 360.0 else [])
    for k, (a, b) in enumerate(spans):
        ax.axvspan(a, b, color=color, zorder=0, label=label if k == 0 else None)


def axes_note(ax, text: str, x: float = 0.01, y: float = 0.02, *, fontsize: float = 7, color: str = "0.3", **text_kw):
    """A small grey note inside the axes at ``(x, y)`` in axes coordinates (0..1).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    text : str
    x, y : float
        Position of the text's anchor, axes fraction.
    fontsize : float
        Points.
    color : str
    **text_kw
        Passed to :meth:`matplotlib.axes.Axes.text` (``ha``, ``va``, ``bbox``, ...).

    Returns
    -------
    matplotlib.text.Text
    """
    return ax.text(x, y, text, transform=ax.transAxes, fontsize=fontsize, color=color, **text_kw)


def panel_title(ax, text: str, **title_kw):
    """A panel's title at the top of its axes (``y = 1`` in axes coordinates), placed once.

    Without a ``y``, matplotlib places a title anew on every pass of saving: it measures the axes' tick labels to
    lift the title clear of x ticks on top or of a y offset text (``1e-3``) under it. The panels of the processing
    figures have neither (ticks below, magnitudes in dB, log axes), so that placement leaves the title at ``y = 1``:
    given here, the measuring is skipped and the pixels are the same.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A panel with its x ticks below and no y offset text.
    text : str
        The title.
    **title_kw
        Passed to :meth:`matplotlib.axes.Axes.set_title` (``fontsize``, ``color``, ...).

    Returns
    -------
    matplotlib.text.Text
    """
    return ax.set_title(text, y=1.0, **title_kw)


def _in_view(axis, locs) -> np.ndarray:
    """Which tick positions ``locs`` (data units) an axis draws: those inside its view interval in the axis's scale,
    to a relative 1e-10 of its width at either end (the test of matplotlib's ``Axis._update_ticks``)."""
    lo, hi = np.sort(axis.get_transform().transform(np.asarray(axis.get_view_interval(), float)))
    x = axis.get_transform().transform(np.asarray(locs, float))
    tol = (hi - lo) * 1e-10
    return (x >= lo - tol) & (x <= hi + tol)


def _freeze(fig) -> list:
    """Freeze the ticks of ``fig`` (:func:`freeze_ticks`); returns ``(ticker, locator, formatter)`` of each ticker
    frozen, its live locator and formatter, for :func:`tight_layout` to put back."""
    from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator

    live = []
    for ax in fig.axes:
        if not (ax.get_visible() and ax.axison and ax.name == "rectilinear"):
            continue
        for axis in (ax.xaxis, ax.yaxis):
            # the minor positions as drawn: those on a major tick removed (labels are given by position)
            for ticker, tick_locs in ((axis.major, axis.get_majorticklocs), (axis.minor, axis.get_minorticklocs)):
                if isinstance(ticker.locator, NullLocator) or (
                    isinstance(ticker.locator, FixedLocator) and isinstance(ticker.formatter, FixedFormatter)
                ):
                    continue  # nothing to locate, or frozen already (shared axes share a ticker)
                locs = tick_locs()
                labels = ticker.formatter.format_ticks(locs)  # from every position, as at draw time
                offset = ticker.formatter.get_offset()
                shown = _in_view(axis, locs)
                locator = FixedLocator(np.asarray(locs)[shown])
                formatter = FixedFormatter([label for label, k in zip(labels, shown) if k])
                formatter.set_offset_string(offset)
                locator.set_axis(axis)
                formatter.set_axis(axis)
                live.append((ticker, ticker.locator, ticker.formatter))
                ticker.locator, ticker.formatter = locator, formatter
    return live


def freeze_ticks(fig: Figure) -> Figure:
    """Locate and label each axis's ticks once, for the figure's final limits and layout; returns ``fig``.

    Saving a figure as PNG and SVG measures its tight bounding box and draws it for each file, and every such pass
    asks each axis's tick locator and formatter again (several times: the spines, the labels and the title are placed
    from the tick labels) — the same positions and strings each time, since the limits and the axes' sizes no longer
    change. Here each rectilinear axis's locators and formatters (major and minor) are replaced by a
    :class:`~matplotlib.ticker.FixedLocator` of the positions they give now and a
    :class:`~matplotlib.ticker.FixedFormatter` of their strings (with the offset text, e.g. ``1e-3``), so the
    saved pixels are those of the live ticks and the passes skip the locating and formatting. Only the positions
    inside the view are kept (a locator also returns some beyond it, which matplotlib makes a tick for and never
    draws: a log axis's minor ticks are mostly such). Call it last, once the
    limits and the layout (``tight_layout``, ``subplots_adjust``) are final: ticks frozen stay where they are if the
    limits change later. Hidden axes, axes drawn without axis lines (``axis("off")``) and non-rectilinear
    projections (polar) are left alone.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The finished figure.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, its ticks fixed.
    """
    _freeze(fig)
    return fig


def tight_layout(fig: Figure, *, memoise: bool = True, **layout_kw) -> Figure:
    """``fig.tight_layout(**layout_kw)`` with each axis's ticks located once for it, then frozen for the new layout.

    The tight layout measures the axes as they are (the ticks of their current sizes) on one pass like a save's;
    the ticks are frozen for that pass (:func:`freeze_ticks`: the positions and strings the live locators and
    formatters give at these sizes), then the live ones are put back and frozen again for the resized axes, whose
    ticks may differ. The layout and the ticks are matplotlib's own; call it where ``fig.tight_layout()`` would be,
    once the limits are final.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The finished figure.
    memoise : bool
        Also memoise the ticks and the texts' layouts for the layout's pass and the saves that follow
        (:func:`memoise_passes`: the same numbers, so the same bytes); False lays out as matplotlib alone does.
    **layout_kw
        Passed to :meth:`matplotlib.figure.Figure.tight_layout` (``rect``, ``pad``, ...).

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, laid out, its ticks frozen.
    """
    live = _freeze(fig)
    if memoise:
        _memoise(fig)
    fig.tight_layout(**layout_kw)
    for ticker, locator, formatter in reversed(live):
        ticker.locator, ticker.formatter = locator, formatter
    return freeze_ticks(fig)


def _is_frozen(axis) -> bool:
    """Whether both tickers of ``axis`` are fixed (:func:`freeze_ticks`) or empty: the ticks it draws then depend on
    its view interval and scale alone, not on its size in pixels."""
    from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator

    return all(
        isinstance(t.locator, NullLocator)
        or (isinstance(t.locator, FixedLocator) and isinstance(t.formatter, FixedFormatter))
        for t in (axis.major, axis.minor)
    )


def _tick_state(axis) -> tuple:
    """What ``Axis._update_ticks`` reads of a frozen axis: its tickers, tick lists, scale, which tick groups are on
    and its view interval (data units)."""
    return (
        axis.major.locator,
        axis.major.formatter,
        axis.minor.locator,
        axis.minor.formatter,
        axis.majorTicks,
        axis.minorTicks,
        axis._scale,
        axis._tick_group_visible(axis._major_tick_kw),
        axis._tick_group_visible(axis._minor_tick_kw),
        *map(float, axis.get_view_interval()),
    )


def _memoise_ticks(axis) -> None:
    """Give ``axis`` an ``_update_ticks`` that recomputes the ticks to draw only when :func:`_tick_state` changes.

    matplotlib asks an axis for its ticks several times on every pass of a layout or a save (to draw them, to
    measure its tick labels for the axis label and the offset text, for each spine's extent): each time the
    ticks' positions and strings are set again and the ticks in view are found by transforming each position. For
    a frozen axis (:func:`_is_frozen`) the answer depends only on the state of :func:`_tick_state`, unchanged
    between passes; the ticks and their labels are then left as the last computation set them. A live axis is
    computed each time, as matplotlib does.
    """
    compute = type(axis)._update_ticks
    memo: list = []

    def update_ticks():
        if not _is_frozen(axis):
            return compute(axis)
        state = _tick_state(axis)
        if not (memo and len(memo[0]) == len(state) and all(a is b or a == b for a, b in zip(memo[0], state))):
            memo[:] = [state, compute(axis)]
        return list(memo[1])

    axis._update_ticks = update_ticks


def _layout_key(text, renderer) -> tuple | None:
    """What ``Text._get_layout`` reads of ``text`` and ``renderer`` (None for wrapped text, placed by position)."""
    if text.get_wrap():
        return None
    from matplotlib import rcParams

    base = getattr(renderer, "_renderer", renderer)  # the vector renderer inside a MixedModeRenderer (SVG)
    return (
        type(renderer),
        type(base),
        getattr(renderer, "dpi", None),
        text.get_figure(root=True).dpi,
        rcParams["text.hinting"],
        rcParams["text.hinting_factor"],
        rcParams["text.kerning_factor"],
        text.get_text(),
        tuple(text._fontproperties.__dict__.items()),
        text.get_usetex(),
        text._parse_math,
        text._linespacing,
        text._get_multialignment(),
        text.get_rotation(),
        text.get_rotation_mode(),
        text.get_horizontalalignment(),
        text.get_verticalalignment(),
    )


def _memoise_layout(text, memo: dict) -> None:
    """Give ``text`` a ``_get_layout`` that looks its layout up in ``memo`` by :func:`_layout_key`.

    A text's layout (its box and the lines' offsets from its anchor, in pixels) depends on its string, font,
    alignment and rotation and on the renderer's kind and resolution, not on where it is: matplotlib computes it
    anew (font look-up, font tables, line metrics) each time a pass measures or draws the text, several times a
    pass for a tick label. The layouts computed for the figure's texts are kept in ``memo`` (one per figure) and
    handed out again, copied.
    """
    compute = type(text)._get_layout

    def get_layout(renderer):
        key = _layout_key(text, renderer)
        if key is None:
            return compute(text, renderer)
        hit = memo.get(key)
        if hit is None:
            hit = memo[key] = compute(text, renderer)
        bbox, lines, corner = hit
        return bbox.frozen(), list(lines), corner

    text._get_layout = get_layout


def memoise_passes(fig: Figure) -> Figure:
    """Freeze the ticks of a finished figure and memoise what every pass of saving it recomputes unchanged; returns
    ``fig``.

    Saving a figure measures and draws it once per file (PNG and SVG): each pass asks every axis for its ticks and
    lays every text out several times over (the tick labels place the axis labels, the offset texts and the spines'
    extents). With the ticks frozen (:func:`freeze_ticks`) the ticks an axis draws and each text's layout at a
    given renderer and resolution are the same every time, so each axis's ticks (:func:`_memoise_ticks`) and each
    text's layout (:func:`_memoise_layout`) are computed once and handed out again: the same numbers, so the same
    bytes, for less work. Call it last, once the limits and the layout are final (as :func:`freeze_ticks`); an
    axis whose limits or tickers change afterwards is recomputed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure drawn in full, to be saved next.

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, its ticks frozen, its axes' ticks and its texts' layouts memoised.
    """
    freeze_ticks(fig)
    _memoise(fig)
    return fig


def _memoise(fig) -> None:
    """Memoise the ticks of each axis and the layout of each text of ``fig`` (:func:`memoise_passes`), its ticks
    frozen; texts made since an earlier call are memoised too."""
    from matplotlib.text import Text

    for ax in fig.axes:
        for axis in ax._axis_map.values():
            if "_update_ticks" not in vars(axis):
                _memoise_ticks(axis)
            axis._update_ticks()  # the ticks it draws exist: their labels are memoised below
    memo = fig.__dict__.setdefault("_layout_memo", {})
    for text in fig.findobj(Text):
        if "_get_layout" not in vars(text):
            _memoise_layout(text, memo)


def finished(fig: Figure) -> Figure:
    """A finished figure made cheaper to save, its pixels unchanged; returns ``fig``.

    Saving a figure as PNG and SVG passes over it 4 times (the tight bounding box and the drawing, per file), and
    each pass locates and labels every axis's ticks again and places every titled panel's title anew by measuring
    its y tick labels. Here the ticks are frozen (:func:`freeze_ticks`) and, on a panel whose x ticks and label
    are below and whose y axis has no offset text (``1e-3``), without twin or child axes, the titles are fixed at
    ``y = 1`` (axes coordinates), where matplotlib's placement leaves them for such a panel (as :func:`panel_title`
    does for a panel its caller knows to be such); then each axis's ticks and each text's layout are memoised for
    the passes of the saves (as :func:`memoise_passes`: the same numbers, so the same bytes). Call it last, once the
    limits and the layout are final. The model's and the control stage's figures end with it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The finished figure (no layout engine that runs at draw time).

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``, its ticks frozen, the titles of such panels placed, its ticks and texts' layouts memoised.
    """
    freeze_ticks(fig)
    for ax in fig.axes:
        x = ax.xaxis
        on_top = x.get_label_position() == "top" or any(
            t.label2.get_visible() for t in (*x.majorTicks[:1], *x.minorTicks[:1])
        )
        if on_top or ax.yaxis.major.formatter.get_offset() or ax.child_axes:
            continue
        if len(ax._twinned_axes.get_siblings(ax)) > 1:
            continue
        for title in (ax.title, ax._left_title, ax._right_title):
            title.set_y(1.0)
        ax._autotitlepos = False
    _memoise(fig)
    return fig


def placeholder_figure(text: str, figsize: tuple[float, float] = (6, 2)) -> Figure:
    """A figure that states why a product is missing (no axes, the text centred and wrapped).

    Parameters
    ----------
    text : str
        The reason (e.g. "no closed-loop DF noise run in this campaign").
    figsize : (float, float)
        Inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = new_figure(figsize=figsize)
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, fontsize=10)
    return fig
