"""Warm CPU of the three fat jobs of the model and control stages (``model_products``, ``control_products``,
``control_table_5_2``): each job's step run in this process after its imports (and matplotlib's first drawing) are
paid, as a warm job server runs it; per-part CPU from the parts' log lines.

Run inside a copy of a complete ``ci`` workflow folder (the jobs rewrite their products there), one job per
process (the control stage keeps its LQG designs per process)::

    cd /tmp/copy_of_a_ci_run && /work/main/.venv/bin/python /work/main/benchmarks/bench_M4_fat_jobs.py model_products

``PYTHONPATH`` chooses the code measured (e.g. an archive of another commit). Prints the job's CPU seconds
(user + sys of this process) and each part's.
"""

import logging
import os
import re
import subprocess
import sys
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

STEPS = {
    "model_products": "analysis.model.steps:model_products",
    "control_products": "analysis.control.steps:control_products",
    "control_table_5_2": "analysis.control.steps:control_lqg_products",
}


def _spec_file(rule: str) -> str:
    """The job's spec argument (``@...json``) from a forced dry run of the rule."""
    dry = subprocess.run(
        ["snakemake", "-n", "-p", "-j1", "--forcerun", rule, "--config", "campaign={kind: simulated, name: ci}"],
        capture_output=True,
        text=True,
        check=True,
    )
    m = re.search(rf"{STEPS[rule]} (@\S+)", dry.stdout + dry.stderr)
    if not m:
        raise SystemExit(f"no job of rule {rule} in the dry run")
    return m.group(1)


def main(rule: str, spec: str | None = None) -> None:
    import importlib

    from analysis import jobs
    from analysis.report.io import save_figure
    from analysis.report.plots import new_figure

    module, _, name = STEPS[rule].partition(":")
    step = getattr(importlib.import_module(module), name)
    fig, ax = new_figure(figsize=(2, 2))  # matplotlib's first drawing (fonts, caches), paid before timing
    ax.plot([0, 1], [0, 1])
    ax.set_title("$\\omega_r$")
    save_figure(fig, "/tmp/.bench_M4_warmup.png")
    parts = []

    class Parts(logging.Handler):
        def emit(self, record):
            m = re.match(r"(\w+): \d+ outputs, ([\d.]+) s CPU", record.getMessage())
            if m:
                parts.append((m.group(1), float(m.group(2))))

    logging.getLogger("stallscope.job").addHandler(Parts())
    logging.getLogger("stallscope.job").setLevel(logging.INFO)
    job_spec = jobs.read_spec(spec or _spec_file(rule))
    job_spec["log"] = []
    job = jobs.Job.from_spec(job_spec)
    t0 = time.process_time()
    step(job)
    total = time.process_time() - t0
    print(f"{rule} {total:.2f} s CPU: " + ", ".join(f"{p} {s:.2f}" for p, s in parts))


if __name__ == "__main__":
    main(*sys.argv[1:])
