"""Snakemake script: sine-correlation transfer functions of one operating-point set -> FRD NPZ."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import read_sheet, run_transfer_stage  # noqa: E402

cfg = snakemake.params.proc.get("transfer", {})  # noqa: F821
run_transfer_stage(list(snakemake.params.processed), read_sheet(snakemake.params.sheet), snakemake.wildcards.opset,  # noqa: F821
                   snakemake.output[0], settle_s=cfg.get("settle_s", 0.0), mode=cfg.get("mode", "trim"),  # noqa: F821
                   anti_alias=cfg.get("anti_alias", {"order": 4, "cutoff_hz": 200.0}) or None,
                   freq_rtol=cfg.get("freq_rtol", 2e-3))
