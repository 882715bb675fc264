"""Compare the products of two runs of the workflow (two scratch copies), e.g. through SLURM and locally.

    python tests/cluster/compare_products.py RUN_A RUN_B [--json FILE]

Compared: every file under ``data/`` and ``reports/`` of either run (``logs/``, ``benchmarks/`` and
``.snakemake/`` are run records, not products). The rule:

* **data products** — everything under ``data/`` (simulated raw logs and truth, interim HDF5, processed
  FRDs/JSON, sysid results), every ``reports/tables/*.csv`` and everything under ``reports/data/``: the same
  SHA-256, byte for byte; the one exception, JSON files that record the wall time of their own computation
  (key ``seconds``: ``data/model/stall_points.json`` and its report copy, ``reports/data/control/table_5_2.json``),
  are compared as parsed JSON without the keys in ``TIMING_KEYS`` (every other value exact);
* **other report files** — the same bytes, or else equal under a stated normalisation: PNG by their decoded
  pixels (identical arrays; a PNG's bytes can differ in metadata chunks only), text files (HTML, SVG, JSON,
  Markdown, CSV, YAML, TXT) after replacing each run's own absolute folder with ``<RUN>`` and ISO-8601 date-times
  with ``<DATETIME>``; any other file by bytes.

A file present in one run only is a difference. Exit 0 when everything matches, 1 otherwise; a summary per class
is printed (and written as JSON with ``--json``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
from pathlib import Path

PRODUCT_ROOTS = ("data", "reports")
TEXT_SUFFIXES = {".html", ".svg", ".json", ".md", ".csv", ".yaml", ".yml", ".txt", ".tsv"}
TIMING_KEYS = frozenset({"seconds"})  # wall-clock seconds a product records about its own computation
DATETIME = re.compile(rb"\d{4}-\d{2}-\d{2}[T ]\d{2}:\d{2}(:\d{2}(\.\d+)?)?(Z|[+-]\d{2}:?\d{2})?")


def is_data_product(rel: str) -> bool:
    """Whether ``rel`` (a path relative to the run folder) must be byte-identical (see the module docstring)."""
    parts = rel.split("/")
    return (
        parts[0] == "data"
        or rel.startswith("reports/data/")
        or (rel.startswith("reports/tables/") and rel.endswith(".csv"))
    )


def products(run: Path) -> dict[str, Path]:
    """Relative path -> file, for every regular file under the product roots of ``run``."""
    out = {}
    for root in PRODUCT_ROOTS:
        for p in sorted((run / root).rglob("*")):
            if p.is_file() and not p.name.startswith("."):
                out[p.relative_to(run).as_posix()] = p
    return out


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _normalised_text(path: Path, run: Path) -> bytes:
    data = path.read_bytes()
    for form in {str(run), str(run.resolve())}:
        data = data.replace(form.encode(), b"<RUN>")
    return DATETIME.sub(b"<DATETIME>", data)


def _without_timing(obj):
    if isinstance(obj, dict):
        return {k: _without_timing(v) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, list):
        return [_without_timing(v) for v in obj]
    return obj


def _same_json_but_timing(a: Path, b: Path) -> bool:
    try:
        ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
    except (ValueError, UnicodeDecodeError):
        return False
    return ja != jb and _without_timing(ja) == _without_timing(jb)


def _same_pixels(a: Path, b: Path) -> bool:
    import numpy as np
    from matplotlib import image

    pa, pb = image.imread(a), image.imread(b)
    return pa.shape == pb.shape and bool(np.array_equal(pa, pb))


def compare(run_a: Path, run_b: Path) -> dict:
    """Compare the products of two runs by the rule of the module docstring.

    Returns
    -------
    dict
        ``data`` / ``other``: counts (``identical``, ``equal_normalised``, ``different``), ``only_in_a`` /
        ``only_in_b``: paths, ``different``: paths with the reason, ``normalised``: paths equal only after
        normalisation (with the rule that made them equal), ``ok``: bool.
    """
    pa, pb = products(run_a), products(run_b)
    res = {
        "run_a": str(run_a),
        "run_b": str(run_b),
        "only_in_a": sorted(set(pa) - set(pb)),
        "only_in_b": sorted(set(pb) - set(pa)),
        "different": {},
        "normalised": {},
        "data": {"identical": 0, "equal_normalised": 0, "different": 0},
        "other": {"identical": 0, "equal_normalised": 0, "different": 0},
    }
    for rel in sorted(set(pa) & set(pb)):
        a, b = pa[rel], pb[rel]
        same = a.stat().st_size == b.stat().st_size and sha256(a) == sha256(b)
        cls = "data" if is_data_product(rel) else "other"
        if same:
            res[cls]["identical"] += 1
            continue
        if cls == "data" and a.suffix.lower() == ".json" and _same_json_but_timing(a, b):
            res["data"]["equal_normalised"] += 1
            res["normalised"][rel] = f"JSON: equal without the wall-time keys {sorted(TIMING_KEYS)}"
            continue
        if cls == "data":
            res["data"]["different"] += 1
            res["different"][rel] = "data product: SHA-256 differs"
            continue
        suffix = a.suffix.lower()
        if suffix == ".png" and _same_pixels(a, b):
            res["other"]["equal_normalised"] += 1
            res["normalised"][rel] = "PNG: same pixels, bytes differ"
        elif suffix in TEXT_SUFFIXES and _normalised_text(a, run_a) == _normalised_text(b, run_b):
            res["other"]["equal_normalised"] += 1
            res["normalised"][rel] = "text: equal after <RUN> and <DATETIME> replacement"
        else:
            res["other"]["different"] += 1
            res["different"][rel] = f"{suffix or 'file'}: differs (also after normalisation)"
    res["ok"] = not (res["only_in_a"] or res["only_in_b"] or res["different"])
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_a", type=Path)
    ap.add_argument("run_b", type=Path)
    ap.add_argument("--json", type=Path, help="write the full result here")
    args = ap.parse_args(argv)
    for run in (args.run_a, args.run_b):
        if not all((run / r).is_dir() for r in PRODUCT_ROOTS):
            print(f"compare_products: error: {run}: no data/ and reports/ (not a finished run)", file=sys.stderr)
            return 2
    res = compare(args.run_a, args.run_b)
    if args.json:
        tmp = args.json.with_name(f".{args.json.name}.tmp")
        tmp.write_text(json.dumps(res, indent=1) + "\n")
        tmp.replace(args.json)
    d, o = res["data"], res["other"]
    print(
        f"data products (byte-identical required): {d['identical']} identical, "
        f"{d['equal_normalised']} equal without wall-time keys, {d['different']} different"
    )
    print(
        f"other report files: {o['identical']} identical, {o['equal_normalised']} equal after normalisation, "
        f"{o['different']} different"
    )
    for rel, why in res["normalised"].items():
        print(f"  normalised: {rel}: {why}")
    for rel in res["only_in_a"]:
        print(f"  only in {args.run_a}: {rel}")
    for rel in res["only_in_b"]:
        print(f"  only in {args.run_b}: {rel}")
    for rel, why in res["different"].items():
        print(f"  DIFFERENT: {rel}: {why}")
    print("products: SAME" if res["ok"] else "products: DIFFERENT")
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
