"""Snakemake script: ground-truth recovery section (the only processing product that reads data/truth)."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from pathlib import Path  # noqa: E402

from analysis.processing.recovery import write_recovery_report  # noqa: E402

truth_dir = Path(snakemake.input.truth[0]).parent.parent  # noqa: F821  data/truth/<campaign>
interim_dir = Path(snakemake.input.interim[0]).parent  # noqa: F821  data/interim/<campaign>
write_recovery_report(snakemake.input, truth_dir, interim_dir, snakemake.output.html, snakemake.output.json,  # noqa: F821
                      snakemake.params.proc)  # noqa: F821
