"""analysis.report.plots: the shared figure helpers (object-oriented matplotlib, no pyplot)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.report import plots

ROOT = Path(__file__).resolve().parents[2]


def test_new_figure_has_the_grid_and_size_asked_for():
    fig, axes = plots.new_figure(2, 3, figsize=(6, 4), squeeze=False)
    assert axes.shape == (2, 3)
    assert tuple(fig.get_size_inches()) == (6, 4)
    fig, ax = plots.new_figure(figsize=(3, 2))
    assert len(fig.axes) == 1 and fig.axes[0] is ax
    with pytest.raises(ValueError, match="at least one row"):
        plots.new_figure(0, 1, figsize=(3, 2))


def test_pixels_are_those_of_pyplot_and_pyplot_is_never_imported(tmp_path):
    """The same drawing through new_figure + save_figure and through pyplot.subplots + savefig gives the same PNG
    bytes (pyplot is the reference), and the helpers alone never import pyplot (run in a fresh interpreter)."""
    code = f"""
import sys
import numpy as np
from analysis.report import plots
fig, axes = plots.new_figure(2, 1, figsize=(5, 4), sharex=True)
for ax in axes:
    ax.plot(np.arange(5), np.arange(5) ** 2, "o-", label="x")
    plots.finish_axes(ax, "θ [deg]", "y", "t")
    plots.shade_sector(ax, 300, 120)
fig.tight_layout()
plots.save_figure(fig, r"{tmp_path / "oo.png"}", also_svg=False)
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
import matplotlib.pyplot as plt
fig, axes = plt.subplots(2, 1, figsize=(5, 4), sharex=True)
for ax in axes:
    ax.plot(np.arange(5), np.arange(5) ** 2, "o-", label="x")
    ax.set_xlabel("θ [deg]"); ax.set_ylabel("y"); ax.grid(alpha=0.3); ax.legend(loc="best", fontsize=8)
    ax.set_title("t", fontsize=10)
    ax.axvspan(300, 360, color="0.9", zorder=0); ax.axvspan(0, 60, color="0.9", zorder=0)
fig.tight_layout()
fig.savefig(r"{tmp_path / "plt.png"}", dpi=120, bbox_inches="tight")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "oo.png").read_bytes() == (tmp_path / "plt.png").read_bytes()


def test_decibels_of_power_and_magnitude():
    assert plots.db_power([1.0, 10.0, 100.0]).tolist() == [0.0, 10.0, 20.0]
    np.testing.assert_allclose(plots.db_magnitude([10.0, -0.1, 1j]), [20.0, -20.0, 0.0], atol=1e-12)
    assert plots.db_power([0.0])[0] == pytest.approx(-3000.0)  # floor 1e-300
    assert plots.db_magnitude([0.0])[0] == pytest.approx(-240.0)  # floor 1e-12


def test_shade_sector_wraps_around_360_degrees():
    fig, ax = plots.new_figure(figsize=(4, 2))
    plots.shade_sector(ax, 300.0, 120.0, label="screen")
    spans = [(p.get_bbox().x0, p.get_bbox().x1) for p in ax.patches]  # x in degrees (blended transform)
    assert spans == [(300.0, 360.0), (0.0, 60.0)]
    assert [p.get_label() for p in ax.patches][0] == "screen"
    assert not ax.patches[1].get_label() or ax.patches[1].get_label().startswith("_")
    with pytest.raises(ValueError, match="extent must be positive"):
        plots.shade_sector(ax, 0.0, 0.0)


def test_axes_conventions():
    fig, ax = plots.new_figure(figsize=(4, 3))
    plots.phase_axis(ax)
    assert ax.get_ylim() == (-190.0, 190.0) and ax.get_ylabel() == "phase [deg]"
    plots.degrees_axis(ax)
    assert ax.get_xlim() == (0.0, 360.0)
    assert list(ax.get_xticks()) == [0, 60, 120, 180, 240, 300, 360]
    with pytest.raises(ValueError, match="positive"):
        plots.phase_axis(ax, 0.0)


def test_placeholder_figure_says_why(tmp_path):
    fig = plots.placeholder_figure("no closed-loop DF noise run in this campaign")
    (ax,) = fig.axes
    assert not ax.axison
    assert [t.get_text() for t in ax.texts] == ["no closed-loop DF noise run in this campaign"]
    written = plots.save_figure(fig, tmp_path / "fig.png")
    assert [p.suffix for p in written] == [".png", ".svg"]
    assert (tmp_path / "fig.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
