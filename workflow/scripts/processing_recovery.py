"""Snakemake script: ground-truth recovery section (the only processing product that reads data/truth)."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

from analysis.processing.recovery import write_recovery_report  # noqa: E402

smk = snakemake  # noqa: F821
# the per-run files are params (the rule depends on the batch summaries that cover them)
inputs = SimpleNamespace(
    calibration=smk.input.calibration,
    frds=list(smk.input.frds),
    spectra=list(smk.params.spectra),
    processed=list(smk.params.processed),
)
write_recovery_report(
    inputs, Path(smk.params.truth_dir), Path(smk.params.interim_dir), smk.output.html, smk.output.json, smk.params.proc
)
