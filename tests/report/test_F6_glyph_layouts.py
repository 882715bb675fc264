"""analysis.report.plots.share_glyph_layouts: the process-wide cache of glyph layouts changes no byte.

The reference is matplotlib's own ``RendererAgg.draw_text`` and ``TextToPath.get_glyphs_with_font``
(:func:`plots.unshare_glyph_layouts`): each figure is built from the same recipe and saved as PNG (two dpi) and
SVG without the cache, then with it, twice (the second time every layout is a hit left by the first figure). The
recipe draws repeated strings in several fonts, sizes and rotations (a rotated glyph leaves a transform on its
font), glyphs from a fallback font, and text drawn before and after rotated text. The layouts handed out are also
compared with ``FT2Font._layout`` called directly on a freshly sized font.
"""

from __future__ import annotations

import io
import warnings

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import RendererAgg, get_hinting_flag
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties, fontManager, get_font
from matplotlib.textpath import TextToPath

from analysis.report import plots
from analysis.report.io import SVG_HASHSALT


@pytest.fixture
def plain_first():
    """matplotlib's own layout for the reference; the state before the test put back after it."""
    was = bool(plots._GLYPHS)
    plots.unshare_glyph_layouts()
    yield
    plots.unshare_glyph_layouts()
    if was:
        plots.share_glyph_layouts()


def _texts(fig):
    """Panels of repeated tick labels, rotated labels and titles in several fonts, a fallback glyph, figure text."""
    axes = fig.subplots(2, 2)
    x = np.linspace(-3.0, 3.0, 40)
    for k, ax in enumerate(axes.flat):
        ax.plot(x, np.sin(x) * 10**k, label=f"trace {k} δφ̃{k}")
        ax.set_ylabel(f"|g{k}{k}| [dB]", rotation=(90, 45, 90, 0)[k], family=("sans-serif", "serif")[k % 2])
        ax.set_xlabel("frequency [rotor frequencies]", fontsize=7 + k)
        ax.set_title(f"δγ̃{k} → δφ̃{k} −1 AVWa", fontsize=9, family=("monospace", "sans-serif")[k % 2])
        ax.legend(fontsize=7)
        ax.text(0.1, 0.5, "rotated 30° text", rotation=30, transform=ax.transAxes)
    fig.text(0.01, 0.01, "note ℵ 日本", fontsize=8)
    fig.suptitle("Fig. 4.18 — transfer functions", fontsize=10)


def _saved(recipe) -> list[bytes]:
    """PNG (80 and 120 dpi) and SVG bytes of the figure of ``recipe`` saved by plain ``savefig`` (tight box)."""
    out = []
    for fmt, dpi in (("png", 80), ("png", 120), ("svg", 120)):
        fig = Figure(figsize=(6.4, 4.8))
        recipe(fig)
        buf = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the glyphs missing from DejaVu Sans
            fig.savefig(
                buf, format=fmt, dpi=dpi, bbox_inches="tight", metadata={"Date": None} if fmt == "svg" else None
            )
        out.append(buf.getvalue())
    return out


def test_figures_byte_identical_to_matplotlib(plain_first):
    plain = _saved(_texts)
    assert vars(RendererAgg)["draw_text"] is not plots._agg_draw_text
    plots.share_glyph_layouts()
    assert vars(RendererAgg)["draw_text"] is plots._agg_draw_text
    assert vars(TextToPath)["get_glyphs_with_font"] is plots._text_path_glyphs
    assert _saved(_texts) == plain
    hits = plots._GLYPHS["cache"].hits
    assert _saved(_texts) == plain  # every layout a hit now
    assert plots._GLYPHS["cache"].hits > hits
    plots.unshare_glyph_layouts()
    assert vars(RendererAgg)["draw_text"] is not plots._agg_draw_text
    assert _saved(_texts) == plain


def test_layout_equals_freetype(plain_first):
    plots.share_glyph_layouts()
    font = get_font(fontManager._find_fonts_by_props(FontProperties(family="DejaVu Sans", size=9)))
    flags = get_hinting_flag()
    for s in ("0.5", "AVWa Ty.", "δγ̃1 → δφ̃2", "日本 ℵ"):
        for size, dpi in ((9.0, 120.0), (12.0, 72.0)):
            font.clear()
            font.set_size(size, dpi)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                plain = [(i.ft_object, i.glyph_index, i.x, i.y) for i in font._layout(s, flags=flags)]
                cached = plots._glyph_layout(font, size, dpi, s, flags, None, None)
            assert [(f.fname, g, x, y) for f, g, x, y in cached] == [(f.fname, g, x, y) for f, g, x, y in plain]
    assert plots._glyph_layout(font, 12.0, 72.0, "0.5", flags, None, None) is not plots._glyph_layout(
        font, 9.0, 120.0, "0.5", flags, None, None
    )
