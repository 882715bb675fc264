"""Snakemake script: order-selected fits of the diagonal transfer functions g_jj of one FRD file."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

from analysis.report.io import write_json  # noqa: E402
from analysis.sysid.campaign import fit_diagonal  # noqa: E402
from analysis.rigdata.frd import read_frd  # noqa: E402

lo, hi = snakemake.params.fit["orders"]  # noqa: F821
frd = read_frd(snakemake.input[0])  # noqa: F821
fits = fit_diagonal(frd, range(lo, hi + 1))
for name, f in fits.items():
    print(name, f["status"], f.get("order"), f.get("chi2_per_dof"), file=sys.stderr)
meta = {k: v for k, v in frd.metadata.items() if k != "model_truth"}
write_json({"source": str(snakemake.input[0]), "metadata": meta, "fits": fits}, snakemake.output[0])  # noqa: F821
