"""tests/cluster/compare_products.py: which differences between two runs it accepts and which it reports."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location("compare_products", ROOT / "tests" / "cluster" / "compare_products.py")
cp = importlib.util.module_from_spec(SPEC)
sys.modules["compare_products"] = cp
SPEC.loader.exec_module(cp)


def _write(run: Path, rel: str, data: bytes) -> None:
    (run / rel).parent.mkdir(parents=True, exist_ok=True)
    (run / rel).write_bytes(data)


def _png(path: Path, pixels: np.ndarray, software: str) -> None:
    from matplotlib import image

    path.parent.mkdir(parents=True, exist_ok=True)
    image.imsave(path, pixels, metadata={"Software": software})


def _two_runs(tmp_path):
    a, b = tmp_path / "slurm", tmp_path / "local"
    for run in (a, b):
        _write(run, "data/processed/ci/frd/x.npz", b"\x00\x01frd")
        _write(run, "reports/tables/table_4_1.csv", b"phi,value\n0.5,1.25\n")
        _write(run, "reports/tables/table_4_1.md", b"| phi | value |\n")
    # the run's own folder and a time stamp in an HTML report; one PNG with other metadata, same pixels
    # a JSON product that records its own wall time
    _write(a, "reports/data/model/stall_points.json", b'{"d19": {"phi": 0.4812, "seconds": 1.09}}')
    _write(b, "reports/data/model/stall_points.json", b'{"d19": {"phi": 0.4812, "seconds": 2.01}}')
    _write(a, "reports/index.html", f"<p>{a}/reports made 2026-12-16T07:40:01Z</p>".encode())
    _write(b, "reports/index.html", f"<p>{b}/reports made 2026-12-16 08:02:59</p>".encode())
    px = np.linspace(0, 1, 4 * 5 * 3).reshape(4, 5, 3)
    _png(a / "reports/figures/f.png", px, "writer A")
    _png(b / "reports/figures/f.png", px, "writer B, longer")
    return a, b


def test_accepts_stated_normalisations(tmp_path):
    a, b = _two_runs(tmp_path)
    assert (a / "reports/figures/f.png").read_bytes() != (b / "reports/figures/f.png").read_bytes()
    res = cp.compare(a, b)
    assert res["ok"], res
    assert res["data"] == {"identical": 2, "equal_normalised": 1, "different": 0}
    assert res["other"] == {"identical": 1, "equal_normalised": 2, "different": 0}
    assert set(res["normalised"]) == {
        "reports/index.html",
        "reports/figures/f.png",
        "reports/data/model/stall_points.json",
    }


def test_reports_data_difference_missing_file_and_pixel_change(tmp_path):
    a, b = _two_runs(tmp_path)
    _write(b, "reports/tables/table_4_1.csv", b"phi,value\n0.5,1.2500001\n")  # a data product: bytes only
    _write(a, "data/interim/ci/run_001.h5", b"h5")  # only in one run
    px = np.linspace(0, 1, 4 * 5 * 3).reshape(4, 5, 3)
    px[0, 0, 0] = 0.5
    _png(b / "reports/figures/f.png", px, "writer B")
    _write(b, "reports/data/model/stall_points.json", b'{"d19": {"phi": 0.4813, "seconds": 2.01}}')  # a value moved
    res = cp.compare(a, b)
    assert not res["ok"]
    assert res["only_in_a"] == ["data/interim/ci/run_001.h5"]
    assert set(res["different"]) == {
        "reports/tables/table_4_1.csv",
        "reports/figures/f.png",
        "reports/data/model/stall_points.json",
    }
    assert res["data"]["different"] == 2 and res["other"]["different"] == 1
    assert cp.main([str(a), str(b)]) == 1
