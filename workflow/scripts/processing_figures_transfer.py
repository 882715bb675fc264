"""Snakemake script: Figs 4.18-4.21, 4.23-4.26, 5.6 and C.4 (measured G(iw) with the XHG model)."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.steps import make_transfer_figures  # noqa: E402

make_transfer_figures(
    snakemake.params.frd_dir,
    snakemake.params.selection,
    list(snakemake.output.figures),  # noqa: F821
    snakemake.params.proc,
)  # noqa: F821
