"""Snakemake script: write reports/index.html from the report catalog."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.report.index import build_index  # noqa: E402

build_index(snakemake.params.catalog_dir, snakemake.params.reports_dir, snakemake.output[0],  # noqa: F821
            campaign=snakemake.params.campaign, expected=snakemake.params.expected)  # noqa: F821
