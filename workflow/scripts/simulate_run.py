"""Snakemake script: simulate one run of the campaign (raw logs + ground truth)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from pathlib import Path  # noqa: E402

from analysis.rig.campaign import simulate_campaign  # noqa: E402
from analysis.rigdata.formats import read_run_sheet  # noqa: E402

smk = snakemake  # noqa: F821
cfg = {"simulation": dict(smk.params.simulation), "model": dict(smk.params.model)}
sheet = read_run_sheet(smk.input.sheet)
raw = Path(smk.output.manifest).parent.parent      # data/raw/<campaign>
truth = Path(smk.output.truth).parent.parent       # data/truth/<campaign>
simulate_campaign(cfg, smk.params.campaign, sheet, raw, truth, run_ids={smk.wildcards.sim_run}, write_sheet=False)
