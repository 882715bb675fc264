"""Snakemake script: §2.4.1 screen-rotation alignment and King's law per hot-wire."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import run_calibration, rig_settings  # noqa: E402

proc = snakemake.params.proc  # noqa: F821
rig = rig_settings(proc)
run_calibration(
    list(snakemake.input),
    snakemake.output.calibration,
    pitot_angles_deg=rig["pitot_angles_deg"],  # noqa: F821
    hw_cfg=rig["hotwire"] if proc["calibration"]["temperature_correction"] else None,
    max_rel_error=proc["calibration"]["max_rel_error"],
    figure_path=snakemake.output.figure,
    table_path=snakemake.output.table,
)  # noqa: F821
