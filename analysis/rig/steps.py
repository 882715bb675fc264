"""Workflow steps of the simulator stage (job in, files out; called through :mod:`analysis.jobs`).

``simulate_run_sheet``, ``simulate_truth_campaign`` and ``simulate_rig_figures`` are the
one-step rules of ``workflow/rules/simulate.smk``. ``simulate_batch`` simulates the runs of one batch (:func:`analysis.processing.campaign.plan_batches`) in one
process: one :class:`analysis.rig.simulator.Simulator`, each run's raw logs and ground truth written to its own
files exactly as a one-run job would write them (the run's index in the sheet seeds its noise, so a run's files do
not depend on the batch it is in).
"""

from __future__ import annotations

__all__ = [
    "simulate_batch",
    "simulate_run_sheet",
    "simulate_truth_campaign",
    "simulate_rig_figures",
]


def simulate_batch(job) -> None:
    """Simulate ``job.params.runs`` of the sheet ``job.input.sheet`` into ``raw_dir`` / ``truth_dir``.

    Inside :func:`analysis.model.memo.memoised`: a steady solve, linearization or eigenproblem a run repeats
    exactly (the stall runs of one distortion and start flow share their grid) returns the first one's result.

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
    from analysis.model.memo import memoised
    from analysis.rig.campaign import simulate_campaign
    from analysis.rigdata.formats import read_run_sheet

    p = job.params
    sheet = read_run_sheet(job.input.sheet)
    missing = sorted(set(p.runs) - set(sheet["run_id"].astype(str)))
    if missing:
        raise ValueError(f"{job.input.sheet}: run(s) {missing} of batch {job.name} are not in the run sheet")
    # the model's exact repeats solved once (analysis.model.memo): the closed-loop stall runs of one distortion walk
    # the same grid of warm-started steady states and linear models from the same flow
    with memoised():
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


def simulate_run_sheet(job) -> None:
    """Validate the committed run sheet and place it in the campaign's raw folder (``runs.tsv``).

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.input.sheet`` (``config/campaigns/<campaign>.tsv``), ``job.output[0]`` (``<raw>/runs.tsv``).
    """
    from analysis.rigdata.formats import read_run_sheet, write_run_sheet

    write_run_sheet(read_run_sheet(job.input.sheet), job.output[0])


def simulate_truth_campaign(job) -> None:
    """The campaign-level ground truth: the model stall point of every distortion of the sheet (JSON).

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.input.sheet`` (run sheet), ``job.input.compressor`` (compressor YAML), ``job.params.simulation``
        (config ``simulation``, validated), ``job.output[0]`` (``<truth>/campaign.json``).
    """
    from analysis.report.io import write_json
    from analysis.rig.campaign import campaign_truth
    from analysis.rigdata.formats import read_run_sheet

    truth = campaign_truth(read_run_sheet(job.input.sheet), job.input.compressor, job.params.simulation)
    write_json(truth, job.output[0])


def simulate_rig_figures(job) -> None:
    """Figs. 2.3 (the distortion screens), 2.4 (the instrumentation) and Tables 2.1, 2.2 from the rig description.

    Parameters
    ----------
    job : analysis.jobs.Job
        ``job.input.rig`` (rig YAML); ``job.params.distortions`` (config ``model.distortions``: Fig. 2.3 draws each,
        Fig. 2.4 the ``d19`` screen); ``job.output``: ``fig_2_3``, ``fig_2_4`` (PNG, SVG beside), ``table_2_1``,
        ``table_2_2`` (CSV, Markdown beside).
    """
    from analysis.report.io import save_figure, write_table
    from analysis.rig import figures
    from analysis.rigdata.description import RigConfig

    rig = RigConfig.from_yaml(job.input.rig)
    dist = dict(job.params.distortions)
    save_figure(figures.fig_2_3(dist), job.output.fig_2_3)
    save_figure(figures.fig_2_4(rig, dist.get("d19")), job.output.fig_2_4)
    write_table(figures.table_2_1(rig), job.output.table_2_1)
    write_table(figures.table_2_2(rig), job.output.table_2_2)
