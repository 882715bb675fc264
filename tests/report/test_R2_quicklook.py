"""The run reports' quick-look figures without matplotlib (issue 11, analysis/report/quicklook.py), against
independent references: matplotlib's tick locator, tick labels and colour cycle; the analytic extremes of a sine,
a step and a line over each pixel column; PIL's decoding of the palette PNG."""

from __future__ import annotations

import io

import numpy as np
import pytest

from analysis.report import quicklook as q


def _decode(png: bytes):
    from PIL import Image

    return Image.open(io.BytesIO(png))


@pytest.mark.parametrize("n", [3, 5, 7, 9])
def test_nice_ticks_are_matplotlibs_maxnlocator_choices(n):
    from matplotlib.ticker import MaxNLocator

    rng = np.random.default_rng(n)
    ranges = [(0.0, 10.0), (0.0, 15.3), (0.17, 0.78), (-0.0011, 0.0219), (-77.3, -38.2), (0, 1.6), (-5.2, 5.2)]
    ranges += [tuple(sorted(rng.uniform(-1, 1, 2) * 10.0 ** rng.integers(-4, 4))) for _ in range(200)]
    locator = MaxNLocator(n, steps=[1, 2, 5, 10])
    for lo, hi in ranges:
        ref = locator.tick_values(lo, hi)
        ref = ref[(ref >= lo - 1e-9 * (hi - lo)) & (ref <= hi + 1e-9 * (hi - lo))]
        np.testing.assert_allclose(q.nice_ticks(lo, hi, n), ref, rtol=1e-12, atol=1e-12 * (hi - lo))
    assert q.nice_ticks(1.0, 1.0, 5).size == 0 and q.nice_ticks(np.nan, 1.0, 5).size == 0


@pytest.mark.parametrize("lo,hi", [(0.0, 10.0), (0.17, 0.78), (-0.0011, 0.0219), (-77.3, -38.2), (-5.2, 5.2)])
def test_tick_labels_are_matplotlibs(lo, hi):
    """The labels matplotlib draws on an axis with the same ticks (ScalarFormatter, no offset in these ranges)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_ylim(lo, hi)
    ax.yaxis.set_major_locator(MaxNLocator(7, steps=[1, 2, 5, 10]))
    fig.canvas.draw()
    ref = [t.get_text() for t in ax.get_yticklabels() if lo <= t.get_position()[1] <= hi]
    assert q.tick_labels(q.nice_ticks(lo, hi, 7)) == ref


def test_colours_are_matplotlibs_default_cycle():
    from matplotlib import rcParams
    from matplotlib.colors import to_hex

    assert list(q.TAB10) == [to_hex(c) for c in rcParams["axes.prop_cycle"].by_key()["color"]]


def test_axis_limits_as_matplotlibs_autoscale():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    for lo, hi in [(0.2, 0.8), (-3.0, -3.0), (0.0, 0.0)]:
        (line,) = ax.plot([0, 1], [lo, hi])
        ax.relim()
        ax.autoscale_view()
        assert q.axis_limits(lo, hi) == pytest.approx(ax.get_ylim(), rel=1e-12)
        line.remove()
    assert q.axis_limits(np.nan, np.nan) == (0.0, 1.0)


def test_column_spans_of_a_dense_sine_are_its_extremes_over_each_column():
    """sin(x) sampled densely over 0..20: each column's span is the sine's min/max over the column's interval
    (analytic: the end values, and ±1 where a crest or trough lies inside), to the sampling error."""
    width, x1 = 100, 20.0
    x = np.linspace(0.0, x1, 200_001)
    lo, hi = q.column_spans(x, np.sin(x), (0.0, x1), width)
    a = np.arange(width) * (x1 / width)
    b = a + x1 / width
    ends = np.sin(np.stack([a, b]))
    crest = np.floor((b - np.pi / 2) / (2 * np.pi)) >= np.ceil((a - np.pi / 2) / (2 * np.pi))
    trough = np.floor((b + np.pi / 2) / (2 * np.pi)) >= np.ceil((a + np.pi / 2) / (2 * np.pi))
    np.testing.assert_allclose(hi, np.where(crest, 1.0, ends.max(0)), atol=1e-8)
    np.testing.assert_allclose(lo, np.where(trough, -1.0, ends.min(0)), atol=1e-8)


def test_column_spans_of_a_step_a_sparse_line_and_nan_gaps():
    width = 10
    # a step from 0 to 1 at x = 0.55 (samples every 0.01 on 0..1): only column 5 spans both levels
    x = np.arange(100) / 100
    lo, hi = q.column_spans(x, (x >= 0.55).astype(float), (0.0, 1.0), width)
    np.testing.assert_array_equal(lo, [0] * 6 + [1] * 4)
    np.testing.assert_array_equal(hi, [0] * 5 + [1] * 5)
    # three points of the line y = 2x at x = 0.05, 0.5, 0.95: a column holds the line's values at its edges
    x3 = np.array([0.05, 0.5, 0.95])
    lo, hi = q.column_spans(x3, 2 * x3, (0.0, 1.0), width)
    edges = np.arange(width + 1) / width
    np.testing.assert_allclose(lo, np.maximum(2 * edges[:-1], 0.1), atol=1e-12)
    np.testing.assert_allclose(hi, np.minimum(2 * edges[1:], 1.9), atol=1e-12)
    # NaN from x = 0.3 to 0.6: columns 3..5 empty, their neighbours keep their own samples only
    x = (np.arange(100) + 0.5) / 100  # no sample on a column edge
    y = np.where((x >= 0.3) & (x < 0.6), np.nan, x)
    lo, hi = q.column_spans(x, np.column_stack([y, -y]), (0.0, 1.0), width)
    assert np.isnan(lo[3:6]).all() and np.isnan(hi[3:6]).all()
    assert hi[2, 0] == pytest.approx(0.295) and lo[6, 0] == pytest.approx(0.605) and lo[2, 1] == pytest.approx(-0.295)
    assert np.isfinite(lo[[0, 1, 2, 6, 7, 8, 9]]).all()


def test_span_rows_map_values_to_pixel_rows():
    """Row r covers y in (y1 - (r + 1) d, y1 - r d], d = (y1 - y0) / height, row 0 at the top."""
    top, bottom = q.span_rows(
        np.array([0.0, 0.25, np.nan, 2.0, -1.0]), np.array([1.0, 0.75, 0.5, 3.0, 0.5]), (0.0, 1.0), 8
    )
    np.testing.assert_array_equal(top[[0, 1]], [0, 2])
    np.testing.assert_array_equal(bottom[[0, 1]], [7, 6])  # y = 0 is the bottom edge: clipped to the last row
    assert top[2] > bottom[2] and top[3] > bottom[3]  # a NaN span, a span above the panel: nothing
    assert (top[4], bottom[4]) == (4, 7)  # partly below: clipped


@pytest.mark.parametrize("width", [6, 7])
def test_the_palette_png_decodes_to_the_raster(width):
    """Spans filled in painter's order (trace 1 over trace 0 where they overlap), decoded by PIL."""
    height = 5
    top = np.array([[0, 1], [1, 3], [4, 5], [2, 2], [0, 0], [3, 0]][:width] + [[1, 1]] * (width - 6))
    bottom = np.array([[2, 1], [3, 4], [4, -1], [1, 2], [4, 0], [3, 4]][:width] + [[1, 1]] * (width - 6))
    image = q.raster(top, bottom, np.array([3, 10]), height)
    want = np.zeros((height, width), np.uint8)
    for c in range(width):
        for j, colour in enumerate([3, 10]):
            want[top[c, j] : bottom[c, j] + 1, c] = colour
    np.testing.assert_array_equal(image, want)
    img = _decode(q.palette_png(image, q.TAB10))
    assert img.mode == "P" and img.size == (width, height)
    np.testing.assert_array_equal(np.asarray(img), want)
    wide = _decode(q.palette_png(image, q.TAB10 * 2))  # 20 colours: 8 bits a pixel
    np.testing.assert_array_equal(np.asarray(wide), want)
    rgba = np.asarray(img.convert("RGBA"))
    assert (rgba[want == 0, 3] == 0).all() and (rgba[want > 0, 3] == 255).all()
    np.testing.assert_array_equal(rgba[want == 10][0, :3], [int(q.TAB10[9][i : i + 2], 16) for i in (1, 3, 5)])


def test_raster_panel_draws_a_sine_at_its_pixels():
    """Three samples of a sine a column: column c covers exactly the rows from the sine's largest to its smallest
    value on samples 3c .. 3c + 3 (the line to the next column's first sample included), one colour, no holes."""
    width = q.PLOT_WIDTH
    i = np.arange(3 * width)
    y = np.sin(2 * np.pi * i / i.size)
    panel = q.raster_panel(i / 3.0, y[:, None], (0.0, float(width)), 100, "y", legend=["sine"])
    assert panel.ylim == pytest.approx((-1.1, 1.1), abs=1e-12)
    windows = np.stack([np.r_[y, np.nan][3 * np.arange(width) + s] for s in range(4)])
    hi, lo = np.nanmax(windows, axis=0), np.nanmin(windows, axis=0)
    want_top = np.floor((1.1 - hi) / 2.2 * 100).astype(int)
    want_bottom = np.floor((1.1 - lo) / 2.2 * 100).astype(int)
    drawn = panel.image > 0
    np.testing.assert_array_equal(drawn.argmax(axis=0), want_top)
    np.testing.assert_array_equal(99 - drawn[::-1].argmax(axis=0), want_bottom)
    assert drawn.sum() == np.sum(want_bottom - want_top + 1) and set(np.unique(panel.image)) == {0, 1}
    assert panel.legend == [("sine", q.TAB10[0], False)]
