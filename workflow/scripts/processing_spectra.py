"""Snakemake script: two-sided Welch PSDs of one run's complex harmonics and SNR per harmonic."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import run_spectra_stage  # noqa: E402

cfg = snakemake.params.proc.get("spectra", {})  # noqa: F821
run_spectra_stage(snakemake.input[0], snakemake.output[0], nperseg=cfg.get("nperseg", 1024),  # noqa: F821
                  stall_limit=cfg.get("stall_limit", 0.15), prestall_revs=cfg.get("prestall_revs", 2400))
