"""Process a docwriter campaign through the measurement stages (ingest -> calibration -> pipeline -> transfer).

Calls the :mod:`analysis.processing.stages` drivers directly (no snakemake), with the rig's facts from
``config/rigs/mit_three_stage.yaml`` and the processing settings of ``config/config.yaml``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def process_campaign(root, work, *, truth=None):
    """Return the FRD (:class:`analysis.rigdata.frd.FRD`) of the campaign's forced runs and the opset name."""
    from analysis.processing import stages
    from analysis.processing.campaign import opsets
    from analysis.rigdata.frd import read_frd

    root, work = Path(root), Path(work)
    work.mkdir(parents=True, exist_ok=True)
    rig = stages.rig_settings(
        {"rig": "config/rigs/mit_three_stage.yaml", "compressor": "config/compressors/mit_three_stage.yaml"}
    )
    sheet = stages.read_sheet(root / "runs.tsv")
    interim = {}
    for rid in sheet["run_id"]:
        interim[rid] = work / f"{rid}.interim.h5"
        stages.run_ingest(root / rid, interim[rid])
    cal_ids = list(sheet.loc[sheet["kind"] == "calibration", "run_id"])
    cal_json = work / "calibration.json"
    stages.run_calibration(
        [interim[r] for r in cal_ids], cal_json, pitot_angles_deg=rig["pitot_angles_deg"], hw_cfg=rig["hotwire"]
    )
    processed = {}
    for rid in sheet.loc[sheet["kind"] == "forced", "run_id"]:
        processed[rid] = work / f"{rid}.processed.h5"
        stages.run_process(
            interim[rid],
            cal_json,
            processed[rid],
            mean_radius_m=rig["mean_radius_m"],
            n_max=3,
            hw_cfg=rig["hotwire"],
            vane_sector_deg=rig["vane_sector_deg"],
            on_unusable="fail",
        )
    out = {}
    for name, rids in opsets(sheet).items():
        npz = work / f"{name}.npz"
        stages.run_transfer_stage(
            [processed[r] for r in rids], sheet, name, npz, anti_alias={"order": 4, "cutoff_hz": 200.0}
        )
        out[name] = read_frd(npz)
    return out


def z_scores(frd, truth):
    """(z, detail) per forced run: z = |g_meas - g_true| / std with std the complex total STD
    (E|g_hat - g|^2 = std^2, docs/frd-format.md), so E z^2 = 1 for a correct STD."""
    zs, rows = [], []
    for rid, tr in truth["runs"].items():
        if tr["kind"] != "forced":
            continue
        k = int(np.argmin(np.abs(frd.frequency - tr["frequency"])))
        assert abs(frd.frequency[k] - tr["frequency"]) < 1e-3, (frd.frequency, tr["frequency"])
        g, s = frd.response[1, 1, k], frd.std[1, 1, k]
        z = abs(g - tr["g11"]) / s
        zs.append(z)
        rows.append(
            {
                "run_id": rid,
                "frequency": tr["frequency"],
                "g_true": tr["g11"],
                "g_meas": g,
                "std": s,
                "z": z,
                "rel_err": abs(g / tr["g11"] - 1),
            }
        )
    return np.array(zs), rows
