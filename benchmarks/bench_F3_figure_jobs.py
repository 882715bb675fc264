"""CPU time of each figure of a processing campaign-figure job, and of its saves (warm: imports paid first).

Run inside a workflow folder (a complete ``ci`` or ``thesis`` run, or a scratch copy with its ``data/`` and
``.snakemake/stallscope/specs/``) with the job's step and its spec, as ``snakemake -n -p`` prints them::

    python benchmarks/bench_F3_figure_jobs.py processing_figures_transfer @.snakemake/stallscope/specs/<sha>.json

Each figure function of :mod:`analysis.processing.figures` and each ``save_figure`` of the step is timed
(``time.process_time``: user + sys of this process); the figures are written where the spec says, so run it in a
copy. Reference (thesis, 2-core machine under load, user + sys): ``processing_figures_transfer`` 22.6 s warm at
c9fe7ce, of which saves 19 s; cold job 31-34 s before freeze_ticks / panel_title / plots.tight_layout, 26-27 s after.
"""

import functools
import json
import os
import sys
import time

sys.path.insert(0, os.getcwd())


def main(step: str, spec_arg: str) -> None:
    """Time the figure functions and saves of ``analysis.processing.steps.<step>`` on the job of ``spec_arg``.

    Parameters
    ----------
    step : str
        The step, e.g. ``processing_figures_transfer``.
    spec_arg : str
        The job's spec: ``@<file>`` or the JSON itself.
    """
    t0 = time.process_time()
    import matplotlib.figure  # noqa: F401  (imports paid before the timing)

    import analysis.jobs as jobs
    import analysis.processing.figures as figures
    import analysis.processing.steps as steps
    from analysis.processing import model_overlay  # noqa: F401

    print(f"imports {time.process_time() - t0:6.2f} s")
    spent: dict = {}

    def timed(module, name):
        func = getattr(module, name)

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            t = time.process_time()
            out = func(*args, **kwargs)
            key = f"save {os.path.basename(str(args[1]))}" if name == "save_figure" else name
            spent[key] = spent.get(key, 0.0) + time.process_time() - t
            return out

        setattr(module, name, wrapper)

    for name in figures.__all__:
        timed(figures, name)
    timed(steps, "save_figure")
    spec = json.loads(open(spec_arg[1:]).read() if spec_arg.startswith("@") else spec_arg)
    t = time.process_time()
    getattr(steps, step)(jobs.Job.from_spec(spec))
    total = time.process_time() - t
    for key, value in spent.items():
        print(f"{key:34s} {value:6.2f} s")
    print(f"step {total:6.2f} s (saves {sum(v for k, v in spent.items() if k.startswith('save ')):.2f} s)")


if __name__ == "__main__":
    main(*sys.argv[1:3])
