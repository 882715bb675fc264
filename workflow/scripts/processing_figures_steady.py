"""Snakemake script: Figs 4.1-4.3, 4.6 (profiles at x_m) and 4.7, 4.8 (speed lines)."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.steps import make_steady_figures  # noqa: E402
from analysis.processing.stages import read_sheet  # noqa: E402

summary = make_steady_figures(
    list(snakemake.input),
    read_sheet(snakemake.params.sheet),
    list(snakemake.output.figures),  # noqa: F821
    snakemake.params.proc,
)  # noqa: F821
logging.getLogger("processing").info("summary: %s", summary)
