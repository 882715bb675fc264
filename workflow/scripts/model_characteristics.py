"""Snakemake script: Fig. 3.2, the compressor characteristics psi, psi_i and d psi / d gamma."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor  # noqa: E402
from analysis.model.figures import characteristics_data, characteristics_plot  # noqa: E402
from analysis.report.io import save_figure  # noqa: E402

fc = snakemake.params.figure  # noqa: F821
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
data = characteristics_data(compressor, fc["flow_range"], fc["n_points"])
save_figure(characteristics_plot(data, compressor.measured_range), snakemake.output.png)  # noqa: F821
