"""Run-sheet logic of the processing stage: which runs feed which product (cheap, pandas only).

An *operating-point set* ("opset") groups the forced runs that together give one transfer-function
matrix: same distortion, operating point (flow label, or mean flow) and controller. Its name is used in
file names, e.g. ``d19_stall+17pct_none``.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

__all__ = ["opset_name", "opsets", "runs_of_kind", "flow_tag"]


def flow_tag(row) -> str:
    """Operating-point tag of a run: the flow label (``stall+17%`` -> ``stall+17pct``) or ``phi0.500``."""
    label = str(row.get("flow_label", "") or "")
    if label and label.lower() != "nan":
        return re.sub(r"[^A-Za-z0-9_.+\-]", "", label.replace("%", "pct"))
    return f"phi{float(row['mean_flow']):.3f}"


def opset_name(row) -> str:
    """File-name-safe name of a run's operating-point set: ``<distortion>_<flow tag>_<controller>``."""
    ctrl = str(row.get("controller", "none") or "none")
    return f"{row['distortion']}_{flow_tag(row)}_{ctrl}"


def runs_of_kind(sheet: pd.DataFrame, *kinds: str) -> pd.DataFrame:
    """Rows of the given kinds (``calibration``, ``steady``, ``noise``, ``forced``, ``stall``)."""
    return sheet[sheet["kind"].isin(kinds)]


def opsets(sheet: pd.DataFrame) -> dict[str, list[str]]:
    """{opset name: [run ids]} for the forced runs of a run sheet."""
    forced = runs_of_kind(sheet, "forced")
    out: dict[str, list[str]] = {}
    for _, row in forced.iterrows():
        out.setdefault(opset_name(row), []).append(str(row["run_id"]))
    return out


def opset_info(sheet: pd.DataFrame, name: str) -> dict:
    """Distortion, mean flow, controller and run ids of one opset (for metadata and model overlays)."""
    forced = runs_of_kind(sheet, "forced")
    rows = forced[[opset_name(r) == name for _, r in forced.iterrows()]]
    if rows.empty:
        raise ValueError(f"no forced runs form the operating-point set {name!r}; known: {sorted(opsets(sheet))}")
    r0 = rows.iloc[0]
    return {
        "opset": name,
        "distortion": str(r0["distortion"]),
        "distortion_magnitude": float(r0["distortion_magnitude"]),
        "distortion_extent_deg": float(r0["distortion_extent_deg"]),
        "screen_angle_deg": float(r0["screen_angle_deg"]),
        "mean_flow": float(np.mean(rows["mean_flow"])),
        "flow_label": str(r0.get("flow_label", "")),
        "controller": str(r0["controller"]),
        "run_ids": [str(x) for x in rows["run_id"]],
    }
