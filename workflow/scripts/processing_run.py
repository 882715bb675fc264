"""Snakemake script: calibrate one run and decompose it into complex harmonics."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import rig_settings, run_process  # noqa: E402

proc = snakemake.params.proc  # noqa: F821
rig = rig_settings(proc)
run_process(snakemake.input.interim, snakemake.input.calibration, snakemake.output[0],  # noqa: F821
            mean_radius_m=rig["mean_radius_m"], n_max=proc.get("n_harmonics", 3),
            hw_cfg=rig["hotwire"] if proc.get("calibration", {}).get("temperature_correction", True) else None,
            max_out_of_range=proc.get("calibration", {}).get("max_out_of_range", 0.2),
            vane_sector_deg=rig["vane_sector_deg"] if proc.get("agv_sectors", True) else None,
            on_unusable=proc.get("on_unusable_run", "flag"))
