"""Snakemake script: Figs. 2.3, 2.4 and Tables 2.1, 2.2 from the rig description."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.report.io import save_figure, write_table  # noqa: E402
from analysis.rig import figures  # noqa: E402
from analysis.rigdata.description import RigConfig  # noqa: E402

smk = snakemake  # noqa: F821
rig = RigConfig.from_yaml(smk.input.rig)
dist = dict(smk.params.distortions)
save_figure(figures.fig_2_3(dist), smk.output.fig_2_3)
save_figure(figures.fig_2_4(rig, dist.get("d19")), smk.output.fig_2_4)
write_table(figures.table_2_1(rig), smk.output.table_2_1)
write_table(figures.table_2_2(rig), smk.output.table_2_2)
