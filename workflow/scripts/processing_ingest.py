"""Snakemake script: ingest one raw run into data/interim/<campaign>/<run>.h5."""
import logging
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

from analysis.processing.stages import run_ingest  # noqa: E402

run_ingest(snakemake.params.run_dir, snakemake.output[0],  # noqa: F821
           checks=snakemake.config["processing"].get("consistency"),  # noqa: F821
           rig=snakemake.params.rig, plausibility=snakemake.params.plausibility)  # noqa: F821
