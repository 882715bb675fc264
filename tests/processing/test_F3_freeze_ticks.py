"""freeze_ticks and panel_title: a figure saved with its ticks frozen and its panel titles placed once has the bytes
of the same figure saved with live ticks and matplotlib's automatic title placement.

The reference is matplotlib itself: each figure is built twice by the same function, one copy saved as built and
one after :func:`analysis.report.plots.freeze_ticks`; the PNG and SVG files must be identical. The cases cover what
the frozen locator / formatter has to reproduce: linear and log axes (minor ticks, some on a major one), an offset
text (``1e7`` / ``+1.234e3``), shared axes with the inner labels hidden, ticks set by hand, a tight layout, hidden and
axis-less axes and a polar projection (left alone).
"""

import numpy as np
import pytest

from analysis.report.io import save_figure
from analysis.report.plots import figure, freeze_ticks, new_figure, panel_title, tight_layout


def _linear_offset():
    fig, axes = new_figure(2, 2, figsize=(7, 5), sharex=True)
    x = np.linspace(0, 2.5, 200)
    axes[0, 0].plot(x, 1234.0 + 1e-3 * np.sin(7 * x))  # offset text "+1.234e3"
    axes[0, 1].plot(x, 1e7 * np.cos(3 * x), "o", ms=2)  # scale text "1e7"
    axes[1, 0].plot(x, x**2, label="x²")
    axes[1, 0].legend()
    axes[1, 1].set_visible(False)
    axes[0, 0].set_title("offset")
    fig.tight_layout()
    return fig


def _log_axes():
    fig, (a1, a2) = new_figure(1, 2, figsize=(8, 3))
    x = np.logspace(-2.3, 1.7, 50)
    a1.loglog(x, 1 / (1 + x**2))
    a2.semilogx(x, np.log(x))  # under two decades: labelled minor ticks
    a2.set_xlim(0.3, 9)
    a1.grid(alpha=0.3, which="both")
    a1.set_title("log", fontsize=8)
    return fig


def _fixed_and_special():
    fig = figure((8, 3))
    a1 = fig.add_subplot(1, 3, 1)
    a1.plot([0, 360], [0, 1])
    a1.set_xlim(0, 360)
    a1.set_xticks(np.arange(0, 361, 60))
    a2 = fig.add_subplot(1, 3, 2)
    a2.bar([1, 2, 3], [3, 1, 2])
    a2.set_xticks([1, 2, 3], ["one", "two", "three"])
    a3 = fig.add_subplot(1, 3, 3, projection="polar")
    a3.plot(np.linspace(0, 6.2, 50), np.linspace(0, 1, 50))
    a4 = fig.add_axes((0.4, 0.8, 0.1, 0.1))
    a4.axis("off")
    a4.text(0.5, 0.5, "note")
    return fig


@pytest.mark.parametrize("make", [_linear_offset, _log_axes, _fixed_and_special])
def test_frozen_ticks_save_the_same_bytes(tmp_path, make):
    live = save_figure(make(), tmp_path / "live.png")
    frozen = save_figure(freeze_ticks(make()), tmp_path / "frozen.png")
    for a, b in zip(live, frozen):
        assert a.read_bytes() == b.read_bytes(), a.suffix


def test_frozen_ticks_are_the_live_ones_in_view():
    fig = _log_axes()
    ax = fig.axes[1]
    live = [(t.get_loc(), t.label1.get_text()) for t in ax.xaxis._update_ticks()]  # what a draw shows
    freeze_ticks(fig)
    from matplotlib.ticker import FixedFormatter, FixedLocator

    assert isinstance(ax.xaxis.get_major_locator(), FixedLocator)
    assert isinstance(ax.xaxis.get_minor_formatter(), FixedFormatter)
    lo, hi = ax.get_xlim()
    locs = np.concatenate([ax.xaxis.get_majorticklocs(), ax.xaxis.get_minorticklocs()])
    assert np.all((locs >= lo * (1 - 1e-9)) & (locs <= hi * (1 + 1e-9)))  # only the drawn ones are kept
    assert [(t.get_loc(), t.label1.get_text()) for t in ax.xaxis._update_ticks()] == live
    assert fig.axes[0].name == "rectilinear"


def _titled_panels(title):
    fig, axes = new_figure(2, 2, figsize=(7, 5), sharex=True, sharey=True)
    w = np.linspace(-3, 3, 161)
    for k, ax in enumerate(axes.ravel()):
        ax.plot(w, 20 * np.log10(np.abs(1 / (1j * w + 0.1 * (k + 1)))), "o", ms=2)
        title(ax, f"δγ̃{k} → δφ̃{k}", fontsize=(7, 8, 9, 10)[k])
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def test_panel_title_is_where_matplotlib_places_it(tmp_path):
    auto = save_figure(_titled_panels(lambda ax, text, **kw: ax.set_title(text, **kw)), tmp_path / "auto.png")
    fixed = save_figure(freeze_ticks(_titled_panels(panel_title)), tmp_path / "fixed.png")
    for a, b in zip(auto, fixed):
        assert a.read_bytes() == b.read_bytes(), a.suffix


def test_tight_layout_is_matplotlibs(tmp_path):
    def make(layout):
        fig, axes = new_figure(3, 2, figsize=(8, 6), sharex=True)
        w = np.linspace(-3, 3, 161)
        for k, ax in enumerate(axes.ravel()):
            ax.plot(w, (10.0 ** (k - 2)) * np.cos(w * (k + 1)), lw=1)  # tick labels of different widths per panel
            ax.set_ylabel(f"panel {k}")
        axes[0, 0].set_xlim(-3, 3)
        fig.suptitle("title")
        layout(fig)
        return fig

    live = save_figure(make(lambda fig: fig.tight_layout(rect=(0, 0.05, 1, 0.95))), tmp_path / "live.png")
    fixed = save_figure(make(lambda fig: tight_layout(fig, rect=(0, 0.05, 1, 0.95))), tmp_path / "fixed.png")
    for a, b in zip(live, fixed):
        assert a.read_bytes() == b.read_bytes(), a.suffix
