"""Workflow steps of the report stage: paths in, the campaign report out.

``report_index(job)`` is what rule ``report_index`` (``workflow/rules/report.smk``) runs through the light runner
(``python -m analysis.jobs analysis.report.steps:report_index <spec>``, no Snakemake import in the job): ``job`` is
an :class:`analysis.jobs.Job` with the rule's ``input``, ``output``, ``params`` and ``log``.
"""

from __future__ import annotations

from analysis.report.index import build_index

__all__ = ["report_index"]


def report_index(job) -> None:
    """Write ``reports/index.html``, the campaign report, from the report catalog (:func:`build_index`).

    Parameters
    ----------
    job : analysis.jobs.Job
        Rule ``report_index``: reads ``input.run_sheet`` (the campaign's run list) and ``input.chapters``
        (``chapters.yaml``); ``params.catalog_dir`` (``workflow/report/catalog``), ``params.reports_dir`` (the
        folder the catalog paths are relative to), ``params.campaign`` (``name``, ``kind``, ``raw``),
        ``params.expected`` (the products the workflow makes for this campaign, relative to the reports folder),
        ``params.logs_dir`` (the jobs' logs, scanned for warnings), ``params.config`` (the merged workflow config,
        hashed in the provenance block) and ``params.repo`` (the checkout, for its git commit); writes
        ``output[0]`` (the page).
    """
    build_index(
        job.params.catalog_dir,
        job.params.reports_dir,
        job.output[0],
        campaign=job.params.campaign,
        expected=job.params.expected,
        run_sheet=job.input.run_sheet,
        logs_dir=job.params.logs_dir,
        config=job.params.config,
        repo=job.params.repo,
        chapters=job.input.chapters,
    )
