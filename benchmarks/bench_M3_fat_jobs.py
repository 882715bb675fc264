"""Cold CPU (user + sys, imports included) of every model and control job of a workflow folder, one job at a time
(issue 11): the jobs Snakemake would run for the model and control products, forced, run as Snakemake runs them
(``python -m analysis.jobs <step> <spec> --log <log>``, in the folder), each timed with the children's rusage.

Run inside a copy of a complete workflow folder (e.g. a ``ci`` run: the Table 5.2 job reads the campaign's stall
runs), never in a folder whose products must stay as they are — the jobs rewrite them::

    cd /tmp/copy_of_a_ci_run && /work/main/.venv/bin/python /work/main/benchmarks/bench_M3_fat_jobs.py [campaign]

Prints one line per job (CPU s, wall s) and the totals of the model and control stages. The fat jobs' logs name
each part's CPU (``<part>: <n> outputs, <s> s CPU``), the warm cost of each product.
"""

import os
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

PYTHON = sys.executable
SNAKEMAKE = shutil.which("snakemake", path=str(Path(PYTHON).parent)) or "snakemake"


def _rules(config: str) -> list[str]:
    out = subprocess.run([SNAKEMAKE, "--list-rules", "--config", config], capture_output=True, text=True, check=True)
    return [r for r in out.stdout.split() if re.match(r"(model|control)_", r) and "_report_copy_" not in r]


def _commands(config: str, rules: list[str]) -> dict[str, str]:
    """rule -> shell command of its job, from a forced dry run of the rules."""
    dry = subprocess.run(
        [SNAKEMAKE, "-n", "-p", "-j1", "--forcerun", *rules, "--config", config],  # the default target
        capture_output=True,
        text=True,
        check=True,
    )
    cmds = {}
    for block in re.split(r"\n(?=(?:local)?rule )", dry.stdout + dry.stderr):
        m = re.match(r"(?:local)?rule (\S+):", block)
        c = m and re.search(r"Shell command: (python -m analysis\.jobs .*)", block)
        if c and m.group(1) in rules:
            cmds[m.group(1)] = c.group(1).replace("python", PYTHON, 1)
    return cmds


def main(campaign: str = "ci") -> None:
    config = f"campaign={{kind: simulated, name: {campaign}}}"
    rules = _rules(config)
    cmds = _commands(config, rules)
    order = sorted(cmds, key=lambda r: (r != "model_stall_points", r == "model_thesis_comparison", r))
    totals: dict[str, list[float]] = {}
    print(f"{'job':32s} {'CPU s':>7s} {'wall s':>7s}")
    for rule in order:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmds[rule], shell=True, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        wall = time.perf_counter() - t0
        print(f"{rule:32s} {cpu:7.2f} {wall:7.2f}")
        stage = totals.setdefault(rule.split("_")[0], [0.0, 0.0, 0])
        stage[0] += cpu
        stage[1] += wall
        stage[2] += 1
    for stage, (cpu, wall, n) in totals.items():
        print(f"{stage + ' (' + str(n) + ' jobs)':32s} {cpu:7.2f} {wall:7.2f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
