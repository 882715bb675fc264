"""CPU spent in FreeType's glyph layout and in copying new ticks, in one warm figure job (with or without F6's shares).

Run inside a workflow folder (a complete ``ci`` or ``thesis`` run, or a scratch copy: the job's products are
rewritten) with the job's command line as ``snakemake -n -p`` prints it after ``python -m analysis.jobs``::

    python benchmarks/bench_F6_glyph_layouts.py [--plain] analysis.processing.steps:processing_figures_transfer \\
        @.snakemake/stallscope/specs/<sha>.json

The package's modules are imported first (as the warm job server does), then the job runs with each call of
``FT2Font._layout`` and ``Axis._copy_tick_props`` timed (``time.process_time``). ``--plain`` puts matplotlib's own
``RendererAgg.draw_text``, ``TextToPath.get_glyphs_with_font`` and ``Axis._copy_tick_props`` back
(:func:`analysis.report.plots.unshare_glyph_layouts`, :func:`~analysis.report.plots.unshare_tick_markers`).
Reference (ci, loaded 2-core machine, at 36222d5 = plain): processing_figures_transfer 1208 layouts 1.0 s, 616 tick
copies 0.29 s of 15.3 s; model_products 988 layouts 0.77 s, 358 tick copies 0.18 s of 27.6 s. Shared: 214 layouts
in processing_figures_transfer.
"""

import os
import sys
import time

sys.path.insert(0, os.getcwd())


def main(argv: list[str]) -> None:
    """Run the job of ``argv`` (``[--plain] <module>:<step> <spec>``) and print the timed calls.

    Parameters
    ----------
    argv : list of str
        ``--plain`` optionally, then the job's target and spec, as for ``python -m analysis.jobs``.
    """
    plain = argv[:1] == ["--plain"]
    argv = argv[1:] if plain else argv
    from matplotlib import ft2font
    from matplotlib.axis import Axis

    from analysis import jobserver

    jobserver._preload()
    import analysis.jobs as jobs
    from analysis.report import plots

    spent = {"FT2Font._layout": [0, 0.0], "Axis._copy_tick_props": [0, 0.0]}

    def timed(owner, name, key):
        func = getattr(owner, name)

        def wrapper(*args, **kwargs):
            t = time.process_time()
            out = func(*args, **kwargs)
            spent[key][0] += 1
            spent[key][1] += time.process_time() - t
            return out

        setattr(owner, name, wrapper)

    if plain:
        plots.share_glyph_layouts = plots.share_tick_markers = lambda: None  # kept off when the first figure is made
    timed(ft2font.FT2Font, "_layout", "FT2Font._layout")
    # plain: matplotlib's method on the class; shared: the module's function, installed on the class by the first figure
    timed(Axis if plain else plots, "_copy_tick_props", "Axis._copy_tick_props")
    t0 = time.process_time()
    jobs.main(argv)
    total = time.process_time() - t0
    for key, (n, t) in spent.items():
        print(f"{key:24s} {n:6d} calls {t:6.2f} s", file=sys.__stdout__)
    print(f"job {total:6.2f} s ({'plain' if plain else 'shared'})", file=sys.__stdout__)


if __name__ == "__main__":
    main(sys.argv[1:])
