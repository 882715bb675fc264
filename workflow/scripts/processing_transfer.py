"""Snakemake script: sine-correlation transfer functions of one operating-point set -> FRD NPZ."""

import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import read_sheet, run_transfer_stage  # noqa: E402

cfg = snakemake.params.transfer  # noqa: F821  (processing.transfer, defaults from the schema)
run_transfer_stage(
    list(snakemake.params.processed),
    read_sheet(snakemake.params.sheet),
    snakemake.wildcards.opset,  # noqa: F821
    snakemake.output[0],
    settle_s=cfg["settle_s"],
    mode=cfg["mode"],  # noqa: F821
    anti_alias=cfg["anti_alias"] or None,
    freq_rtol=cfg["freq_rtol"],
)
