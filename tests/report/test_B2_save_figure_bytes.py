"""analysis.report.io.save_figure: the bytes of plain ``Figure.savefig(..., bbox_inches="tight")``.

The reference is matplotlib itself: each figure is built twice from the same recipe, one copy saved by
:func:`save_figure` (PNG + SVG), the other by a plain ``savefig`` per format with the same dpi, SVG hash salt and
no date. The recipes put ink outside the axes (suptitle, text in figure coordinates, a legend outside, a colour
bar, polar axes, a tight layout engine), where the tight bounding box is set by text, not by the axes.

``save_figure`` skips the pre-draw that matplotlib makes before measuring the tight box when no layout engine
runs at draw time; the byte comparison is what shows that the skip changes nothing.

Also pinned: Agg (PNG, hinted glyphs at the raster dpi) and the SVG renderer (unhinted glyph outlines at 72 dpi)
measure text differently, so the tight bounding box of a figure is NOT the same for the two formats. A tight box
computed once and reused for both would change the SVG bytes (its width/height and every coordinate): any
speed-up of ``save_figure`` must keep one tight-box computation per format.
"""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from analysis.report.io import SVG_HASHSALT, save_figure

DPI = 120


def _text_outside(fig):
    ax = fig.add_subplot()
    ax.plot(np.linspace(0.0, 1.0, 50), np.sin(np.linspace(0.0, 6.0, 50)), label="$\\delta\\psi$")
    ax.set_xlabel("time (rotor revolutions)")
    ax.set_ylabel("pressure rise coefficient $\\psi$")
    fig.suptitle("Stall inception, mode 1")
    fig.text(1.02, 0.5, "note outside the axes", rotation=90)


def _legend_outside(fig):
    ax = fig.add_subplot()
    for k in range(3):
        ax.plot(np.arange(10.0), (k + 1) * np.arange(10.0), label=f"harmonic {k + 1}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))


def _colorbar(fig):
    ax = fig.add_subplot()
    image = ax.pcolormesh(np.add.outer(np.arange(8.0), np.arange(12.0)))
    fig.colorbar(image, ax=ax, label="amplitude (Pa)")


def _polar(fig):
    ax = fig.add_subplot(projection="polar")
    theta = np.linspace(0.0, 2.0 * np.pi, 73)
    ax.plot(theta, 1.0 + 0.3 * np.cos(2.0 * theta))
    ax.set_title("circumferential mode shape")


def _side_by_side(fig, engine):
    """Two panels with labels and titles, placed at draw time by the layout engine ``engine``."""
    axes = fig.subplots(1, 2)
    for ax in axes:
        ax.plot(np.arange(5.0))
        ax.set_title("speed line")
        ax.set_ylabel("flow coefficient $\\phi$")
    fig.set_layout_engine(engine)


def _tight_layout(fig):
    _side_by_side(fig, "tight")


def _tight_layout_once(fig):
    """As the thesis figures do: ``Figure.tight_layout()`` once, which leaves a placeholder layout engine."""
    axes = fig.subplots(2, 1)
    for ax in axes:
        ax.plot(np.arange(5.0), label="mode 1")
        ax.set_ylabel("$\\delta\\phi$ (-)")
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.tight_layout()


def _constrained_layout(fig):
    _side_by_side(fig, "constrained")


RECIPES = [_text_outside, _legend_outside, _colorbar, _polar, _tight_layout, _tight_layout_once, _constrained_layout]


def _figure(recipe):
    fig = Figure(figsize=(5.0, 3.5))
    recipe(fig)
    return fig


def _plain_savefig(fig, fmt):
    """The bytes of matplotlib's own tight save of ``fig`` in format ``fmt``."""
    buffer = io.BytesIO()
    meta = {"svg": {"Date": None}}.get(fmt)
    with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}):
        fig.savefig(buffer, dpi=DPI, bbox_inches="tight", format=fmt, metadata=meta)
    return buffer.getvalue()


@pytest.mark.parametrize("recipe", RECIPES, ids=[r.__name__.lstrip("_") for r in RECIPES])
def test_save_figure_writes_the_bytes_of_a_plain_tight_savefig(tmp_path, recipe):
    png, svg = save_figure(_figure(recipe), tmp_path / "figure.png", dpi=DPI)
    reference = _figure(recipe)
    assert png.read_bytes() == _plain_savefig(reference, "png")
    assert svg.read_bytes() == _plain_savefig(reference, "svg")  # after the PNG, as save_figure does


def _tight_box_inches(fig, fmt):
    """The tight bounding box (inches) that ``savefig`` crops ``fig`` to in format ``fmt``."""
    from matplotlib import _tight_bbox

    boxes = []
    adjust = _tight_bbox.adjust_bbox

    def record(figure, bbox_inches, *args, **kwargs):
        boxes.append(bbox_inches.bounds)
        return adjust(figure, bbox_inches, *args, **kwargs)

    _tight_bbox.adjust_bbox = record
    try:
        _plain_savefig(fig, fmt)
    finally:
        _tight_bbox.adjust_bbox = adjust
    return np.array(boxes[0])


def test_the_tight_box_of_png_and_svg_differ_so_it_cannot_be_shared():
    png_box = _tight_box_inches(_figure(_text_outside), "png")
    svg_box = _tight_box_inches(_figure(_text_outside), "svg")
    assert np.max(np.abs(png_box - svg_box)) > 1e-3  # inches: text is measured differently by the two renderers


def test_a_figure_without_layout_engine_is_drawn_once_per_format(tmp_path, monkeypatch):
    """matplotlib's own tight save draws twice per format (pre-draw, then the file); save_figure once."""
    draws = []
    real_draw = Figure.draw

    def counting_draw(fig, renderer):
        draws.append(type(renderer).__name__)
        return real_draw(fig, renderer)

    monkeypatch.setattr(Figure, "draw", counting_draw)
    _plain_savefig(_figure(_tight_layout_once), "png")
    _plain_savefig(_figure(_tight_layout_once), "svg")
    plain = list(draws)
    assert len(plain) == 4 and plain[:2] == ["RendererAgg", "RendererAgg"]
    draws.clear()
    save_figure(_figure(_tight_layout_once), tmp_path / "figure.png", dpi=DPI)
    assert draws == plain[1::2]  # the draws that write the PNG and the SVG
