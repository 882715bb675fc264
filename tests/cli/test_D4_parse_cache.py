"""The workflow parse's cache (analysis.config.cached_json): the validated config and the campaign plan read back
from ``.snakemake/stallscope/parse/`` are what the validator and the run-sheet reader compute, a change of what
they depend on is a new entry, and a parse served from the cache imports neither jsonschema nor pandas."""

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

from analysis.config import CACHE_KEEP, cached_json, load_yaml, validate_config
from analysis.processing.campaign import campaign_plan, figure_selection, opsets, plan_batches
from analysis.rigdata.formats import read_run_sheet

ROOT = Path(__file__).resolve().parents[2]
SHEETS = ROOT / "config" / "campaigns"
BATCHES = {"record_s": 600.0, "max_runs": 64}
SIM_BATCHES = {"record_s": 1200.0, "max_runs": 128}


def _same(a, b) -> bool:
    """Equal values of equal types (NaN equal to NaN), recursively: what a JSON round trip must keep."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


def _direct_plan(sheet_path, main="d19"):
    """The plan as the parse computed it before the cache: the reader and the planning functions."""
    sheet = read_run_sheet(sheet_path)
    return {
        "rows": sheet.to_dict("records"),
        "batches": plan_batches(sheet, **BATCHES),
        "simulate_batches": plan_batches(sheet, **SIM_BATCHES, group_by="kind"),
        "opsets": opsets(sheet),
        "selection": figure_selection(sheet, main),
    }


def test_campaign_plan_from_the_cache_is_the_direct_plan(tmp_path):
    for name in ("ci", "thesis"):
        direct = _direct_plan(SHEETS / f"{name}.tsv")
        args = dict(batches=BATCHES, simulate_batches=SIM_BATCHES, main_distortion="d19", cache=tmp_path)
        first = campaign_plan(SHEETS / f"{name}.tsv", **args)  # computed, then kept
        second = campaign_plan(SHEETS / f"{name}.tsv", **args)  # read back
        assert _same(first, direct) and _same(second, direct), name
        assert any(math.isnan(v) for r in second["rows"] for v in r.values() if isinstance(v, float))
    assert len(list(tmp_path.glob("plan-*.json"))) == 2


def test_a_changed_sheet_is_a_new_plan(tmp_path):
    lines = (SHEETS / "ci.tsv").read_text().splitlines(keepends=True)
    sheet = tmp_path / "runs.tsv"
    sheet.write_text("".join(lines))
    args = dict(batches=BATCHES, simulate_batches=None, main_distortion="d19", cache=tmp_path / "cache")
    full = campaign_plan(sheet, **args)
    sheet.write_text("".join(lines[:-1]))  # the last run withdrawn
    shorter = campaign_plan(sheet, **args)
    assert len(shorter["rows"]) == len(full["rows"]) - 1
    assert _same(shorter["rows"], read_run_sheet(sheet).to_dict("records"))
    assert shorter["simulate_batches"] == {}
    assert len(list((tmp_path / "cache").glob("plan-*.json"))) == 2


def test_validated_config_from_the_cache_is_the_validated_config(tmp_path):
    raw = load_yaml(ROOT / "config" / "config.yaml")
    direct = validate_config(copy.deepcopy(raw))
    for _ in range(2):  # computed and kept, then read back; filled in place
        cfg = copy.deepcopy(raw)
        assert validate_config(cfg, cache=tmp_path) is cfg
        assert _same(cfg, direct)
    other = copy.deepcopy(raw)
    other["processing"]["n_harmonics"] = raw["processing"]["n_harmonics"] - 1
    assert validate_config(other, cache=tmp_path)["processing"]["n_harmonics"] == raw["processing"]["n_harmonics"] - 1
    assert len(list(tmp_path.glob("config-*.json"))) == 2


def test_a_value_json_would_change_is_not_kept(tmp_path):
    assert cached_json(tmp_path, "x", ["k"], lambda: {1: "a"}) == {1: "a"}  # an int key comes back a str
    assert cached_json(tmp_path, "x", ["k"], lambda: {"a": (1, 2)}) == {"a": (1, 2)}  # a tuple comes back a list
    assert not list(tmp_path.glob("x-*.json"))
    assert cached_json(tmp_path, "x", ["k"], lambda: {"a": [1, 2.5, None, True]}) == {"a": [1, 2.5, None, True]}
    (kept,) = tmp_path.glob("x-*.json")
    assert json.loads(kept.read_text()) == {"a": [1, 2.5, None, True]}
    kept.write_text("{trunc")  # unreadable: computed again
    assert cached_json(tmp_path, "x", ["k"], lambda: 7) == 7
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    assert cached_json(blocked / "cache", "x", ["k"], lambda: [1]) == [1]  # a folder that cannot be made: no cache


def test_only_the_newest_values_of_a_kind_are_kept(tmp_path):
    for k in range(CACHE_KEEP + 3):
        assert cached_json(tmp_path, "y", [str(k)], lambda k=k: k) == k
    assert len(list(tmp_path.glob("y-*.json"))) == CACHE_KEEP
    assert cached_json(tmp_path, "y", [str(CACHE_KEEP + 2)], lambda: "recomputed") == CACHE_KEEP + 2  # kept


def test_a_parse_served_from_the_cache_imports_neither_jsonschema_nor_pandas(tmp_path):
    script = f"""
import sys
from pathlib import Path
from analysis.config import load_yaml, validate_config
from analysis.processing.campaign import campaign_plan
cfg = validate_config(load_yaml({str(ROOT / "config" / "config.yaml")!r}), cache={str(tmp_path)!r})
plan = campaign_plan({str(SHEETS / "thesis.tsv")!r}, batches={BATCHES!r}, simulate_batches={SIM_BATCHES!r},
                     main_distortion="d19", cache={str(tmp_path)!r})
print(len(plan["rows"]), cfg["workflow"]["batch_max_runs"], "jsonschema" in sys.modules, "pandas" in sys.modules)
"""
    runs = [
        subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=True)
        for _ in range(2)
    ]
    assert runs[0].stdout.split() == ["657", "64", "True", "True"]  # computed: the validator and the reader
    assert runs[1].stdout.split() == ["657", "64", "False", "False"]  # from the cache
