"""Workflow throughput: wall time, jobs, CPU per stage and the fixed cost of one job (issue 11).

Runs a campaign's workflow in a scratch copy of the checkout (the tracked files only) and reports

* the wall time of ``snakemake -j N`` and of ``snakemake -n`` (parse + DAG),
* the number of jobs per rule (from Snakemake's own job table),
* the sum of per-job CPU time (``cpu_time`` column) and wall time (``s``) from every ``benchmark:`` file, by stage,
  and the true CPU of the whole run (``process_cpu_s``: every process Snakemake started, and Snakemake itself;
  the benchmark files' ``cpu_time`` undercounts long jobs, see :func:`children_cpu_s`), and each rule family's
  jobs and wall time from Snakemake's log (``job_wall``: with as many cores as jobs, the honest per-stage cost),
* the fixed cost of one job: a Python process importing what a job imports before any science
  (``python -c 'import …'``, timed over repeats) — compared with the science per job — and the start of a job
  forked from the warm job server (:mod:`analysis.jobserver`; ``--jobserver off`` runs every job as a plain
  process, as the SLURM profile's resources must be measured: a served job's ``benchmark:`` file sees only the
  small client process),
* optionally, the incremental case: change one forced run's raw file (its bytes; a touch alone re-runs nothing), dry-run list and wall time of the rerun.

Usage (from the checkout, after ``make`` has installed the venv)::

    .venv/bin/python benchmarks/bench_workflow.py --campaign ci --jobs 2 [--touch-forced] [--keep DIR]
    .venv/bin/python benchmarks/bench_workflow.py --campaign thesis --jobs 2      # the default full rebuild

A ``--keep DIR`` that already holds a ``Snakefile`` is run as it is, e.g. another commit's tree
(``git archive REV | tar -x -C DIR; git rev-parse --short REV > DIR/COMMIT``); the result's ``commit`` is
``DIR/COMMIT``, which the script writes when it makes the copy itself (HEAD, ``+changes`` for uncommitted edits).

The result is printed and written as JSON to ``benchmarks/results/workflow/<campaign>.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from checkout_copy import copy_checkout  # noqa: E402  (the one copy of a checkout)

BIN = Path(sys.executable).parent
SNAKEMAKE = BIN / "snakemake"

# what a job process imports before its science, from the lightest to the heaviest entry point
IMPORT_PROBES = {
    "python": "pass",
    "numpy+h5py": "import numpy, h5py",
    "scipy.signal": "import numpy, h5py, scipy.signal",
    "analysis.processing.stages": "import analysis.processing.stages",
    "snakemake.script": "import snakemake.script",
    "matplotlib": "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot",
}


JOBSERVER = {"STALLSCOPE_JOBSERVER": "1", "STALLSCOPE_JOBSERVER_IDLE": "30"}


def _env() -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1", **JOBSERVER)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def snakemake(work: Path, *args: str) -> tuple[float, subprocess.CompletedProcess]:
    """Run ``snakemake *args`` in ``work``: (wall s, the completed process). The process's ``own_cpu_s`` is the CPU of
    the Snakemake process itself, not of its jobs (its scheduling, bookkeeping and ``benchmark:`` sampling): the user +
    system time of ``/proc/<pid>/stat``, read every 0.2 s until it exits (the last 0.2 s may be missed)."""
    t0 = time.perf_counter()
    with subprocess.Popen(
        [str(SNAKEMAKE), *args], cwd=work, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    ) as popen:
        own = [0.0]
        watch = threading.Thread(target=_watch_own_cpu, args=(popen, own), daemon=True)
        watch.start()
        stdout, stderr = popen.communicate()
        watch.join()
    proc = subprocess.CompletedProcess(popen.args, popen.returncode, stdout, stderr)
    proc.own_cpu_s = own[0]
    return time.perf_counter() - t0, proc


def _watch_own_cpu(popen: subprocess.Popen, own: list) -> None:
    """Keep ``own[0]`` at the CPU seconds (user + system, its threads, not its children) of ``popen`` until it ends."""
    tick = os.sysconf("SC_CLK_TCK")
    stat = Path(f"/proc/{popen.pid}/stat")
    while popen.poll() is None:
        try:
            fields = stat.read_text().rpartition(")")[2].split()
            own[0] = (int(fields[11]) + int(fields[12])) / tick  # utime, stime (fields 14 and 15 of proc(5))
        except (OSError, ValueError, IndexError):
            pass
        time.sleep(0.2)


def adopt_orphans() -> None:
    """Make this process the subreaper of its descendants (Linux ``prctl(PR_SET_CHILD_SUBREAPER)``): the job server
    that the first job starts in the background becomes our child when that job ends, so its CPU (and its jobs')
    is counted by :func:`children_cpu_s` once :func:`reap_orphans` has waited for it."""
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def reap_orphans() -> float:
    """Wait for every descendant left (the job server exits ``STALLSCOPE_JOBSERVER_IDLE`` s after its last job);
    return the seconds waited."""
    t0 = time.perf_counter()
    while True:
        try:
            os.waitpid(-1, 0)
        except ChildProcessError:
            return time.perf_counter() - t0


def children_cpu_s() -> float:
    """User + system CPU of every finished descendant of this process, in s (``getrusage(RUSAGE_CHILDREN)``).

    Unlike the ``cpu_time`` column of Snakemake's ``benchmark:`` files, this misses nothing: Snakemake samples
    a job's processes every 0.5 s for its first 15 s and then every 30 s, so a long job loses up to 30 s of CPU
    after its last sample, and a short child process can fall between two samples.
    """
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def job_counts(log_text: str) -> dict[str, int]:
    """Jobs per rule from Snakemake's ``Job stats`` table (a dry run or a real one)."""
    counts: dict[str, int] = {}
    in_table = False
    for line in log_text.splitlines():
        if line.startswith("job") and "count" in line:
            in_table = True
            continue
        if in_table:
            m = re.match(r"^(\S+)\s+(\d+)$", line.strip())
            if m and m.group(1) != "total":
                counts[m.group(1)] = int(m.group(2))
            elif m and m.group(1) == "total":
                break
    return counts


def benchmark_table(work: Path) -> dict[str, dict]:
    """Sum of ``cpu_time`` and ``s`` per stage over every benchmark TSV written in the scratch copy."""
    stages: dict[str, dict] = defaultdict(lambda: {"files": 0, "cpu_s": 0.0, "wall_s": 0.0, "max_rss_MB": 0.0})
    for tsv in list(work.glob("benchmarks/results/**/*.tsv")) + list(work.glob("logs/**/*.tsv")):
        rel = tsv.relative_to(work).parts
        stage = "/".join(p for p in rel[:-1] if p not in ("benchmarks", "results", "logs"))
        stage = stage.split("/")[0] + ("/" + rel[-1].split("_")[0].removesuffix(".tsv") if "processing" in rel else "")
        with open(tsv, newline="") as fh:
            for row in csv.DictReader(fh, delimiter="\t"):
                s = stages[stage]
                s["files"] += 1
                s["cpu_s"] += float(row.get("cpu_time") or 0.0)
                s["wall_s"] += float(row.get("s") or 0.0)
                s["max_rss_MB"] = max(s["max_rss_MB"], float(row.get("max_rss") or 0.0))
    return dict(stages)


def job_wall_table(log_path: Path) -> dict[str, dict]:
    """Jobs and their wall time (s, start to ``Finished``, 1 s resolution) per rule family from Snakemake's log.

    The rule family is the rule name up to its batch/set suffix (``processing_batch``, ``simulate_batch``,
    ``sysid_fit_opset``, ...). On a machine with as many cores as jobs, a job's wall is its CPU plus its start-up
    and Snakemake's own handling, which the benchmark files do not see; their sum over both cores is the run's wall.
    """
    stamp = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]")
    start: dict[int, tuple[str, float]] = {}
    end: dict[int, float] = {}
    ts, rule = 0.0, None
    for line in log_path.read_text().splitlines():
        if m := stamp.match(line):
            ts = time.mktime(time.strptime(" ".join(m.group(1).split()), "%a %b %d %H:%M:%S %Y"))
        elif m := re.match(r"^(?:local)?rule (\S+):", line):
            rule = m.group(1)
        elif (m := re.match(r"^\s+jobid: (\d+)", line)) and rule:
            start[int(m.group(1))], rule = (rule, ts), None
        elif m := re.match(r"^Finished jobid: (\d+)", line):
            end[int(m.group(1))] = ts
    table: dict[str, dict] = defaultdict(lambda: {"jobs": 0, "wall_s": 0.0})
    for job, (name, t0) in start.items():
        family = "_".join(name.split("_")[:2]) if "__" in name else name  # processing_batch_<batch>__00
        table[family]["jobs"] += 1
        table[family]["wall_s"] += end.get(job, t0) - t0
    return dict(sorted(table.items(), key=lambda kv: -kv[1]["wall_s"]))


def import_cost(repeats: int = 5) -> dict[str, float]:
    """Median wall time (s) of a fresh Python process importing each probe."""
    costs = {}
    for name, code in IMPORT_PROBES.items():
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], env=_env(), check=True, cwd=ROOT)
            times.append(time.perf_counter() - t0)
        costs[name] = sorted(times)[len(times) // 2]
    return costs


def served_job_start(work: Path, repeats: int = 5) -> float | None:
    """Median wall time (s) of a job forked from a warm server: ``python -m analysis.jobs`` with wrong arguments
    (the runner's usage message, status 2) — client start, connection, fork, exit; ``None`` with the server off."""
    if JOBSERVER["STALLSCOPE_JOBSERVER"] == "0":
        return None
    import socket

    from analysis import jobserver

    cmd = [sys.executable, "-m", "analysis.jobs", "analysis.report.steps:report_index"]
    for _ in range(2):  # no server yet: the second plain job starts one
        subprocess.run(cmd, env=_env(), cwd=work, capture_output=True)
    key = subprocess.run(
        [sys.executable, "-m", "analysis.jobserver", "key"], env=_env(), cwd=work, capture_output=True, text=True
    ).stdout.strip()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as probe:
            if probe.connect_ex(jobserver._address(key)) == 0:
                break
        time.sleep(0.5)
    else:
        return None
    subprocess.run(cmd, env=_env(), cwd=work, capture_output=True)  # waits while the server still imports
    times: list[float] = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, env=_env(), cwd=work, capture_output=True)
        times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2]


def forced_raw_file(work: Path, campaign: str) -> Path:
    sheet = work / "data" / "simulated" / campaign / "raw" / "runs.tsv"
    with open(sheet, newline="") as fh:
        rows = [r for r in csv.DictReader(fh, delimiter="\t") if r["kind"] == "forced"]
    run = rows[len(rows) // 2]["run_id"]
    # a simulated run's batch depends on its manifest, which the simulator writes last (processing_common.smk)
    return work / "data" / "simulated" / campaign / "raw" / run / "manifest.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="ci")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--touch-forced", action="store_true", help="also measure the rerun after changing one raw file")
    ap.add_argument("--keep", type=Path, help="scratch folder to use and keep (default: a temporary one)")
    ap.add_argument("--out", type=Path, help="JSON result (default benchmarks/results/workflow/<campaign>.json)")
    ap.add_argument("--jobserver", choices=("on", "off"), default="on", help="jobs forked from the warm job server")
    args = ap.parse_args(argv)
    JOBSERVER["STALLSCOPE_JOBSERVER"] = "1" if args.jobserver == "on" else "0"
    adopt_orphans()

    work = args.keep or Path(tempfile.mkdtemp(prefix="stallscope-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    if not (work / "Snakefile").exists():
        copy_checkout(work)
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
        dirty = subprocess.run(["git", "diff", "--quiet", "HEAD"], cwd=ROOT).returncode != 0
        (work / "COMMIT").write_text(head.stdout.strip() + ("+changes" if dirty else "") + "\n")
    cfg = ["--config", f"campaign={{kind: simulated, name: {args.campaign}}}"]
    result: dict = {
        "campaign": args.campaign,
        "jobs_option": args.jobs,
        "cores": os.cpu_count(),
        "jobserver": args.jobserver,
        # the code measured: the folder's COMMIT (written when this script made the copy, or by whoever made the
        # folder, e.g. `git archive REV` + `git rev-parse --short REV > DIR/COMMIT`), not this checkout's HEAD
        "commit": (work / "COMMIT").read_text().strip() if (work / "COMMIT").exists() else "unknown (a given folder)",
    }

    t_dry, dry = snakemake(work, "-n", "-j", str(args.jobs), "--quiet", "rules", *cfg)
    if dry.returncode:
        print(dry.stderr[-3000:], file=sys.stderr)
        return 1
    result["dry_run_s"] = round(t_dry, 2)
    result["jobs"] = job_counts(dry.stdout + dry.stderr)
    result["n_jobs"] = sum(result["jobs"].values())

    cpu0 = children_cpu_s()
    t_run, run = snakemake(work, "-j", str(args.jobs), *cfg)
    reap_orphans()  # the job server, when it has idled out: its CPU and its jobs' count too
    result["process_cpu_s"] = round(children_cpu_s() - cpu0, 1)
    if run.returncode:
        print(run.stderr[-5000:], file=sys.stderr)
        return 1
    result["wall_s"] = round(t_run, 1)
    result["snakemake_cpu_s"] = round(run.own_cpu_s, 1)  # Snakemake's own share of process_cpu_s
    result["stages"] = benchmark_table(work)
    logs = sorted((work / ".snakemake" / "log").glob("*.snakemake.log"), key=lambda f: f.stat().st_size)
    if logs:
        result["job_wall"] = job_wall_table(logs[-1])
        result["job_wall_sum_s"] = round(sum(v["wall_s"] for v in result["job_wall"].values()), 1)
    result["benchmark_cpu_s"] = round(sum(s["cpu_s"] for s in result["stages"].values()), 1)
    result["import_cost_s"] = {k: round(v, 3) for k, v in import_cost().items()}
    served = served_job_start(work)
    result["served_job_start_s"] = None if served is None else round(served, 3)
    reap_orphans()  # the rerun below starts with no server, as a later session would

    if args.touch_forced:
        raw = forced_raw_file(work, args.campaign)
        # a change of content (Snakemake 9 does not re-run a job whose input was only touched: it compares the
        # checksums of inputs up to 1 MB); a comment line changes no setting of the run
        raw.write_bytes(raw.read_bytes() + b"# changed by bench_workflow --touch-forced\n")
        t_dry2, dry2 = snakemake(work, "-n", "-j", str(args.jobs), "--quiet", "rules", *cfg)
        touched = job_counts(dry2.stdout + dry2.stderr)
        t_re, re_run = snakemake(work, "-j", str(args.jobs), *cfg)
        reap_orphans()
        result["touch"] = {
            "file": str(raw.relative_to(work)),
            "jobs": touched,
            "n_jobs": sum(touched.values()),
            "rerun_wall_s": round(t_re, 1),
            "ok": re_run.returncode == 0,
        }

    out = args.out or ROOT / "benchmarks" / "results" / "workflow" / f"{args.campaign}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    if not args.keep:
        print(f"scratch: {work}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
