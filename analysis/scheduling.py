"""How a local ``snakemake`` run schedules its jobs: without the default rate limiter's re-evaluation timers (issue 11).

Snakemake's command line always sets a job rate limit, ``--max-jobs-per-timespan`` (default ``100/1s``). With a
limit, every scheduling round ends by arming a timer that starts another round one timespan later (Snakemake 9.27,
``JobScheduler._schedule_reevalutation``), and every finished job starts a round too. While ready jobs wait for a
free core, each of those rounds arms a timer again, so the timers never die out: after *k* finished jobs some *k*
rounds run every second, each of them checking and stat-ing the inputs of every ready job
(``JobScheduler.update_input_sizes``) only to find no core free. A toy workflow of 40 one-second jobs on 2 cores
runs 410 rounds instead of 41 (``tests/test_scheduling.py``); the ``ci`` campaign's Snakemake process spent 55 s of
CPU on a loaded machine with the limiter and 12 s without it, CPU taken from the jobs on a 2-core machine. The same
loop is reported upstream (snakemake/snakemake pull request 3744: "the main loop is being rerun by the scheduler
before the specified wait time has elapsed").

A local run gains nothing from the limit (it guards a cluster's submission rate), and Snakemake's own API default
is no limiter at all. :func:`drop_default_rate_limiter` removes it when the run is local and the limit is the command
line's default: rounds then run when a job finishes (Snakemake releases its scheduler for every finished or failed
job), which is when a core becomes free. A limit given on the command line, a profile or an executor keep
Snakemake's behaviour.
"""

from __future__ import annotations

__all__ = ["drop_default_rate_limiter"]

#: the command line's default of ``--max-jobs-per-timespan`` (Snakemake 9): 100 jobs per 1 s
_DEFAULT_LIMIT = (100, 1)
_LIMIT_OPTIONS = ("--max-jobs-per-timespan", "--max-jobs-per-second")


def drop_default_rate_limiter(scheduler, argv: list[str], environ=None) -> bool:
    """Remove the job rate limiter of a local run's scheduler when it is the command line's default.

    Call it from the workflow's ``onstart:`` handler (after Snakemake has made its scheduler, before the first
    scheduling round).

    Parameters
    ----------
    scheduler : snakemake.scheduling.job_scheduler.JobScheduler or None
        ``workflow.scheduler`` of the running workflow.
    argv : list of str
        The command line (``sys.argv`` of the ``snakemake`` process).
    environ : mapping, optional
        Its environment (default ``os.environ``; see :func:`analysis.jobserver.runs_local_jobs`).

    Returns
    -------
    bool
        True when the limiter was removed; False (nothing changed) when the run is not a plain local run
        (:func:`analysis.jobserver.runs_local_jobs`), a limit was given on the command line, the limit is not the
        default, or the scheduler has no limiter where this version of Snakemake keeps it.
    """
    from analysis.jobserver import runs_local_jobs

    if not runs_local_jobs(argv, environ):
        return False
    if any(arg.partition("=")[0] in _LIMIT_OPTIONS for arg in argv[1:]):
        return False
    limiter = getattr(scheduler, "job_rate_limiter", None)
    limit = (getattr(limiter, "max_jobs", None), getattr(limiter, "timespan", None))
    if limiter is None or limit != _DEFAULT_LIMIT:
        return False
    scheduler.job_rate_limiter = None
    return True
