"""Snakemake script: stall points (neutral stability) of every configured distortion -> JSON (Table 4.1)."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import dataclasses  # noqa: E402
import time  # noqa: E402

from analysis.model import Compressor  # noqa: E402
from analysis.model.figures import stall_point_record  # noqa: E402
from analysis.model.sweeps import ModelSettings, distortions_from_config  # noqa: E402
from analysis.report.io import write_json  # noqa: E402

cfg = snakemake.params.model  # noqa: F821
settings = ModelSettings.from_config(cfg)
compressor = Compressor.from_yaml(snakemake.input.compressor)  # noqa: F821
records = {}
for name, distortion in distortions_from_config(cfg["distortions"]).items():
    t0 = time.perf_counter()
    sp = settings.stall_point(compressor, distortion)
    records[name] = stall_point_record(sp, distortion, seconds=time.perf_counter() - t0, radius=3.0)
    print(f"{name}: phi_stall = {sp.mean_flow:.5f}, lambda = {sp.eigenvalue:.4f}, "
          f"{sp.evaluations} operating points, {records[name]['seconds']:.3f} s", file=sys.stderr)
write_json({"compressor": compressor.name, "settings": dataclasses.asdict(settings), "stall_points": records},
           snakemake.output[0])  # noqa: F821
