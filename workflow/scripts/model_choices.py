"""Snakemake script: how the thesis's open interpretation choices move Table 4.1 and the §4.2.1 eigenvalues."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.model import Compressor  # noqa: E402
from analysis.model.choices import interpretation_choices  # noqa: E402
from analysis.model.sweeps import ModelSettings, distortions_from_config  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

cfg = snakemake.params.model  # noqa: F821
settings = ModelSettings.from_config(cfg)
base = {"n_steady": settings.n_steady, "n_perturbation": settings.n_perturbation, "max_harmonic": settings.max_harmonic}
table = interpretation_choices(Compressor.from_yaml(snakemake.input.compressor), distortions_from_config(cfg["distortions"]), base=base)  # noqa: F821
write_table(table, snakemake.output.csv, floatfmt=".4f")  # noqa: F821
