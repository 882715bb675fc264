"""The warm job server (analysis.jobserver): a job forked from it behaves as the same job in a fresh process.

Each check runs a real workflow step (``simulate_run_sheet``: validate a run sheet, write it to the raw folder) as
``python -m analysis.jobs`` twice — once in a plain process (``STALLSCOPE_JOBSERVER=0``), once through a server
private to this test module (a unique ``STALLSCOPE_TEST_TAG`` in the environment gives it its own key) — and
compares what a caller sees: the output file's bytes, the exit status, the error message. The server's own log
says which jobs it ran, so the test knows the second run did not fall back to a plain process.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from analysis import jobserver

ROOT = Path(__file__).resolve().parents[1]
SHEET = ROOT / "config" / "campaigns" / "ci.tsv"
TARGET = "analysis.rig.steps:simulate_run_sheet"
pytestmark = pytest.mark.skipif(not jobserver.enabled({}), reason="the job server needs Linux (abstract sockets)")


def _spec(sheet: str, out: str) -> str:
    return json.dumps({"name": "", "input": {"sheet": sheet}, "output": {"_0": out}, "params": {}, "log": None})


def _job(cwd: Path, env: dict, spec: str, log: str = "job.log", **kwargs) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "analysis.jobs", TARGET, spec, "--log", log]
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300, **kwargs)


def _private(work: Path, **settings: str) -> tuple[dict, str]:
    """(environment, server key) of a server private to one test: the run sheet copied into ``work``, a unique
    ``STALLSCOPE_TEST_TAG`` (part of the key), ``TMPDIR`` (the server's log) in ``work``, ``settings`` added."""
    shutil.copy(SHEET, work / "sheet.tsv")
    env = dict(os.environ, TMPDIR=str(work), STALLSCOPE_TEST_TAG=uuid.uuid4().hex, **settings)
    env.pop("STALLSCOPE_JOBSERVER", None)
    env.pop("SLURM_JOB_ID", None)
    key = subprocess.run(
        [sys.executable, "-m", "analysis.jobserver", "key"], cwd=work, env=env, capture_output=True, text=True
    ).stdout.strip()
    return env, key


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(work folder, environment, server log) of a running server private to this module."""
    work = tmp_path_factory.mktemp("jobserver")
    env, key = _private(work, STALLSCOPE_JOBSERVER_IDLE="30")
    for n in range(2):  # no server yet: each runs itself; the second starts one
        plain = _job(work, env, _spec("sheet.tsv", f"first{n}/runs.tsv"))
        assert plain.returncode == 0, plain.stderr
    log = work / f"stallscope-jobserver-{os.getuid()}-{key[:12]}.log"
    deadline = time.monotonic() + 120
    while "imports done" not in (log.read_text() if log.exists() else ""):
        assert time.monotonic() < deadline, f"no job server came up (log {log})"
        time.sleep(0.5)
    return work, env, log


def _served_lines(log: Path) -> list[str]:
    return [line for line in log.read_text().splitlines() if line.startswith("job ") and TARGET in line]


def test_served_job_writes_the_same_bytes_as_a_plain_process(served):
    work, env, log = served
    before = len(_served_lines(log))
    plain = _job(work, {**env, "STALLSCOPE_JOBSERVER": "0"}, _spec("sheet.tsv", "plain/runs.tsv"), "plain.log")
    warm = _job(work, env, _spec("sheet.tsv", "warm/runs.tsv"), "warm.log")
    assert (plain.returncode, warm.returncode) == (0, 0), (plain.stderr, warm.stderr)
    lines = _served_lines(log)
    assert len(lines) == before + 1 and lines[-1].endswith("s CPU") and "status 0" in lines[-1]
    assert (work / "warm" / "runs.tsv").read_bytes() == (work / "plain" / "runs.tsv").read_bytes()
    assert (work / "warm" / "runs.tsv").read_bytes() == SHEET.read_bytes()  # the step copies a valid sheet
    # the job's own log and its progress lines on the terminal, as a plain process writes them
    assert "simulate_run_sheet: done" in (work / "warm.log").read_text()
    assert warm.stderr.splitlines()[0] == plain.stderr.splitlines()[0] == "simulate_run_sheet: start"


def test_served_job_fails_as_a_plain_process_does(served):
    work, env, log = served
    bad = work / "bad.tsv"
    bad.write_text("run_id\tkind\nonly-a-header-and-junk\n")
    plain = _job(work, {**env, "STALLSCOPE_JOBSERVER": "0"}, _spec("bad.tsv", "p/runs.tsv"), "p.log")
    warm = _job(work, env, _spec("bad.tsv", "w/runs.tsv"), "w.log")
    assert plain.returncode == warm.returncode == 1
    assert "status 1" in _served_lines(log)[-1]
    # the same error, naming the file, at the end of each log
    last = [Path(work, name).read_text().strip().splitlines()[-1] for name in ("p.log", "w.log")]
    assert last[0] == last[1] and "bad.tsv" in "".join(Path(work, "w.log").read_text())
    assert not (work / "w" / "runs.tsv").exists()
    usage = subprocess.run([sys.executable, "-m", "analysis.jobs", TARGET], cwd=work, env=env, capture_output=True)
    assert usage.returncode == 2  # wrong arguments: the usage status, from the server too


def test_cancelled_client_ends_its_job(served):
    work, env, log = served
    fifo = work / "never.tsv"
    os.mkfifo(fifo)  # nobody writes it: the job blocks opening it until it is killed
    client = subprocess.Popen(
        [sys.executable, "-m", "analysis.jobs", TARGET, _spec("never.tsv", "c/runs.tsv"), "--log", "c.log"],
        cwd=work,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while "simulate_run_sheet: start" not in (Path(work, "c.log").read_text() if Path(work, "c.log").exists() else ""):
        assert time.monotonic() < deadline and client.poll() is None, "the job did not start"
        time.sleep(0.2)
    client.send_signal(signal.SIGTERM)  # as Snakemake cancels a job
    client.wait(timeout=30)
    deadline = time.monotonic() + 30
    while not any("cancelled" in line for line in _served_lines(log)):  # (the first job of its worker's server)
        assert time.monotonic() < deadline, "the server did not end the cancelled job"
        time.sleep(0.2)


def test_switched_off_on_request_and_on_a_cluster_node():
    assert not jobserver.enabled({"STALLSCOPE_JOBSERVER": "0"})
    assert not jobserver.enabled({"STALLSCOPE_JOBSERVER": "off"})
    assert not jobserver.enabled({"SLURM_JOB_ID": "42"})


def test_key_follows_what_imports_depend_on():
    base = {"PATH": "/usr/bin", "OMP_NUM_THREADS": "1", "HOME": "/root"}
    key = jobserver.server_key(base)
    assert jobserver.server_key(dict(base, PATH="/bin")) == key  # read by subprocesses only: passed to the job
    assert jobserver.server_key(dict(base, STALLSCOPE_JOBSERVER_IDLE="5")) == key
    assert jobserver.server_key(dict(base, OMP_NUM_THREADS="2")) != key  # BLAS threads are set at import
    assert jobserver.server_key(dict(base, PYTHONHASHSEED="0")) != key
    assert jobserver.server_key(dict(base, MPLBACKEND="svg")) != key


def test_a_server_that_does_not_answer_is_left_and_the_job_runs_itself(tmp_path):
    """A server that took the connection but never answers (hung, or importing for longer than the wait) is left
    after ``STALLSCOPE_JOBSERVER_WAIT`` seconds: the job runs as a plain process and writes its output once."""
    import socket

    env, key = _private(tmp_path, STALLSCOPE_JOBSERVER_WAIT="2")
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as silent:
        silent.bind(jobserver._address(key))
        silent.listen(8)  # connections are queued, never accepted
        t0 = time.monotonic()
        job = _job(tmp_path, env, _spec("sheet.tsv", "out/runs.tsv"))
        waited = time.monotonic() - t0
    assert job.returncode == 0, job.stderr
    assert waited >= 2.0  # it did wait for the server first
    assert (tmp_path / "out" / "runs.tsv").read_bytes() == SHEET.read_bytes()


@pytest.mark.parametrize(
    ("argv", "local"),
    [
        (["/x/.venv/bin/snakemake", "-j2"], True),
        (["snakemake", "--cores", "2", "--config", "campaign={kind: simulated, name: ci}"], True),
        (["snakemake", "-c4", "reports/runs/r1/report.html"], True),
        (["snakemake", "--jobs=2", "-p"], True),
        (["snakemake", "-n", "-j2"], False),  # a dry run
        (["snakemake", "-pn", "-j2"], False),  # combined short options
        (["snakemake", "-j2", "--dry-run"], False),
        (["snakemake", "--lint"], False),
        (["snakemake", "-j2", "--touch"], False),
        (["snakemake", "-j2", "--summary"], False),
        (["snakemake", "-j2", "--executor", "slurm"], False),  # jobs on other nodes
        (["snakemake", "-j2", "--profile", "workflow/profiles/slurm"], False),
        (["snakemake"], False),  # no cores: Snakemake asks for them
        (["python", "-m", "pytest", "-j2"], False),  # not the snakemake command (the API, a test)
    ],
)
def test_which_command_lines_run_local_jobs(argv, local):
    assert jobserver.runs_local_jobs(argv, {}) is local
    assert not jobserver.runs_local_jobs(argv, {"SNAKEMAKE_PROFILE": "slurm"})


def _tiny_workflow(work: Path, command: str) -> None:
    """A one-rule workflow in ``work`` whose job runs ``command`` (writing ``out.txt``), prestarting the server at its
    parse as ``workflow/rules/common.smk`` does."""
    (work / "Snakefile").write_text(
        "import sys\n"
        "from analysis import jobserver\n"
        "if jobserver.runs_local_jobs(sys.argv):\n"
        "    jobserver.prestart()\n"
        "rule all:\n"
        "    output: 'out.txt'\n"
        f"    shell: {command!r}\n"
    )


def _snakemake(work: Path, env: dict) -> subprocess.CompletedProcess:
    cmd = [str(Path(sys.executable).parent / "snakemake"), "-j1", "--quiet", "all"]
    return subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)


def test_prestart_gives_its_server_the_environment_of_a_snakemake_job(tmp_path):
    """What the server imports under must be what Snakemake gives a job (the thread counts, the temporary folder):
    compared with the environment a job of a real Snakemake run sees."""
    dump = f"{sys.executable} -c 'import json, os; print(json.dumps(dict(os.environ)))' > {{output}}"
    _tiny_workflow(tmp_path, dump)
    env = dict(os.environ, TMPDIR=str(tmp_path), STALLSCOPE_JOBSERVER="0")  # the environment only: no server
    run = _snakemake(tmp_path, env)
    assert run.returncode == 0, run.stderr
    seen = json.loads((tmp_path / "out.txt").read_text())
    predicted = jobserver.snakemake_job_environ(env, tmpdir=str(tmp_path))

    def read_at_import(e):
        return {k: v for k, v in e.items() if k.startswith(jobserver._ENV_PREFIXES)}

    assert read_at_import(seen) == read_at_import(predicted)


def test_a_prestarted_server_serves_the_first_job_of_a_run(tmp_path):
    """A local Snakemake run starts the server at its parse: the run's first job is already served by it."""
    env, _ = _private(tmp_path, STALLSCOPE_JOBSERVER_IDLE="5")
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"  # `python`: this interpreter
    spec = _spec("sheet.tsv", "runs.tsv").replace("{", "{{").replace("}", "}}")  # literal braces in a shell: line
    # (the job starts a second after the parse, as after the DAG of a real campaign: the server has bound its socket)
    _tiny_workflow(
        tmp_path, f"sleep 1 && python -m analysis.jobs {TARGET} '{spec}' --log job.log && cp runs.tsv {{output}}"
    )
    run = _snakemake(tmp_path, env)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "out.txt").read_bytes() == SHEET.read_bytes()
    logs = list(tmp_path.glob("stallscope-jobserver-*.log"))
    assert len(logs) == 1  # the prestarted server, and no other
    assert any("simulate_run_sheet: status 0" in line for line in _served_lines(logs[0]))
