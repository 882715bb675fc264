"""Snakemake script: read every generated raw file with the readers of analysis.rigdata.formats."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from pathlib import Path  # noqa: E402

from analysis.report.io import write_json  # noqa: E402
from analysis.rigdata.formats import read_run_sheet, validate_run  # noqa: E402

smk = snakemake  # noqa: F821
raw = Path(smk.input.sheet).parent  # data/raw/<campaign>
sheet = read_run_sheet(smk.input.sheet)
files = {run: sorted(validate_run(raw / run)["files"]) for run in sheet["run_id"]}
write_json(
    {"campaign_dir": str(raw), "runs": len(files), "files": sum(len(v) for v in files.values()), "per_run": files},
    smk.output[0],
)
