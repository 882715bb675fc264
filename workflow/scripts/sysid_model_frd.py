"""Snakemake script: model-generated FRD with synthetic noise at one operating point (stand-in for measurements)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402

from analysis.model import Compressor, Distortion  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402
from analysis.sysid.campaign import model_frd  # noqa: E402
from analysis.rigdata.frd import write_frd  # noqa: E402

cfg, syn = snakemake.params.model, snakemake.params.synthetic  # noqa: F821
point = snakemake.wildcards.point  # noqa: F821
pt = syn["points"][point]
settings = ModelSettings.from_config(cfg)
lin = settings.linear(Compressor.from_yaml(snakemake.input.compressor),  # noqa: F821
                      Distortion.from_config(cfg["distortions"][pt["distortion"]]), pt["mean_flow"])
lo, hi = syn["frequency_range"]
w = np.geomspace(lo, hi, syn["n_frequencies"])
omega = np.concatenate([-w[::-1], w])
seed = int(syn["seed"]) + sorted(syn["points"]).index(point)
frd = model_frd(lin, omega, syn["harmonics"], noise_rel=syn["noise_rel"], noise_floor=syn["noise_floor"], seed=seed,
                metadata={"point": point, "distortion": pt["distortion"], "mean_flow": pt["mean_flow"],
                          "n_steady": settings.n_steady, "n_perturbation": settings.n_perturbation})
print(f"{point}: dominant g_11 pole {frd.metadata['model_dominant_g11_pole']}", file=sys.stderr)
write_frd(snakemake.output[0], frd)  # noqa: F821
