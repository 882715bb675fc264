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
