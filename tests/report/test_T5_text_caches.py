"""analysis.report.plots.share_text_caches: the process-wide math-text and text-metric caches change no byte.

The reference is matplotlib itself with its own per-renderer caches: each figure is built from the same recipe and
saved with the shared caches removed (:func:`plots.unshare_text_caches`, a plain ``Figure``), then with them
installed, twice (the second time every parse and metric is a hit left by the first figure, as between the
figures of one job). PNG at several dpi and SVG; math text in several fonts, sizes and math fontsets. The keys
that must differ (dpi, size, fontset, output type, renderer kind, the text rcParams) are checked directly, as are
the caches' bound and that they keep no renderer alive.
"""

from __future__ import annotations

import gc
import io
import subprocess
import sys
import weakref

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties

from analysis.report import plots
from analysis.report.io import SVG_HASHSALT, save_figure


@pytest.fixture
def shared():
    """The shared caches installed afresh for the test; the state before it put back after it."""
    was = bool(plots._SHARED)
    plots.unshare_text_caches()
    plots.share_text_caches()
    yield
    plots.unshare_text_caches()
    if was:
        plots.share_text_caches()


def _math_panels(fig):
    """Two panels of math labels in several fonts, sizes and math fontsets, a legend and figure text."""
    axes = fig.subplots(1, 2)
    x = np.linspace(0.0, 2.0 * np.pi, 60)
    for k, ax in enumerate(axes):
        ax.plot(x, np.sin((k + 1) * x), label=r"$\delta\phi_{%d}$ mode" % (k + 1))
        ax.plot(x, np.cos(x), label=r"$\frac{\partial\psi}{\partial\phi}$")
        ax.set_xlabel(r"$\theta$ [deg]", fontsize=8 + 2 * k)
        ax.set_ylabel(r"$\Psi_{ts}(\Phi)$ [-]", family="serif", fontsize=11)
        ax.set_title(r"$\lambda = -0.32 + 0.46i\ \omega_r$", math_fontfamily=("cm", "stix")[k], fontsize=9)
        ax.legend(fontsize=7)
    fig.text(0.01, 0.01, r"note $\sqrt{x^2}$ in monospace", family="monospace", fontsize=7)
    fig.suptitle(r"stall point $\Phi_s$", math_fontfamily="dejavusans", fontsize=14)


def _thesis_layout(fig):
    """As the model figures: plots.tight_layout (memoised) then plots.finished (memoised)."""
    axes = fig.subplots(2, 1)
    for ax in axes:
        ax.plot(np.arange(6.0), np.arange(6.0) ** 2, label=r"$\gamma$ = 0.5")
        plots.finish_axes(ax, r"$\Phi$", r"$\delta p_s^{(5)}$", r"mode $n$ = 1")
    plots.finished(plots.tight_layout(fig))


def _plain_layout(fig):
    """The same figure laid out by matplotlib alone: ``Figure.tight_layout()``, live tickers."""
    axes = fig.subplots(2, 1)
    for ax in axes:
        ax.plot(np.arange(6.0), np.arange(6.0) ** 2, label=r"$\gamma$ = 0.5")
        plots.finish_axes(ax, r"$\Phi$", r"$\delta p_s^{(5)}$", r"mode $n$ = 1")
    fig.tight_layout()


def _saved(recipe, fmt: str, dpi: float) -> bytes:
    """The bytes of the figure of ``recipe`` saved by a plain ``savefig`` (tight box, fixed SVG salt, no date)."""
    fig = Figure(figsize=(6.4, 3.6))
    recipe(fig)
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}):
        fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight", metadata={"Date": None} if fmt == "svg" else None)
    return buf.getvalue()


CASES = [("png", 72), ("png", 120), ("png", 200), ("svg", 120)]


@pytest.mark.parametrize("fmt,dpi", CASES)
def test_math_text_figure_has_the_bytes_of_plain_matplotlib(shared, fmt, dpi):
    plots.unshare_text_caches()
    plain = _saved(_math_panels, fmt, dpi)
    plots.share_text_caches()
    first = _saved(_math_panels, fmt, dpi)
    again = _saved(_math_panels, fmt, dpi)  # every parse and metric a hit of the first figure
    stats = plots.text_cache_stats()
    assert stats["mathtext"]["hits"] > 0 and stats["metrics"]["hits"] > 0
    assert first == plain
    assert again == plain


def test_hits_across_dpi_and_formats_change_no_byte(shared):
    """One warm cache for every format and dpi in turn, as a job's figures use it."""
    plots.unshare_text_caches()
    plain = {case: _saved(_math_panels, *case) for case in CASES}
    plots.share_text_caches()
    for case in CASES + CASES[::-1]:
        assert _saved(_math_panels, *case) == plain[case], case


def test_memoised_thesis_layout_has_the_bytes_of_plain_tight_layout(shared, tmp_path):
    """plots.tight_layout and plots.finished memoise the passes: save_figure gives matplotlib's bytes."""
    plots.unshare_text_caches()
    plain = {fmt: _saved(_plain_layout, fmt, 120) for fmt in ("png", "svg")}
    plots.share_text_caches()
    for _ in range(2):
        fig = plots.figure((6.4, 3.6))
        _thesis_layout(fig)
        png, svg = save_figure(fig, tmp_path / "fig.png")
        assert png.read_bytes() == plain["png"]
        assert svg.read_bytes() == plain["svg"]


def _key(output="raster", s=r"$\phi$", dpi=120, size=10.0, fontset="dejavusans", flags=0):
    prop = FontProperties(size=size, math_fontfamily=fontset)
    return plots._parse_key(output, s, dpi, prop, True, flags)


def test_parse_keys_that_must_differ_do_differ(shared):
    base = _key()
    assert _key() == base  # the same parse, whichever parser asks
    others = [
        _key(dpi=72),
        _key(size=9.0),
        _key(fontset="cm"),
        _key(output="vector"),
        _key(s=r"$\psi$"),
        _key(flags=8),
    ]
    assert all(k != base for k in others)
    assert len(set(others)) == len(others)
    with matplotlib.rc_context({"mathtext.fallback": "stix"}):
        assert _key() != base
    with matplotlib.rc_context({"text.hinting": "no_hinting"}):
        assert _key() != base
    assert _key() == base  # the rcParams back: the same key again


def test_metric_renderer_keys_differ_by_kind_and_resolution(shared):
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.backends.backend_mixed import MixedModeRenderer
    from matplotlib.backends.backend_svg import RendererSVG

    agg120, agg72 = RendererAgg(10, 10, 120), RendererAgg(10, 10, 72)
    fig = Figure(figsize=(1, 1))
    svg = MixedModeRenderer(fig, 1, 1, 72, RendererSVG(72, 72, io.StringIO(), image_dpi=72))
    keys = [plots._metrics_renderer(r) for r in (agg120, agg72, svg)]
    assert None not in keys and len(set(keys)) == 3
    assert plots._metrics_renderer(RendererSVG(72, 72, io.StringIO())) is None  # not as savefig wraps it: matplotlib's
    svg.start_rasterizing()  # a rasterised artist: left to matplotlib's own cache
    assert plots._metrics_renderer(svg) is None


def test_metrics_agree_with_each_renderer_and_differ_between_them(shared):
    """The shared metrics of a string are the renderer's own, for each kind and dpi asked in turn."""
    import matplotlib.text as mtext
    from matplotlib.backends.backend_agg import RendererAgg

    prop = FontProperties(size=10)
    for dpi in (72, 120, 72, 120):
        renderer = RendererAgg(10, 10, dpi)
        for text, ismath in (("stall cell", False), (r"$\delta\phi$", True)):
            got = mtext._get_text_metrics_with_cache(renderer, text, prop, ismath, dpi)
            assert got == renderer.get_text_width_height_descent(text, prop.copy(), ismath)
    a = mtext._get_text_metrics_with_cache(RendererAgg(10, 10, 72), "stall cell", prop, False, 72)
    b = mtext._get_text_metrics_with_cache(RendererAgg(10, 10, 120), "stall cell", prop, False, 120)
    assert a != b


def test_caches_keep_no_renderer_alive(shared):
    from matplotlib.backends.backend_agg import RendererAgg

    fig = Figure(figsize=(2, 1))
    fig.text(0.5, 0.5, r"$\phi$ and text")
    renderer = RendererAgg(200, 100, 100)
    fig.draw(renderer)
    ref = weakref.ref(renderer)
    assert plots.text_cache_stats()["metrics"]["entries"] > 0
    del fig, renderer  # the text keeps its last renderer: the figure goes too, as at the end of a figure's save
    gc.collect()
    assert ref() is None


def test_lru_keeps_at_most_its_size_dropping_the_least_recently_used():
    cache = plots._LRU(3)
    for k in "abc":
        cache.get(k, lambda k=k: k.upper())
    assert cache.get("a", lambda: "never") == "A"  # a hit: now the most recent
    cache.get("d", lambda: "D")  # full: b, the least recently used, goes
    assert list(cache.data) == ["c", "a", "d"]
    assert (cache.hits, cache.misses) == (1, 4)


def test_installed_by_the_first_figure_not_at_import():
    code = (
        "import sys\n"
        "import analysis.report.plots as plots\n"
        "import analysis.model.figures, analysis.sysid.figures, analysis.rig.figures\n"
        "assert not plots._SHARED\n"
        "from matplotlib.mathtext import MathTextParser\n"
        "assert hasattr(MathTextParser._parse_cached, '__wrapped__')\n"
        "plots.figure((1, 1))\n"
        "assert MathTextParser._parse_cached is plots._shared_parse\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
