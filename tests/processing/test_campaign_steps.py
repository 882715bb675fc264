"""The campaign-wide processing rules run their steps (``analysis.processing.steps.processing_*``) through the light
runner (``analysis.jobs``): each rule names an existing step and passes every entry the step reads; a step run from
the command line writes its products and its log where the rule's spec and ``--log`` say."""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import h5py
import pandas as pd

from analysis.jobs import job_spec
from analysis.processing import steps

ROOT = Path(__file__).resolve().parents[2]
RULES = ROOT / "workflow" / "rules" / "processing.smk"
SAMPLE_SHEET = ROOT / "data" / "raw" / "sample" / "runs.tsv"


def _rule_blocks(text: str) -> dict:
    """``{rule name: its text}`` of the named rules of a .smk file (indented ``rule`` blocks included)."""
    heads = list(re.finditer(r"^\s*rule (\w+):\s*$", text, flags=re.M))
    ends = [m.start() for m in heads[1:]] + [len(text)]
    return {m.group(1): text[m.end() : end] for m, end in zip(heads, ends)}


def _section_names(block: str, section: str) -> set:
    """The keyword names of a rule's section (``input:``, ``output:``) or of its ``step_spec(...)`` call."""
    if section == "step_spec":
        start = block.index("step_spec(") + len("step_spec(")
        depth, end = 1, start
        while depth:
            depth += {"(": 1, ")": -1}.get(block[end], 0)
            end += 1
        body = block[start:end]
        indent = min(len(m.group(1)) for m in re.finditer(r"^( +)\w+=", body, flags=re.M))
        return {m.group(1) for m in re.finditer(rf"^ {{{indent}}}(\w+)=", body, flags=re.M)}
    m = re.search(rf"^( +){section}:\n((?:\1 +.*\n)+)", block, flags=re.M)
    return set(re.findall(r"^\s+(\w+)=", m.group(2), flags=re.M)) if m else set()


def _reads_names(block: str) -> set:
    """The entry names a rule's ``step_spec(reads=<function>)`` gives its job in place of the rule's inputs (files
    covered by batch summaries): the string keys of the dict the function in processing_common.smk returns."""
    m = re.search(r"reads=(\w+)", block)
    if not m:
        return set()
    common = (RULES.parent / "processing_common.smk").read_text()
    body = re.search(rf"^def {m.group(1)}\(.*?(?=^\S)", common, flags=re.M | re.S)
    assert body, f"step_spec(reads={m.group(1)}) names no function of processing_common.smk"
    return set(re.findall(r'"(\w+)":', body.group(0)))


def _job_reads(func) -> dict:
    """``{"params": names, "input": names, "output": names}`` that a step reads as ``job.<section>.<name>``."""
    import inspect
    import textwrap

    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    reads = {"params": set(), "input": set(), "output": set()}
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Attribute)
            and isinstance(node.value.value, ast.Name)
            and node.value.value.id == "job"
            and node.value.attr in reads
            and node.attr not in ("items", "get", "keys")
        ):
            reads[node.value.attr].add(node.attr)
    return reads


def test_every_campaign_rule_runs_a_step_that_gets_what_it_reads():
    blocks = _rule_blocks(RULES.read_text())
    converted = {name: b for name, b in blocks.items() if "step_job(" in b}
    assert set(converted) == {n for n in steps.__all__ if n.startswith("processing_")}  # one rule per step
    assert not any("script:" in b for b in blocks.values())
    for name, block in converted.items():
        target = re.search(r'step_job\("analysis\.processing\.steps:(\w+)"\)', block).group(1)
        assert target == name and target in steps.__all__, name
        reads = _job_reads(getattr(steps, target))
        assert reads["params"] <= _section_names(block, "step_spec"), (name, reads["params"])
        assert reads["input"] <= _section_names(block, "input") | _reads_names(block), (name, reads["input"])
        assert reads["output"] <= _section_names(block, "output"), (name, reads["output"])
    assert not list((ROOT / "workflow" / "scripts").glob("processing_*.py"))


def _h5(path, **attrs) -> str:
    with h5py.File(path, "w") as f:
        for k, v in attrs.items():
            f.attrs[k] = v
    return str(path)


def test_data_quality_step_from_the_command_line(tmp_path):
    """The data-quality step of the sample sheet: every run in the CSV, the runs not ok in the Markdown (an unusable
    one first), the count per status in the rule's log."""
    sheet = pd.read_csv(SAMPLE_SHEET, sep="\t", comment="#")
    runs = [str(r) for r in sheet["run_id"]]
    bad, flagged = runs[-1], runs[-2]
    interim = {r: _h5(tmp_path / f"{r}.h5", flags="[]", dead_wires="[]") for r in runs}
    interim[flagged] = _h5(tmp_path / f"{flagged}.h5", flags=json.dumps(["hot-wire 3 saturated"]), dead_wires="[]")
    processed = {bad: _h5(tmp_path / f"{bad}.p.h5", flags="[]", unusable="6 usable wires (< 7)")}
    out = {"csv": str(tmp_path / "tables" / "data_quality.csv"), "md": str(tmp_path / "tables" / "data_quality.md")}
    params = {"sheet": str(SAMPLE_SHEET), "interim": interim, "processed": processed}
    spec = job_spec("", {"batches": []}, out, params, sort_keys=False)
    log = tmp_path / "logs" / "data_quality.log"
    r = subprocess.run(
        [sys.executable, "-m", "analysis.jobs", "analysis.processing.steps:processing_data_quality", spec]
        + ["--log", str(log)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    df = pd.read_csv(out["csv"])
    assert list(df["run_id"]) == runs
    assert df.set_index("run_id").loc[[bad, flagged], "status"].tolist() == ["UNUSABLE", "flagged"]
    md = Path(out["md"]).read_text()
    assert md.startswith(f"# Data quality: {len(runs)} runs — {len(runs) - 2} ok, 1 flagged, 1 UNUSABLE")
    assert md.index(bad) < md.index(flagged) and runs[0] not in md  # the runs not ok, unusable first
    text = log.read_text()
    assert "processing_data_quality: done" in text
    assert re.search(rf"^ok\s+{len(runs) - 2}$", text, flags=re.M) and re.search(r"^UNUSABLE\s+1$", text, flags=re.M)
