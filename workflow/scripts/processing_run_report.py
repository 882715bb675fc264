"""Snakemake script: reports/runs/<run_id>/report.html (metadata, calibration, flags, traces, PSD, TF)."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.run_report import write_run_report  # noqa: E402

write_run_report(dict(snakemake.input.items()), snakemake.output[0], snakemake.params.proc)  # noqa: F821
