"""The campaign's data-quality table: every run, what ingest and processing found, and its fate.

One row per run of the run sheet (never dropped): the flags raised by ingest (plausibility checks, ADC
saturation, dead wires, clock alignment) and by processing (out-of-range velocities), and whether the run is
usable. Read from the interim and processed files' attributes only (cheap: no sample data is loaded).
"""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["data_quality_table", "data_quality_markdown"]

COLUMNS = ["run_id", "kind", "status", "n_flags", "dead_wires", "unusable", "flags"]


def _attrs(path: Path, keys: tuple[str, ...]) -> dict:
    import h5py

    with h5py.File(path, "r") as f:
        return {k: f.attrs[k] for k in keys if k in f.attrs}


def data_quality_table(sheet, interim: dict, processed: dict):
    """Data quality of every run.

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet (``analysis.rigdata.formats.read_run_sheet``).
    interim : dict
        ``run_id -> path`` of the interim file of every run.
    processed : dict
        ``run_id -> path`` of the processed file (dynamic runs: noise, forced, stall).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`COLUMNS`; ``status`` is ``ok``, ``flagged`` or ``UNUSABLE``.
    """
    import pandas as pd

    rows = []
    for run_id, kind in zip(sheet["run_id"], sheet["kind"]):
        flags, dead, unusable = [], [], ""
        if run_id in interim:
            a = _attrs(Path(interim[run_id]), ("flags", "dead_wires"))
            flags += json.loads(a.get("flags", "[]"))
            dead = [int(w) for w in json.loads(a.get("dead_wires", "[]"))]
        if run_id in processed:
            a = _attrs(Path(processed[run_id]), ("flags", "unusable"))
            flags += [f for f in json.loads(a.get("flags", "[]")) if f not in flags]
            unusable = str(a.get("unusable", ""))
        status = "UNUSABLE" if unusable else ("flagged" if flags else "ok")
        rows.append(
            {
                "run_id": run_id,
                "kind": kind,
                "status": status,
                "n_flags": len(flags),
                "dead_wires": " ".join(str(w + 1) for w in dead),
                "unusable": unusable,
                "flags": " | ".join(flags),
            }
        )
    return pd.DataFrame(rows, columns=COLUMNS)


def data_quality_markdown(df) -> str:
    """Markdown summary: counts per status, then every run that is not ``ok`` (unusable first).

    Parameters
    ----------
    df : pandas.DataFrame
        The data-quality table (columns :data:`COLUMNS`: ``run_id``, ``kind``, ``status`` = ok / flagged /
        UNUSABLE, ``dead_wires`` numbered from 1, ``unusable``, ``flags``).

    Returns
    -------
    str
        Markdown: a heading with the counts and a table of the runs that are not ok (newline-terminated).
    """
    n = df["status"].value_counts().to_dict()
    lines = [
        f"# Data quality: {len(df)} runs — {n.get('ok', 0)} ok, {n.get('flagged', 0)} flagged, "
        f"{n.get('UNUSABLE', 0)} UNUSABLE",
        "",
    ]
    bad = df[df["status"] != "ok"].sort_values("status", key=lambda s: s.map({"UNUSABLE": 0, "flagged": 1}))
    if bad.empty:
        lines.append("Every run passed every check with no flag.")
    else:
        lines += ["| run | kind | status | wires dead (1-16) | flags / reason |", "|---|---|---|---|---|"]
        for r in bad.itertuples():
            what = (f"**{r.unusable}**; " if r.unusable else "") + r.flags.replace("|", "/")
            lines.append(f"| {r.run_id} | {r.kind} | **{r.status}** | {r.dead_wires} | {what} |")
    return "\n".join(lines) + "\n"
