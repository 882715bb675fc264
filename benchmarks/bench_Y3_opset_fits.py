"""CPU cost of the per-set fits of the sysid stage (rule ``sysid_fit_opset``), warm, on campaign FRD files.

Run: ``.venv/bin/python benchmarks/bench_Y3_opset_fits.py FRD.npz [...] [--out DIR] [--profile FILE]``
(a plain script). For each FRD file (``data/processed/<campaign>/frd/*.npz``) it runs
:func:`analysis.sysid.campaign.fit_campaign_frd` exactly as the workflow's job does (orders and model from
``config/config.yaml``) and prints the CPU seconds (``time.process_time``: the machine may be shared; imports
paid before the first file); with ``--out`` it writes each file's ``{"result", "row"}`` as JSON there (to compare
two versions of the code), with ``--profile`` a cProfile of all the fits. One BLAS thread, as in the workflow.
"""

# ruff: noqa: E402  (the BLAS thread count is set before numpy is imported)
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import cProfile
import json
import time
from pathlib import Path

from analysis.config import load_config
from analysis.sysid.campaign import fit_campaign_frd

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Time :func:`fit_campaign_frd` on each FRD file named on the command line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frd", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--profile")
    a = ap.parse_args()
    cfg = load_config(ROOT / "config" / "config.yaml")
    model = {k: v for k, v in cfg["model"].items() if k not in ("figures", "thesis_reference")}
    lo, hi = cfg["sysid"]["fit"]["orders"]
    tol = cfg["sysid"]["fit"]["pole_tolerance"]
    comp = str(ROOT / cfg["model"]["compressor"])
    prof = cProfile.Profile() if a.profile else None
    total = 0.0
    for path in a.frd:
        t = time.process_time()
        if prof:
            prof.enable()
        res, row = fit_campaign_frd(path, range(lo, hi + 1), model, comp, tol)
        if prof:
            prof.disable()
        dt = time.process_time() - t
        total += dt
        print(f"{dt:8.2f} s  {Path(path).name}  order {row.get('order')}  cd_order {row.get('cd_order')}")
        if a.out:
            Path(a.out).mkdir(parents=True, exist_ok=True)
            Path(a.out, Path(path).stem + ".json").write_text(json.dumps({"result": res, "row": row}, indent=1))
    print(f"{total:8.2f} s  total")
    if prof:
        prof.dump_stats(a.profile)


if __name__ == "__main__":
    main()
