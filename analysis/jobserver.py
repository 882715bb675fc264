"""The warm job server: workflow jobs forked from one process that has already imported the science (issue 11).

Every workflow job is ``python -m analysis.jobs <target> <spec>`` (:mod:`analysis.jobs`). Started from nothing,
such a job spends 1-3 s importing numpy, scipy, h5py, pandas, matplotlib and the package before its science —
most of a small job. This module removes that fixed cost without changing what a job runs:

* A local ``snakemake`` run starts the server when the workflow is parsed (:func:`prestart`, from
  ``workflow/rules/common.smk`` when :func:`runs_local_jobs` says the command line runs jobs here), in the
  environment Snakemake gives its jobs (:func:`snakemake_job_environ`): its imports overlap the building of the DAG.
  Otherwise a job that finds no server runs itself as before, and from the second such job of the same key on it
  also starts one (``python -m analysis.jobserver serve``): a lone job would not repay the server's imports. The
  server imports the package's modules and their libraries once, then listens on a Linux abstract Unix socket named
  after the *key* of its environment (:func:`server_key`).
* A later job (the *client*, which imports only the standard library) connects, sends its command line, working
  directory, environment and umask, and passes its stdin/stdout/stderr file descriptors; while the server is still
  importing, the job waits for it (up to ``STALLSCOPE_JOBSERVER_WAIT`` s, default 60, then it runs itself: the job
  and its descriptors go only to a server that has taken the connection, so it never runs twice). The server forks a supervisor, which forks the job: the job adopts the client's directory, environment, descriptors and
  arguments and calls :func:`analysis.jobs.main` — the same function a fresh process calls — in a process whose
  imports are done. The job's exit status (and its CPU time and peak memory) goes back to the client, which exits
  with it. Snakemake sees an ordinary process with the job's output, log and status.
* If the client dies (Snakemake cancels the job), the supervisor kills the job's process group.
* The key covers what the imported modules depend on: the interpreter, ``sys.path`` (but the working directory
  ``python -m`` puts first), the package's own files (path, size and mtime of each: editing the code starts a new
  server), the library folders' mtimes (an install changes them), and the environment variables that libraries
  read at import (``PYTHON*``, thread counts, ``MPL*``, ``TMPDIR``, locale, ...). A job whose key differs gets
  its own server; a server exits after ``STALLSCOPE_JOBSERVER_IDLE`` seconds (default 120) without a job.
* Off with ``STALLSCOPE_JOBSERVER=0``; off on a cluster node (``SLURM_JOB_ID`` set: each job may land on another
  node, and the scheduler measures the job's own processes); off where abstract sockets or ``pidfd`` are missing
  (not Linux).

A forked job starts from the same state as a fresh process that imported the same modules: nothing runs in the
server but imports, and each job gets its own copy of that state (fork). The imported objects are frozen out of the
garbage collector (``gc.freeze``), so a job's collections do not scan them. The random generators of numpy and
``random`` are re-seeded from the OS in each job, as in a fresh process.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import struct
import sys
import time

__all__ = [
    "enabled",
    "server_key",
    "run_in_server",
    "runs_local_jobs",
    "snakemake_job_environ",
    "prestart",
    "serve",
    "main",
]

_HEADER = struct.Struct("!I")
_ENV_PREFIXES = (
    "PYTHON",
    "OMP_",
    "OPENBLAS_",
    "MKL_",
    "GOTO_",
    "VECLIB_",
    "NUMEXPR_",
    "MPL",
    "MATPLOTLIB",
    "HDF5_",
    "TMP",
    "TEMP",
    "LC_",
    "LANG",
    "TZ",
    "HOME",
    "XDG_",
    "STALLSCOPE_",
)
_VOLATILE = {"STALLSCOPE_JOBSERVER_IDLE", "STALLSCOPE_JOBSERVER_WAIT"}


def enabled(environ=None) -> bool:
    """Whether jobs go through the warm server here: Linux, not switched off, not inside a SLURM job.

    Parameters
    ----------
    environ : mapping, optional
        The environment to judge (default ``os.environ``).

    Returns
    -------
    bool
    """
    environ = os.environ if environ is None else environ
    if environ.get("STALLSCOPE_JOBSERVER", "1").strip().lower() in ("0", "off", "no", "false"):
        return False
    if environ.get("SLURM_JOB_ID"):
        return False
    return sys.platform.startswith("linux") and hasattr(os, "pidfd_open") and hasattr(socket, "send_fds")


def _package_stamp(folder: str, h) -> None:
    """Feed the path, size and mtime of every file under the package ``folder`` (but ``__pycache__``) to ``h``."""
    stack = [folder]
    while stack:
        with os.scandir(stack.pop()) as entries:
            for entry in sorted(entries, key=lambda e: e.name):
                if entry.is_dir(follow_symlinks=False):
                    if entry.name != "__pycache__":
                        stack.append(entry.path)
                    continue
                st = entry.stat()
                h.update(f"{entry.path}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())


def server_key(environ=None) -> str:
    """The key of the server a job may use: a digest of what the server's imported modules depend on.

    Parameters
    ----------
    environ : mapping, optional
        The job's environment (default ``os.environ``).

    Returns
    -------
    str
        32 hex digits.
    """
    import analysis

    environ = os.environ if environ is None else environ
    h = hashlib.sha256()
    h.update(f"{sys.executable}\0{sys.version}\0{os.getuid()}\n".encode())
    package = os.path.dirname(os.path.abspath(analysis.__file__))
    for entry in sys.path[1:]:  # sys.path[0] is the working directory of `python -m`
        try:
            mtime = os.stat(entry).st_mtime_ns
        except OSError:
            mtime = -1
        h.update(f"path {entry}\0{mtime}\n".encode())
    for name in sorted(environ):
        if name.startswith(_ENV_PREFIXES) and name not in _VOLATILE:
            h.update(f"env {name}={environ[name]}\n".encode())
    _package_stamp(package, h)
    return h.hexdigest()[:32]


def _address(key: str) -> bytes:
    """The abstract socket name of the server of ``key``."""
    return f"\0stallscope-jobs-{os.getuid()}-{key}".encode()


def _recv_exactly(sock: socket.socket, n: int) -> bytes:
    """``n`` bytes from ``sock``; fewer only when the peer closed."""
    chunks, got = [], 0
    while got < n:
        chunk = sock.recv(n - got)
        if not chunk:
            break
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def _log_path(key: str) -> str:
    """The server log of ``key``, in the temporary folder (its existence also marks that a server was wanted)."""
    import tempfile

    return os.path.join(tempfile.gettempdir(), f"stallscope-jobserver-{os.getuid()}-{key[:12]}.log")


def _start_server(key: str) -> None:
    """Start the server of ``key`` in the background, detached (its own session, no descriptor of this job) — from the
    second job of ``key`` on that finds none (its log file, in the temporary folder, marks that one was wanted)."""
    import subprocess

    log = _log_path(key)
    try:
        if not os.path.exists(log):  # the first job of this key: a lone job would not repay the server's imports
            open(log, "ab").close()
            return
        with open(log, "ab") as fh:
            subprocess.Popen(
                [sys.executable, "-m", "analysis.jobserver", "serve", key],
                stdin=subprocess.DEVNULL,
                stdout=fh,
                stderr=fh,
                close_fds=True,
                start_new_session=True,
                cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),  # imports this package
            )
    except OSError:
        pass  # no server then: this job and the next run as plain processes


#: what Snakemake's local executor sets in the environment of a shell job (snakemake.shell): the thread counts of
#: the numerical libraries (the rule's threads: 1 unless a rule says otherwise) and the temporary folder (the job's
#: ``tmpdir`` resource: the system's temporary folder by default)
_SNAKEMAKE_THREAD_VARS = (
    "OMP_NUM_THREADS",
    "GOTO_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)
_SNAKEMAKE_TMP_VARS = ("TMPDIR", "TMP", "TEMPDIR", "TEMP")

#: options of the ``snakemake`` command line with which it runs no job here: a dry run, lint, touch, listings,
#: summaries, graphs, a report, unlocking or cleaning, help; or jobs elsewhere (an executor, a profile)
_NO_LOCAL_JOBS = frozenset(
    "--dry-run --dryrun --lint --touch --list --list-rules --list-target-rules --lt --summary --detailed-summary "
    "--dag --d3dag --rulegraph --filegraph --report --unlock --cleanup-metadata --cm --list-changes --lc "
    "--list-input-changes --li --list-params-changes --lp --list-code-changes --list-version-changes --lv "
    "--list-untracked --lu --delete-all-output --delete-temp-output --containerize --print-compilation "
    "--export-cwl --archive --generate-unit-tests --help --version --executor --profile --workflow-profile".split()
)
_NO_LOCAL_JOBS_SHORT = frozenset("nlSDthve")  # -n -l -S -D -t -h -v, and -e (executor)


def snakemake_job_environ(environ=None, tmpdir: str | None = None) -> dict[str, str]:
    """The environment Snakemake's local executor gives a one-thread shell job of a run started in ``environ``.

    Parameters
    ----------
    environ : mapping, optional
        The environment of the ``snakemake`` process (default ``os.environ``).
    tmpdir : str, optional
        Its temporary folder (default :func:`tempfile.gettempdir`, as Snakemake's default ``tmpdir`` resource).

    Returns
    -------
    dict
        ``environ`` with the thread counts set to 1 and ``TMPDIR`` (``TMP``, ``TEMPDIR``, ``TEMP``) to the system's
        temporary folder, as ``snakemake.shell`` sets them for each job (``tests/test_jobserver.py`` compares with
        a job of a real Snakemake run).
    """
    import tempfile

    env = dict(os.environ if environ is None else environ)
    env.update(dict.fromkeys(_SNAKEMAKE_THREAD_VARS, "1"))
    env.update(dict.fromkeys(_SNAKEMAKE_TMP_VARS, tempfile.gettempdir() if tmpdir is None else tmpdir))
    return env


def runs_local_jobs(argv: list[str], environ=None) -> bool:
    """Whether the ``snakemake`` command line ``argv`` runs jobs on this machine: a number of cores or jobs given, and
    no option of a dry run, lint, listing, summary, report, touch or cleaning, nor an executor or a profile.

    Parameters
    ----------
    argv : list of str
        The command line (``sys.argv`` of the ``snakemake`` process).
    environ : mapping, optional
        Its environment (default ``os.environ``): a profile named in ``SNAKEMAKE_PROFILE`` may send jobs elsewhere.

    Returns
    -------
    bool
        ``False`` when in doubt: then the jobs start the server themselves (:func:`run_in_server`).
    """
    environ = os.environ if environ is None else environ
    if not argv or os.path.basename(argv[0]) != "snakemake" or environ.get("SNAKEMAKE_PROFILE"):
        return False
    cores = False
    for arg in argv[1:]:
        name = arg.partition("=")[0]
        if name in _NO_LOCAL_JOBS:
            return False
        if name in ("-j", "--jobs", "-c", "--cores") or arg[:2] in ("-j", "-c") and arg[2:].isdigit():
            cores = True
        elif arg[:1] == "-" and arg[1:2] != "-" and arg[1:].isalpha() and _NO_LOCAL_JOBS_SHORT & set(arg[1:]):
            return False
    return cores


def prestart(environ=None) -> bool:
    """Start the server that the jobs of a local Snakemake run will use, ahead of them (from the workflow's parse:
    its imports then overlap Snakemake's building of the DAG, and the first jobs are served too).

    The server is ``python -m analysis.jobserver serve`` (``python`` as the jobs find it on the ``PATH``) in the
    environment of a job (:func:`snakemake_job_environ`), so it computes the key the jobs will compute; detached,
    its output in its log (:func:`_log_path`). One already serving that key makes it leave at once.

    Parameters
    ----------
    environ : mapping, optional
        The environment of the ``snakemake`` process (default ``os.environ``).

    Returns
    -------
    bool
        Whether a server was started (``False``: the server is off here, or ``python`` could not be started).
    """
    import subprocess

    env = snakemake_job_environ(environ)
    if not enabled(env):
        return False
    try:
        subprocess.Popen(
            ["python", "-m", "analysis.jobserver", "serve"],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            close_fds=True,
            start_new_session=True,
        )
    except OSError:
        return False
    return True


def run_in_server(argv: list[str], environ=None) -> int | None:
    """Run the job ``analysis.jobs`` ``argv`` in the warm server and return its exit status, or ``None`` when there
    is no server to run it (then one is started for the next job, and the caller runs the job itself).

    Parameters
    ----------
    argv : list of str
        The job's arguments (``sys.argv[1:]`` of ``python -m analysis.jobs``).
    environ : mapping, optional
        The job's environment (default ``os.environ``).

    Returns
    -------
    int or None
        The job's exit status (``128 + signal`` when it was killed by a signal); ``None``: not run.
    """
    environ = dict(os.environ if environ is None else environ)
    key = server_key(environ)
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(_address(key))
    except OSError:
        sock.close()
        _start_server(key)
        return None
    umask = os.umask(0o022)
    os.umask(umask)
    request = json.dumps({"argv": list(argv), "cwd": os.getcwd(), "env": environ, "umask": umask, "path": sys.path})
    data = request.encode()
    with sock:
        # a server still importing takes the job when its imports are done; one that does not take it in time (hung,
        # overloaded) is left, and the job runs here: the job and our descriptors go only to a server that took it
        sock.settimeout(float(environ.get("STALLSCOPE_JOBSERVER_WAIT", "60")))
        try:
            accepted = sock.recv(1) == b"A"
        except OSError:
            accepted = False
        if not accepted:
            return None
        sock.settimeout(None)
        socket.send_fds(sock, [_HEADER.pack(len(data))], [0, 1, 2])
        sock.sendall(data)
        reply = b""
        while chunk := sock.recv(65536):
            reply += chunk
    if not reply:
        print("stallscope job server: the job was lost (its supervisor ended without a status)", file=sys.stderr)
        return 1
    return int(json.loads(reply)["status"])


# ---------------------------------------------------------------------------------------------------- the server


def _preload() -> list[str]:
    """Import the package's modules and the libraries its jobs use; return the modules that failed to import."""
    import importlib
    import pkgutil
    import warnings

    import analysis

    failed = []
    names = ["numpy", "scipy.signal", "scipy.optimize", "scipy.integrate", "scipy.interpolate", "h5py", "pandas"]
    names += ["matplotlib.figure", "matplotlib.backends.backend_agg", "matplotlib.backends.backend_svg", "jinja2"]
    names += ["jsonschema"]  # the processing defaults of a run page, the config checks of a step
    names += sorted(m.name for m in pkgutil.walk_packages(analysis.__path__, "analysis.") if not m.ispkg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in names:
            if name in ("analysis.jobserver", "analysis.__main__"):
                continue
            try:
                importlib.import_module(name)
            except Exception:  # noqa: BLE001 - a module that needs an optional extra: the job imports it itself
                failed.append(name)
    return failed


def _run_job(conn: socket.socket, fds: list[int], request: dict) -> None:
    """In the forked job: adopt the client's descriptors, directory, environment and arguments, run
    :func:`analysis.jobs.main`, and end the process with its status (never returns)."""
    import signal

    status = 1
    try:
        os.setpgid(0, 0)
        for sig in (signal.SIGCHLD, signal.SIGTERM, signal.SIGINT, signal.SIGPIPE, signal.SIGHUP):
            signal.signal(sig, signal.SIG_DFL if sig != signal.SIGINT else signal.default_int_handler)
        conn.close()
        for target, fd in zip((0, 1, 2), fds):
            os.dup2(fd, target)
            os.close(fd)
        os.chdir(request["cwd"])
        os.umask(request["umask"])
        os.environ.clear()
        os.environ.update(request["env"])
        sys.path[:] = request["path"]
        sys.argv[:] = [os.path.join(os.path.dirname(os.path.abspath(__file__)), "jobs.py"), *request["argv"]]
        import random

        import numpy as np

        random.seed()
        np.random.seed()
        import analysis.jobs as jobs

        jobs._START = time.perf_counter()
        status = jobs.main(request["argv"])
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:  # noqa: BLE001 - reported as `python -m` would, then the status says it
        import traceback

        traceback.print_exc()
        status = 1
    finally:
        try:
            import atexit

            atexit._run_exitfuncs()
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(status if isinstance(status, int) else 1)


def _supervise(conn: socket.socket) -> None:
    """In the forked supervisor: read the request, fork the job, wait for it or for the client to go away (then kill
    the job's process group), send the status back (never returns)."""
    import select
    import signal

    code = 0
    try:
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        conn.settimeout(None)
        try:
            conn.sendall(b"A")  # taken: the client sends the job
        except OSError:
            os._exit(0)  # a probe (is a server up?), or a client that gave up waiting
        header, fds, _flags, _addr = socket.recv_fds(conn, _HEADER.size, 3)
        if len(header) < _HEADER.size or len(fds) != 3:  # a probe (is a server up?), or a client that gave up
            os._exit(0)
        (length,) = _HEADER.unpack(header)
        request = json.loads(_recv_exactly(conn, length))
        pid = os.fork()
        if pid == 0:
            _run_job(conn, fds, request)
        try:
            os.setpgid(pid, pid)  # as the job does itself: the group exists before the job could be cancelled
        except OSError:
            pass  # the job has already made it (or ended)
        for fd in fds:
            os.close(fd)
        pidfd = os.pidfd_open(pid)
        poller = select.poll()
        poller.register(pidfd, select.POLLIN)
        poller.register(conn, select.POLLIN | select.POLLHUP)
        ready = dict(poller.poll())
        cancelled = pidfd not in ready
        if cancelled:  # the client went away (Snakemake cancelled the job): end the job's processes
            _kill_group(pid, pidfd)
        _, wait_status, usage = os.wait4(pid, 0)
        status = os.waitstatus_to_exitcode(wait_status)
        status = 128 - status if status < 0 else status
        reply = {"status": status, "cpu_s": usage.ru_utime + usage.ru_stime, "max_rss_kb": usage.ru_maxrss}
        what = "cancelled" if cancelled else f"status {status}"
        print(f"job {pid} {request['argv'][0]}: {what}, {reply['cpu_s']:.2f} s CPU", flush=True)  # before the reply
        try:
            conn.sendall(json.dumps(reply).encode())
        except OSError:
            pass
    except BaseException:  # noqa: BLE001 - the supervisor must end, and say why, whatever happened
        import traceback

        traceback.print_exc()
        code = 1
    finally:
        os._exit(code)


def _kill_group(pid: int, pidfd: int) -> None:
    """SIGTERM the job's process group (the job is its leader), then SIGKILL it if the job has not ended in 5 s."""
    import select
    import signal

    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pid, sig)
        except ProcessLookupError:
            return
        if select.select([pidfd], [], [], 5.0)[0]:
            return


def serve(key: str, idle_s: float | None = None) -> int:
    """Run the server of ``key`` until it has had no job for ``idle_s`` seconds.

    Parameters
    ----------
    key : str
        The key (:func:`server_key`) it serves; a server already serving it (or importing) makes this one leave.
    idle_s : float, optional
        Seconds without a job before the server exits (default ``STALLSCOPE_JOBSERVER_IDLE`` or 120).

    Returns
    -------
    int
        0.
    """
    if idle_s is None:
        idle_s = float(os.environ.get("STALLSCOPE_JOBSERVER_IDLE", "120"))
    import gc

    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        listener.bind(_address(key))  # one server per key; the others leave at once
    except OSError:
        return 0
    listener.listen(64)  # jobs arriving while the imports run wait for them (run_in_server)
    t0 = time.perf_counter()
    gc.disable()
    failed = _preload()
    gc.enable()
    gc.freeze()  # the imported objects: never scanned again by a job's collections (nor their pages copied)
    print(
        f"stallscope job server {key[:12]}: pid {os.getpid()}, imports done in {time.perf_counter() - t0:.1f} s"
        + (f" (not imported: {', '.join(failed)})" if failed else ""),
        flush=True,
    )
    served = _accept_loop(listener, idle_s)
    print(f"stallscope job server {key[:12]}: {served} jobs, idle {idle_s:.0f} s: exit", flush=True)
    return 0


def _accept_loop(listener: socket.socket, idle_s: float) -> int:
    """Fork a supervisor per connection until ``idle_s`` pass with no job running or arriving; reap supervisors
    (waited for, so their CPU counts for whoever waits for the server). Returns the number of jobs served."""
    running, served = set(), 0
    last = time.monotonic()
    listener.settimeout(1.0)
    while running or time.monotonic() - last < idle_s:
        try:
            conn, _ = listener.accept()
        except (TimeoutError, InterruptedError):
            conn = None
        if conn is not None:
            creds = conn.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i"))
            if struct.unpack("3i", creds)[1] != os.getuid():
                conn.close()  # another user's process: not ours to run
                continue
            sys.stdout.flush()
            pid = os.fork()
            if pid == 0:
                listener.close()
                _supervise(conn)
            conn.close()
            running.add(pid)
            served += 1
        while running:
            pid, _ = os.waitpid(-1, os.WNOHANG)
            if pid == 0:
                break
            running.discard(pid)
        if running or conn is not None:
            last = time.monotonic()
    return served


def main(argv=None) -> int:
    """``python -m analysis.jobserver serve <key>`` (started by the second job that finds no server),
    ``python -m analysis.jobserver serve`` (started ahead of the jobs by :func:`prestart`: the key of its own
    environment) or ``python -m analysis.jobserver key`` (print this environment's key).

    Parameters
    ----------
    argv : list of str, optional
        Default ``sys.argv[1:]``.

    Returns
    -------
    int
        0, or 2 for wrong arguments.
    """
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["key"]:
        print(server_key())
        return 0
    if argv[:1] == ["serve"] and len(argv) == 2:
        return serve(argv[1])
    if argv == ["serve"]:  # started ahead of the jobs (prestart): the key of this environment, the output to its log
        key = server_key()
        with open(_log_path(key), "ab") as fh:
            os.dup2(fh.fileno(), 1)
            os.dup2(fh.fileno(), 2)
        return serve(key)
    print("usage: python -m analysis.jobserver serve [<key>] | key", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
