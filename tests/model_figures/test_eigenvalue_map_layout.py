"""Figs. 3.3 / 4.9 (issue 14): the legend and the box of eigenvalues are drawn outside the data, so no
eigenvalue marker inside the plotted disc is covered (the box used to hide lambda_3's conjugate)."""

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg

from analysis.model.figures import eigenvalue_map_plot


def test_no_eigenvalue_is_covered_by_the_legend_or_the_value_box():
    # eigenvalues spread over the whole plotted region |lambda| < 1.5, including the corners where boxes went
    lam = np.array([-0.322 + 0.458j, 0.0 + 0.383j, -0.213 + 0.851j, -0.397 + 1.348j, -1.40 + 0.3j, -0.05 + 1.45j])
    lam = np.concatenate([lam, lam.conj()])
    df = pd.DataFrame({"real": lam.real, "imag": lam.imag, "mode": [0, 1, 2, 3, -1, -1] + [-1] * 6})
    fig = eigenvalue_map_plot(df, radius=1.5, title="test")
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    ax = fig.axes[0]
    points = ax.transData.transform(np.column_stack([lam.real, lam.imag]))  # display pixels
    boxes = [ax.get_legend().get_window_extent(renderer)]
    boxes += [t.get_bbox_patch().get_window_extent(renderer) for t in ax.texts if t.get_bbox_patch() is not None]
    assert len(boxes) == 2, "expected the legend and the value box"
    axes_box = ax.get_window_extent(renderer)
    for box in boxes:
        assert box.x0 >= axes_box.x1, "legend / value box should sit to the right of the axes"
        inside = [(box.x0 - 8 <= x <= box.x1 + 8) and (box.y0 - 8 <= y <= box.y1 + 8) for x, y in points]
        assert not any(inside), f"eigenvalues {lam[np.array(inside)]} covered by a box"
    # the four numbered modes appear in the box with their values
    text = next(t.get_text() for t in ax.texts if t.get_bbox_patch() is not None)
    assert "-0.397 + 1.348i" in text and "0.000 + 0.383i" in text
