"""Snakemake script: the campaign's data-quality table (every run, its flags and fate)."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.processing.quality import data_quality_markdown, data_quality_table  # noqa: E402
from analysis.report.io import atomic_path, write_table  # noqa: E402
from analysis.rigdata.formats import read_run_sheet  # noqa: E402

smk = snakemake  # noqa: F821
sheet = read_run_sheet(smk.params.sheet)
df = data_quality_table(sheet, dict(smk.params.interim), dict(smk.params.processed))
write_table(df, smk.output.csv, markdown=False)
with atomic_path(smk.output.md) as tmp:
    tmp.write_text(data_quality_markdown(df))
print(df["status"].value_counts().to_string(), file=sys.stderr)
