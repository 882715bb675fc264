"""analysis.report.plots.share_tick_markers: new ticks made without deep-copying markers change no byte.

The reference is matplotlib's own ``Axis._copy_tick_props`` (:func:`plots.unshare_tick_markers`): each figure is
built from the same recipe and saved as PNG and SVG with matplotlib's copy, then with the shallow one. The recipes
make many ticks (log axes with minor ticks, shared axes, a polar axes whose ticks get a new marker transform per
position, tick parameters changed before and after the ticks exist). The lines' copies are also compared with
``Line2D.update_from`` attribute by attribute, and a tick's marker is checked to be its own.
"""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.report import plots
from analysis.report.io import SVG_HASHSALT


@pytest.fixture
def plain_then_shared():
    """matplotlib's copy installed for the test's reference; the state before the test put back after it."""
    was = bool(plots._TICK_COPY)
    plots.unshare_tick_markers()
    yield
    plots.unshare_tick_markers()
    if was:
        plots.share_tick_markers()


def _many_ticks(fig):
    """Log and linear panels on shared axes, minor ticks, tick parameters set before and after the first draw."""
    axes = fig.subplots(2, 2, sharex="col")
    f = np.logspace(-2, 1, 200)
    for k, ax in enumerate(axes.flat):
        ax.plot(f, np.sin(3 * f) / (1 + f) + k, "o-", ms=2, label=f"trace {k}")
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].set_xscale("log")
    axes[1, 1].minorticks_on()
    axes[0, 1].tick_params(axis="y", direction="inout", length=7, color="tab:red", labelsize=7)
    axes[1, 0].set_ylim(-3, 40)
    axes[1, 0].yaxis.set_tick_params(which="both", width=1.5)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()


def _polar(fig):
    """A polar axes (its ticks set their marker's transform per position) beside a plain one."""
    ax = fig.add_subplot(1, 2, 1, projection="polar")
    theta = np.linspace(0.0, 2 * np.pi, 100)
    ax.plot(theta, 1 + 0.3 * np.cos(3 * theta))
    ax.set_thetagrids(np.arange(0, 360, 30))
    ax.tick_params(axis="x", direction="in", length=6)
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(theta, np.cos(theta))
    ax2.tick_params(direction="out", length=4, top=True, right=True)


def _saved(recipe) -> list[bytes]:
    """PNG (120 dpi) and SVG bytes of the figure of ``recipe`` saved by plain ``savefig`` (tight box)."""
    out = []
    for fmt in ("png", "svg"):
        fig = Figure(figsize=(6.4, 4.0))
        recipe(fig)
        buf = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}):
            fig.savefig(
                buf, format=fmt, dpi=120, bbox_inches="tight", metadata={"Date": None} if fmt == "svg" else None
            )
        out.append(buf.getvalue())
    return out


@pytest.mark.parametrize("recipe", [_many_ticks, _polar])
def test_figures_byte_identical_to_matplotlib_copy(plain_then_shared, recipe):
    plain = _saved(recipe)
    assert vars(Axis)["_copy_tick_props"] is not plots._copy_tick_props
    plots.share_tick_markers()
    assert vars(Axis)["_copy_tick_props"] is plots._copy_tick_props
    assert _saved(recipe) == plain
    assert _saved(recipe) == plain  # installed twice: a no-op
    plots.unshare_tick_markers()
    assert _saved(recipe) == plain


def test_line_copy_equals_update_from():
    src = Line2D([0, 1], [0, 1], marker="o", ls="--", lw=2.5, color="tab:green", mfc="w", ms=9, alpha=0.4)
    src.set_fillstyle("left")
    ref, ours = Line2D([], []), Line2D([], [])
    Line2D.update_from(ref, src)
    plots._copy_line(ours, src)
    a, b = vars(ref), vars(ours)
    assert a.keys() == b.keys()
    for name in a:
        if name in ("_marker", "_callbacks", "_sticky_edges"):
            continue
        assert a[name] is b[name] or np.array_equal(a[name], b[name]) or a[name] == b[name], name
    ma, mb = ref._marker, ours._marker
    assert mb is not src._marker  # its own marker: a new transform given to it does not reach src
    assert ma.get_marker() == mb.get_marker() and ma.get_fillstyle() == mb.get_fillstyle()
    assert np.array_equal(ma.get_path().vertices, mb.get_path().vertices)
    assert np.array_equal(ma.get_alt_path().vertices, mb.get_alt_path().vertices)
    assert np.array_equal(ma.get_transform().get_matrix(), mb.get_transform().get_matrix())
    assert (ma.get_joinstyle(), ma.get_capstyle(), ma.is_filled()) == (
        mb.get_joinstyle(),
        mb.get_capstyle(),
        mb.is_filled(),
    )
    mb._transform = mb._transform.frozen().rotate(1.0)  # as a polar tick does
    assert not np.array_equal(src._marker.get_transform().get_matrix(), mb.get_transform().get_matrix())


def test_line_props_list_is_matplotlibs():
    """The attributes Line2D.update_from sets beyond Artist.update_from are those _copy_line copies."""
    import inspect
    import re

    source = inspect.getsource(Line2D.update_from)
    named = set(re.findall(r"self\.(_\w+) = other\.", source))
    assert named == set(plots._LINE_PROPS) | {"_drawstyle"}


def test_with_another_matplotlib_release_its_own_methods_stay(monkeypatch):
    """The copies of matplotlib's code are installed only for the release they were copied from."""
    import matplotlib
    from matplotlib.axis import Axis
    from matplotlib.backends.backend_agg import RendererAgg

    from analysis.report import plots

    plots.unshare_tick_markers()
    plots.unshare_glyph_layouts()
    own_copy, own_draw = vars(Axis)["_copy_tick_props"], vars(RendererAgg)["draw_text"]
    monkeypatch.setattr(matplotlib, "__version__", "3.99.0")
    try:
        plots.share_tick_markers()
        plots.share_glyph_layouts()
        assert vars(Axis)["_copy_tick_props"] is own_copy
        assert vars(RendererAgg)["draw_text"] is own_draw
    finally:
        monkeypatch.undo()
        plots.share_tick_markers()
        plots.share_glyph_layouts()
    assert vars(Axis)["_copy_tick_props"] is not own_copy
