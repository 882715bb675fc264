"""Snakemake script: Figs 4.10, 4.12-4.14 and Table 4.1 from the stall runs."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stall import hotwire_to_orifice_ratio  # noqa: E402
from analysis.processing.steps import make_stall_figures  # noqa: E402
from analysis.processing.stages import read_sheet  # noqa: E402

proc = snakemake.params.proc  # noqa: F821
ratio = hotwire_to_orifice_ratio(list(snakemake.input.steady), snakemake.input.calibration, proc)  # noqa: F821
logging.getLogger("processing").info("orifice / hot-wire mean-flow ratio per distortion: %s", ratio)
summary = make_stall_figures(
    list(snakemake.input.stall),
    read_sheet(snakemake.params.sheet),
    snakemake.params.selection,  # noqa: F821
    {
        "figures": list(snakemake.output.figures),
        "table": snakemake.output.table,  # noqa: F821
        "runs_table": snakemake.output.runs_table,
    },  # noqa: F821
    proc,
    flow_reference=ratio,
)
logging.getLogger("processing").info("summary: %s", summary)
