"""Snakemake script: ground-truth recovery section (the only processing product that reads data/truth)."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.recovery import write_recovery_report  # noqa: E402

write_recovery_report(snakemake.input, snakemake.params.truth_dir, snakemake.params.interim_dir,  # noqa: F821
                      snakemake.output.html, snakemake.output.json, snakemake.params.proc)  # noqa: F821
