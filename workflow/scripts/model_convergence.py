"""Snakemake script: eigenvalues and stall point versus harmonic counts (thesis §3.3.3)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor  # noqa: E402
from analysis.model.convergence import harmonic_convergence  # noqa: E402
from analysis.model.sweeps import distortions_from_config  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

cfg = snakemake.params.model  # noqa: F821
conv = snakemake.params.convergence  # noqa: F821
dist = distortions_from_config(cfg["distortions"])[conv["distortion"]]
table = harmonic_convergence(Compressor.from_yaml(snakemake.input.compressor), dist, conv["mean_flow"],  # noqa: F821
                             ladder=[tuple(x) for x in conv["ladder"]])
write_table(table, snakemake.output.csv, floatfmt=".6g")  # noqa: F821
