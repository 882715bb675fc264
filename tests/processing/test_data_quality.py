"""The campaign data-quality table lists every run of the sheet with its fate (issues 9 and 15): an unusable run
is never dropped, and the report index shows the counts (in red when a run is unusable)."""

import json

import h5py
import pandas as pd

from analysis.processing.quality import data_quality_markdown, data_quality_table
from analysis.report.index import build_index


def _h5(path, **attrs):
    with h5py.File(path, "w") as f:
        for k, v in attrs.items():
            f.attrs[k] = v
    return str(path)


def test_every_run_listed_with_its_fate(tmp_path):
    sheet = pd.DataFrame(
        {
            "run_id": ["cal_1", "noise_a", "forced_b", "never_ingested"],
            "kind": ["calibration", "noise", "forced", "forced"],
        }
    )
    interim = {
        "cal_1": _h5(tmp_path / "c.h5", flags="[]", dead_wires="[]"),
        "noise_a": _h5(tmp_path / "n.h5", flags=json.dumps(["hot-wire 3 saturated 60 % of samples"]), dead_wires="[2]"),
        "forced_b": _h5(tmp_path / "f.h5", flags="[]", dead_wires="[]"),
    }
    processed = {
        "noise_a": _h5(tmp_path / "np.h5", flags="[]", unusable=""),
        "forced_b": _h5(tmp_path / "fp.h5", flags="[]", unusable="6 usable wires (< 7)"),
    }
    df = data_quality_table(sheet, interim, processed)
    assert list(df["run_id"]) == list(sheet["run_id"])
    assert list(df["status"]) == ["ok", "flagged", "UNUSABLE", "ok"]
    assert df.loc[1, "dead_wires"] == "3"  # wires numbered 1-16 for people
    md = data_quality_markdown(df)
    assert md.startswith("# Data quality: 4 runs — 2 ok, 1 flagged, 1 UNUSABLE")
    assert md.index("forced_b") < md.index("noise_a")  # unusable first
    df.to_csv(tmp_path / "tables.csv", index=False)
    (tmp_path / "tables").mkdir()
    df.to_csv(tmp_path / "tables" / "data_quality.csv", index=False)
    out = build_index(
        tmp_path / "no_catalog",
        tmp_path,
        tmp_path / "index.html",
        campaign={"name": "lab", "kind": "recorded", "raw": "/data/lab"},
    )
    page = out.read_text()
    assert '<b>4 runs: 2 ok, 1 flagged,\n<span class="bad">1 UNUSABLE</span></b>' in page
