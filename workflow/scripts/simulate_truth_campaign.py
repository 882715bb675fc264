"""Snakemake script: campaign-level ground truth (model stall point of every distortion of the sheet)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.report.io import write_json  # noqa: E402
from analysis.rig.campaign import campaign_truth  # noqa: E402
from analysis.rigdata.formats import read_run_sheet  # noqa: E402

smk = snakemake  # noqa: F821
write_json(campaign_truth(read_run_sheet(smk.input.sheet), smk.input.compressor, smk.params.simulation), smk.output[0])
