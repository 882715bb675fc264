"""Snakemake script: write reports/index.html (the campaign report) from the report catalog."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.report.index import build_index  # noqa: E402

build_index(
    snakemake.params.catalog_dir,
    snakemake.params.reports_dir,
    snakemake.output[0],  # noqa: F821
    campaign=snakemake.params.campaign,
    expected=snakemake.params.expected,  # noqa: F821
    run_sheet=snakemake.input.run_sheet,
    logs_dir=snakemake.params.logs_dir,  # noqa: F821
    config=snakemake.params.config,
    repo=snakemake.params.repo,  # noqa: F821
    chapters=snakemake.input.chapters,
)  # noqa: F821
