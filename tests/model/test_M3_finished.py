"""analysis.report.plots.finished: the frozen ticks and the titles fixed at y = 1 leave the saved files' bytes as
matplotlib's own placement makes them (the reference: the same figure saved without it)."""

import numpy as np

from analysis.report.io import save_figure
from analysis.report.plots import finished, new_figure


def _figure(offset: bool):
    fig, (a, b) = new_figure(1, 2, figsize=(6.0, 3.0))
    x = np.linspace(0.0, 360.0, 50)
    a.plot(x, np.sin(np.deg2rad(x)), "k-")
    a.set_title(r"mode 1: $\lambda$ = -0.012 + 0.456i $\omega_r$", fontsize=9)
    y = 1.0 + 1e-4 * np.cos(np.deg2rad(x)) if offset else np.cos(np.deg2rad(x))  # 1 + 1e-4: an offset text
    b.plot(x, y, "r--")
    b.set_title("harmonic contribution", fontsize=9)
    b.set_xlabel(r"$\theta$ [deg]")
    fig.suptitle("Fig. 3.4 — mode shapes", fontsize=10)
    fig.tight_layout()
    return fig


def test_saved_bytes_unchanged(tmp_path):
    for offset in (False, True):
        save_figure(_figure(offset), tmp_path / "plain.png")
        fig = finished(_figure(offset))
        save_figure(fig, tmp_path / "finished.png")
        for ext in ("png", "svg"):
            assert (tmp_path / f"plain.{ext}").read_bytes() == (tmp_path / f"finished.{ext}").read_bytes(), (
                offset,
                ext,
            )
        a, b = fig.axes
        assert a._autotitlepos is False  # placed once
        assert b._autotitlepos is offset  # a panel with an offset text is left to matplotlib
