"""Workflow steps of the simulator stage (job in, files out; called through :mod:`analysis.jobs`).

``simulate_batch`` simulates the runs of one batch (:func:`analysis.processing.campaign.plan_batches`) in one
process: one :class:`analysis.rig.simulator.Simulator`, each run's raw logs and ground truth written to its own
files exactly as a one-run job would write them (the run's index in the sheet seeds its noise, so a run's files do
not depend on the batch it is in).
"""

from __future__ import annotations

__all__ = ["simulate_batch"]


def simulate_batch(job) -> None:
    """Simulate ``job.params.runs`` of the sheet ``job.input.sheet`` into ``raw_dir`` / ``truth_dir``.

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.input.sheet`` (the run sheet); ``job.params``: ``campaign`` (name), ``runs`` (run ids), ``raw_dir``,
        ``truth_dir``, ``config`` (``{"simulation": ..., "model": {"compressor": path}}``, plus ``control`` for
        closed-loop runs; validated: the schemas' defaults filled in); ``job.name`` for messages.

    Raises
    ------
    ValueError
        A run of the batch is not in the sheet.
    """
    from analysis.jobs import progress
    from analysis.rig.campaign import simulate_campaign
    from analysis.rigdata.formats import read_run_sheet

    p = job.params
    sheet = read_run_sheet(job.input.sheet)
    missing = sorted(set(p.runs) - set(sheet["run_id"].astype(str)))
    if missing:
        raise ValueError(f"{job.input.sheet}: run(s) {missing} of batch {job.name} are not in the run sheet")
    simulate_campaign(
        dict(p.config),
        p.campaign,
        sheet,
        p.raw_dir,
        p.truth_dir,
        run_ids=set(p.runs),
        write_sheet=False,
        progress=progress,
    )
