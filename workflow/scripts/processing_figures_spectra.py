"""Snakemake script: Figs 4.15-4.17, 5.3, 5.4 (PSDs of the complex harmonics, model PSD beside)."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.steps import make_spectra_figures  # noqa: E402
from analysis.processing.stages import read_sheet  # noqa: E402

inputs = {k: v for k, v in snakemake.input.items()}  # noqa: F821
summary = make_spectra_figures(
    inputs,
    list(snakemake.output.figures),
    read_sheet(snakemake.params.sheet),  # noqa: F821
    snakemake.params.proc,
    snr_table=snakemake.output.snr,
)  # noqa: F821
logging.getLogger("processing").info("summary: %s", summary)
