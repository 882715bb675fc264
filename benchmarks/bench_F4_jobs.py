"""Warm CPU time of the processing stage's jobs (campaign-wide steps and per-run batches), imports paid first.

Run inside a workflow folder (a scratch copy of a complete ``ci`` run, since the jobs write their products) with a
file of job command lines, one a line, as ``snakemake -n -p`` prints them (``python -m analysis.jobs <target>
<spec> [--log FILE]``)::

    python benchmarks/bench_F4_jobs.py cmds.txt [filter] [--profile DIR]

Each job runs in a fresh interpreter: the imports of its step's modules, matplotlib's and a first figure's drawing
(PNG and SVG) are paid before the clock starts, as in a warm job server, then the step runs through
:func:`analysis.jobs.run` and ``time.process_time`` (user + sys) is printed. With ``--profile DIR`` each job writes
a pyinstrument HTML/text profile there (pyinstrument on ``PYTHONPATH``).

Reference (ci, 2-core machine under load): see the commit messages of the F4 slice.
"""

import json
import os
import shlex
import subprocess
import sys
import time

sys.path.insert(0, os.getcwd())

#: modules a warm job server has imported before a job (third-party stacks and the stage's own modules)
WARM_MODULES = (
    "h5py",
    "jinja2",
    "jsonschema",
    "scipy.optimize",
    "scipy.ndimage",
    "scipy.signal",
    "analysis.config",
    "analysis.model",
    "analysis.rigdata.truth",
    "analysis.report.render",
    "analysis.report.quicklook",
    "analysis.processing.figures",
    "analysis.processing.model_overlay",
    "analysis.processing.stages",
    "analysis.processing.recovery",
    "analysis.processing.run_report",
)


def warm_up(target: str) -> None:
    """Import the step's module and the figure stack, and draw and save one small figure (PNG and SVG).

    Parameters
    ----------
    target : str
        ``analysis.<module>:<function>``.
    """
    import importlib
    import io

    import matplotlib.figure

    importlib.import_module(target.partition(":")[0])
    for name in WARM_MODULES:
        importlib.import_module(name)
    fig = matplotlib.figure.Figure(figsize=(2, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1], label="x")
    ax.legend()
    for fmt in ("png", "svg"):
        fig.savefig(io.BytesIO(), format=fmt)


def one(target: str, spec_arg: str, log_file: str | None, profile: str | None) -> None:
    """Run one job warm and print its CPU time.

    Parameters
    ----------
    target : str
        The step, ``analysis.<module>:<function>``.
    spec_arg : str
        The job spec, JSON or ``@<file>``.
    log_file : str or None
        The job's log file.
    profile : str or None
        Folder for a pyinstrument profile, or None.
    """
    import analysis.jobs as jobs

    warm_up(target)
    spec = jobs.read_spec(spec_arg)
    if log_file:
        spec["log"] = log_file
    spec["name"] = spec.get("name") or target.partition(":")[2]
    profiler = None
    if profile:
        from pyinstrument import Profiler

        profiler = Profiler(interval=0.002)
        profiler.start()
    t0 = time.process_time()
    jobs.run(target, spec)
    cpu = time.process_time() - t0
    if profiler is not None:
        profiler.stop()
        base = os.path.join(profile, spec["name"] + "_" + str(abs(hash(spec_arg)) % 10000))
        with open(base + ".txt", "w") as fh:
            fh.write(profiler.output_text(unicode=False, color=False, show_all=False))
    print(json.dumps({"job": spec["name"], "cpu_s": round(cpu, 3)}))


def main(argv: list) -> None:
    """Run each job of the command file (optionally those containing ``filter``) in its own interpreter.

    Parameters
    ----------
    argv : list of str
        The command file, optionally a filter string and ``--profile DIR``.
    """
    profile = None
    if "--profile" in argv:
        i = argv.index("--profile")
        profile = argv[i + 1]
        os.makedirs(profile, exist_ok=True)
        argv = argv[:i] + argv[i + 2 :]
    cmds = [line.strip() for line in open(argv[0]) if line.strip()]
    if len(argv) > 1:
        cmds = [c for c in cmds if argv[1] in c]
    total = 0.0
    for cmd in cmds:
        words = shlex.split(cmd)
        target, spec_arg = words[3], words[4]
        log_file = words[6] if len(words) > 6 and words[5] == "--log" else ""
        args = [sys.executable, __file__, "--one", target, spec_arg, log_file, profile or ""]
        out = subprocess.run(args, capture_output=True, text=True)
        if out.returncode:
            print(out.stderr[-3000:])
            raise SystemExit(f"job failed: {cmd[:200]}")
        rec = json.loads(out.stdout.strip().splitlines()[-1])
        rec["target"] = target.partition(":")[2]
        total += rec["cpu_s"]
        print(f"{rec['cpu_s']:7.2f} s  {rec['target']:32s} {spec_arg[:60]}", flush=True)
    print(f"{total:7.2f} s  total of {len(cmds)} jobs")


if __name__ == "__main__":
    if sys.argv[1] == "--one":
        one(sys.argv[2], sys.argv[3], sys.argv[4] or None, sys.argv[5] or None)
    else:
        main(sys.argv[1:])
