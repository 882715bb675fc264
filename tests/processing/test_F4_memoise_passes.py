"""memoise_passes and tight_layout(memoise=True): a figure whose ticks and text layouts are memoised for the passes
of saving has the bytes of the same figure saved by matplotlib without the memo.

The reference is matplotlib itself: each figure is built twice by the same recipe, one copy finished with
:func:`analysis.report.plots.freeze_ticks` (and a plain :func:`tight_layout`), the other with
:func:`analysis.report.plots.memoise_passes` (and ``tight_layout(..., memoise=True)``); both are saved by
:func:`analysis.report.io.save_figure` and the PNG and SVG files must be identical. The recipes cover what the memo
must not get wrong: shared axes with the inner labels hidden (several axes ask for the same labels), log axes
(minor ticks), rotated and multi-line text, mathtext, a wrapped text (placed by position: never memoised), the same
string in two font sizes, an offset text, and limits and tick labels changed after the memo (recomputed).
"""

import numpy as np
import pytest

from analysis.report.io import save_figure
from analysis.report.plots import freeze_ticks, memoise_passes, new_figure, tight_layout


def _shared_grid(memoise: bool):
    fig, axes = new_figure(3, 2, figsize=(8, 7), sharex=True, sharey="row")
    x = np.linspace(-3, 3, 120)
    for k, ax in enumerate(axes.flat):
        ax.plot(x, np.sin((k + 1) * x), "o-", ms=2, label=f"g{k}")
        ax.set_title(f"δγ̃{k // 2} → δφ̃{k // 2}", fontsize=8 + k % 2)  # the same string in two sizes
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].set_ylabel("two\nlines", rotation=30)
    axes[2, 0].set_ylabel("two\nlines")  # the same string upright
    axes[2, 1].plot(x, 1234.0 + 1e-3 * x)  # offset text
    fig.suptitle("$\\delta\\phi$ of the shared grid", fontsize=10)
    tight_layout(fig, memoise=memoise)
    return memoise_passes(fig) if memoise else freeze_ticks(fig)


def _log_and_wrapped(memoise: bool):
    fig, (a1, a2) = new_figure(1, 2, figsize=(8, 3))
    f = np.logspace(-2, 0.3, 60)
    a1.loglog(f, 1 / (1 + f**2))
    a1.grid(alpha=0.3, which="both")
    a2.semilogx(f, np.log(f))
    a2.set_xlim(0.3, 1.9)  # labelled minor ticks
    a2.text(0.5, 0.5, "a long note that wraps inside the figure " * 3, wrap=True, transform=a2.transAxes)
    a2.set_xlabel("frequency [rotor frequencies]")
    return memoise_passes(fig) if memoise else freeze_ticks(fig)


def _changed_after(memoise: bool):
    fig, ax = new_figure(figsize=(5, 3))
    ax.plot(np.arange(10.0), np.arange(10.0) ** 2)
    ax.set_xlabel("x")
    (memoise_passes if memoise else freeze_ticks)(fig)
    ax.set_xlim(2, 7)  # the ticks frozen stay, those in the new view are drawn: memo recomputed
    ax.set_yticks([0, 40, 80], ["zero", "forty", "eighty"])  # new tickers and labels
    ax.set_title("changed after freezing")
    return (memoise_passes if memoise else freeze_ticks)(fig)


@pytest.mark.parametrize("make", [_shared_grid, _log_and_wrapped, _changed_after])
def test_memoised_passes_save_the_same_bytes(tmp_path, make):
    plain = save_figure(make(False), tmp_path / "plain.png")
    memo = save_figure(make(True), tmp_path / "memo.png")
    for a, b in zip(plain, memo):
        assert a.read_bytes() == b.read_bytes(), a.suffix


def test_memo_asks_matplotlib_once_per_axis_and_text(tmp_path):
    import matplotlib.axis
    import matplotlib.text

    counts = {"ticks": 0, "layout": 0}
    ticks, layout = matplotlib.axis.Axis._update_ticks, matplotlib.text.Text._get_layout

    def count_ticks(self):
        counts["ticks"] += 1
        return ticks(self)

    def count_layout(self, renderer):
        counts["layout"] += 1
        return layout(self, renderer)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(matplotlib.axis.Axis, "_update_ticks", count_ticks)
        mp.setattr(matplotlib.text.Text, "_get_layout", count_layout)
        save_figure(_shared_grid(False), tmp_path / "plain.png", also_svg=False)
        plain = dict(counts)
        counts.update(ticks=0, layout=0)
        save_figure(_shared_grid(True), tmp_path / "memo.png", also_svg=False)
    assert counts["ticks"] < plain["ticks"] / 3
    assert counts["layout"] < plain["layout"] / 3
