"""Snakemake script: section 5.4.1 (a), critical initial amplitude of the homogeneous model with Eq. 5.10."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import pandas as pd  # noqa: E402

from analysis.config import load_yaml  # noqa: E402
from analysis.control.nonlinear import critical_amplitude  # noqa: E402
from analysis.control.products import ControlSetup  # noqa: E402
from analysis.model.figures import read_stall_points  # noqa: E402
from analysis.report.io import write_table  # noqa: E402

setup = ControlSetup.from_config(snakemake.params.control, snakemake.params.model)  # noqa: F821
fc = setup.cfg["critical_amplitude"]
point = read_stall_points(snakemake.input.stall_points)[fc["distortion"]]  # noqa: F821
reference = load_yaml(snakemake.input.thesis_reference)  # noqa: F821
phi = point["mean_flow"] * (1.0 + fc["offset_pct"] / 100.0)
lin = setup.settings.linear(setup.compressor, setup.distortion(fc["distortion"]), phi)
rows = []
for ch in fc["characteristics"]:
    r = critical_amplitude(lin, characteristic=ch, rtol=float(fc["rtol"]), t_end=float(fc["t_end"]))
    print(r, file=sys.stderr)
    rows.append(
        {
            "distortion": point["label"],
            "mean_flow": r.mean_flow,
            "phi_stall": point["mean_flow"],
            "curvature_of": ch,
            "critical_peak_dphi": r.amplitude,
            "critical_first_harmonic": r.first_harmonic,
            "bracket_low": r.bracket[0],
            "bracket_high": r.bracket[1],
            "least_stable_eigenvalue": f"{r.eigenvalue.real:+.4f}{r.eigenvalue.imag:+.4f}i",
            "thesis": reference["critical_amplitude_5_4_1"],
            "method": r.method,
        }
    )
write_table(pd.DataFrame(rows), snakemake.output.csv)  # noqa: F821
