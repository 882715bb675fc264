"""The recovery page's figures are drawn once at fixed margins: their size and layout against the numbers asked."""

import base64
import io

import numpy as np
import pytest
from PIL import Image

from analysis.processing import recovery as rec
from analysis.report.plots import new_figure


def test_page_png_is_the_figure_at_96_dpi_with_the_margins_in_inches():
    fig, axes = new_figure(1, 3, figsize=(11, 3.4))
    for ax in axes:
        ax.plot([0, 1], [0, 1])
    uri = rec._page_png(fig, left=0.7, right=0.1, bottom=0.5, top=0.35, wspace=0.32)
    assert uri.startswith("data:image/png;base64,")
    img = Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1])))
    assert img.size == (round(11 * 96), int(3.4 * 96))  # matplotlib rounds the width, truncates 326.4 px
    sp = fig.subplotpars
    assert (sp.left, sp.right, sp.bottom, sp.top, sp.wspace) == pytest.approx(
        (0.7 / 11, 1 - 0.1 / 11, 0.5 / 3.4, 1 - 0.35 / 3.4, 0.32)
    )
    x0 = axes[0].get_position().x0 * 11
    assert x0 == pytest.approx(0.7)  # the left margin, inches


def test_every_figure_of_a_full_result_is_drawn():
    w = np.linspace(-2, 2, 9)
    z = [[0.1, 0.2]] * 9
    pt = {"run_id": "r", "p": 1, "q": 1, "frequency": 0.3, "measured": [0.1, 0.0], "std": 0.01, "truth": [0.1, 0.01]}
    res = {
        "kings_law": {"wires": [{"wire": 0, "ok": True, "rms_pct": 0.2, "max_pct": 0.5}], "rms_pct_max": 0.2},
        "transfer_functions": {
            "points": [{**pt, "truth_db": -20.0, "z": 0.5, "separable": True, "degraded": False}],
            "threshold_db": -40.0,
            "k_std": 2.5,
        },
        "closed_loop": [{"run_id": "c", "frequency": w.tolist(), "truth": z, "direct": z}],
        "closed_loop_mimo": [
            {
                "opset": "o",
                "frequency": 0.4,
                "entries": [{"truth": [0.1, 0], "indirect": [0.1, 0], "indirect_std": 0.01, "direct": [0.2, 0]}],
            }
        ],
    }
    figs = rec._recovery_figures(res)
    assert sorted(figs) == ["closed_loop", "kings", "mimo", "tf"]
    for uri in figs.values():
        Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1]))).verify()


def test_twenty_closed_loop_runs_are_laid_out_four_a_row_without_overlap(monkeypatch):
    """A campaign with 20 closed-loop runs (the thesis) gets five rows of four panels whose boxes — the axes with
    their tick labels, axis labels and titles, as matplotlib's renderer measures them — do not overlap and lie
    inside the figure (one row of 20 panels overlapped)."""
    w = np.linspace(-2, 2, 33)
    one = {"frequency": list(w), "truth": [[1.0, 0.2]] * 33, "direct": [[0.5, 0.1]] * 33}
    runs = [{**one, "run_id": f"forced_d19_m0.4_h1_w{k:02d}_DF", "reference_frequency": 0.4} for k in range(20)]
    figs = []
    real = rec._page_png
    monkeypatch.setattr(rec, "_page_png", lambda fig, **kw: figs.append(fig) or real(fig, **kw))
    assert rec._closed_loop_figure({"closed_loop": runs}).startswith("data:image/png;base64,")
    (fig,) = figs
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 20
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()  # the canvas the PNG was drawn with (save_figure renders via Agg)
    boxes = [ax.get_tightbbox(renderer) for ax in axes]
    rows = sorted({round(ax.get_position().y0, 6) for ax in axes})
    assert len(rows) == 5 and len({round(ax.get_position().x0, 6) for ax in axes}) == 4
    W, H = fig.bbox.width, fig.bbox.height
    for i, a in enumerate(boxes):
        assert a.x0 >= 0 and a.y0 >= 0 and a.x1 <= W and a.y1 <= H, f"panel {i} outside the figure"
        for j in range(i):
            b = boxes[j]
            overlap = min(a.x1, b.x1) > max(a.x0, b.x0) and min(a.y1, b.y1) > max(a.y0, b.y0)
            assert not overlap, f"panels {j} and {i} overlap"
