"""Snakemake script: fit every measured FRD of the campaign (processing outputs); g_11 poles vs the model."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.report.io import write_json, write_table  # noqa: E402
from analysis.sysid.campaign import fit_campaign_frd  # noqa: E402

P = snakemake.params  # noqa: F821
lo, hi = P.fit["orders"]
results, rows = {}, []
for path in snakemake.input.frds:  # noqa: F821
    res, row = fit_campaign_frd(path, range(lo, hi + 1), P.model, snakemake.input.compressor,  # noqa: F821
                                P.fit["pole_tolerance"])
    results[path] = res
    rows.append(row)
    print(row, file=sys.stderr)
df = pd.DataFrame(rows, columns=["opset", "distortion", "mean_flow", "controller", "rig_variant", "plant_frequencies",
                                 "model_re", "model_im",
                                 "status", "n_points", "order", "chi2_per_dof", "identified_re", "identified_im", "pole_std",
                                 "distance",
                                 "cd_status", "cd_inputs", "cd_order", "cd_chi2_per_dof", "cd_identified_re", "cd_identified_im",
                                 "cd_pole_std", "cd_distance", "within_tolerance", "resolved_to_tolerance"])
if df.empty:
    df.loc[0] = ["(no measured FRD files)"] + [np.nan] * (len(df.columns) - 1)
write_table(df, snakemake.output.csv)  # noqa: F821
write_json(results, snakemake.output.json)  # noqa: F821
