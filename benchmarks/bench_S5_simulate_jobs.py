"""Warm CPU time of the simulator's jobs (``simulate_batch``, ``simulate_truth_campaign``), two codes interleaved.

Run inside a workflow folder (a scratch copy of a complete ``ci`` run: the jobs overwrite their products there) with
a file of job command lines, one a line, as ``snakemake -n -p`` prints them after ``python -m analysis.jobs``::

    python benchmarks/bench_S5_simulate_jobs.py cmds.txt [pattern ...] [--code DIR ...] [--repeat N]

Each code (a folder holding ``analysis/``, default the working folder's) gets one interpreter that imports what
:func:`analysis.jobserver._preload` imports (as the warm job server does); every job then runs in a process forked
from it (the server's way) and prints its ``time.process_time`` (user + sys). With ``--repeat N`` the codes take
turns N times (the machine's load drifts) and the minimum per job and code is printed last.
"""

import os
import shlex
import subprocess
import sys
import time


def serve(code: str, lines: list[str]) -> None:
    """In a child interpreter: import as the job server does, then fork one process per job line and time it."""
    sys.path.insert(0, code)
    import analysis.jobs as jobs
    import analysis.jobserver as server

    server._preload()
    for line in lines:
        pid = os.fork()
        if pid == 0:
            argv = shlex.split(line)
            t0 = time.process_time()
            jobs.main(argv)
            label = argv[1] if argv[1].startswith("@") else argv[0].partition(":")[2]  # spec file, or the step
            print(f"{time.process_time() - t0:.3f}\t{argv[0]}\t{label}", flush=True)
            os._exit(0)
        os.waitpid(pid, 0)


def main(argv: list[str]) -> None:
    """Parse the arguments, run the codes in turn and print the times (s of CPU per job)."""
    if argv and argv[0] == "--serve":
        serve(argv[1], [ln for ln in open(argv[2]).read().splitlines() if ln.strip()])
        return
    codes, repeat, rest = [], 1, []
    it = iter(argv)
    for a in it:
        if a == "--code":
            codes.append(os.path.abspath(next(it)))
        elif a == "--repeat":
            repeat = int(next(it))
        else:
            rest.append(a)
    codes = codes or [os.getcwd()]
    cmds, patterns = rest[0], rest[1:]
    lines = [ln for ln in open(cmds).read().splitlines() if ln.strip() and "analysis.rig.steps:simulate" in ln]
    lines = [ln for ln in lines if not patterns or any(p in ln for p in patterns)]
    sel = os.path.abspath(cmds + ".S5_selected")
    with open(sel, "w") as f:
        f.write("\n".join(lines) + "\n")
    best = {}
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    for _ in range(repeat):
        for code in codes:
            out = subprocess.run(
                [sys.executable, __file__, "--serve", code, sel], env=env, capture_output=True, text=True
            ).stdout
            for row in out.splitlines():
                if row.count("\t") == 2 and row.split("\t")[0].replace(".", "").isdigit():
                    t, _, job = row.split("\t")
                    print(f"{code}\t{t} s\t{job}", flush=True)
                    best[code, job] = min(best.get((code, job), float("inf")), float(t))
    print("minimum over the repeats:")
    for (code, job), t in best.items():
        print(f"{t:8.2f} s  {job}  [{code}]")


if __name__ == "__main__":
    main(sys.argv[1:])
