"""The fat jobs of the model and control stages (analysis.jobs.run_parts): each part's step sees the job its
own rule gave it before — the fat job's inputs, its own outputs under their short names, the shared params with its
own settings — and the rule files name every product exactly once."""

import json
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from analysis.config import load_config
from analysis.control import steps as control_steps
from analysis.jobs import Job, run_parts
from analysis.model import steps

ROOT = Path(__file__).resolve().parents[2]


def _recorder(seen, part):
    def step(job):
        seen.append((part, dict(job.input.items()), dict(job.output.items()), dict(job.params.items()), job.name))

    return step


def test_each_part_gets_its_outputs_and_settings():
    seen = []
    job = Job(
        input={"compressor": "c.yaml", "stall_points": "sp.json"},
        output={"a__png": "a.png", "a__data": "a.csv", "b__csv": "b.csv", "b__md": "b.md"},
        params={"model": {"n_steady": 32}, "parts": {"b": {"figure": {"x": 1}}, "a": {}}},
        name="fat",
    )
    run_parts(job, {"a": _recorder(seen, "a"), "b": _recorder(seen, "b")})
    assert [s[0] for s in seen] == ["b", "a"]  # the order of params.parts
    b, a = seen
    assert b[1] == a[1] == {"compressor": "c.yaml", "stall_points": "sp.json"}
    assert b[2] == {"csv": "b.csv", "md": "b.md"} and a[2] == {"png": "a.png", "data": "a.csv"}
    assert b[3] == {"model": {"n_steady": 32}, "figure": {"x": 1}} and a[3] == {"model": {"n_steady": 32}}
    assert (b[4], a[4]) == ("fat:b", "fat:a")


def test_unknown_part_is_refused():
    job = Job(output={}, params={"parts": {"nope": {}}}, name="fat")
    with pytest.raises(ValueError, match="unknown part 'nope'"):
        run_parts(job, {"a": lambda j: None})


def test_table_parts_write_their_products(tmp_path):
    """Tables 3.2 and 4.1 through model_products: the compressor file's numbers and the stall points' flows."""
    cfg = load_config(ROOT / "config" / "config.yaml")["model"]
    comp = yaml.safe_load((ROOT / cfg["compressor"]).read_text())
    points = tmp_path / "sp.json"
    rec = {"eigenvalue": [0.0, 0.4], "modes": []}
    points.write_text(
        json.dumps(
            {
                "stall_points": {
                    "uniform": {"mean_flow": 0.46, "label": "uniform flow", **rec},
                    "d19": {"mean_flow": 0.49, "label": "1.9", **rec},
                }
            }
        )
    )
    out = {f"{p}__{e}": str(tmp_path / f"{p}.{e}") for p in ("table_3_2", "table_4_1") for e in ("csv", "md")}
    job = Job(
        input={
            "compressor": str(ROOT / cfg["compressor"]),
            "stall_points": str(points),
            "thesis_reference": str(ROOT / cfg["thesis_reference"]),
        },
        output=out,
        params={"model": {}, "parts": {"table_3_2": {}, "table_4_1": {"reference": "uniform"}}},
    )
    steps.model_products(job)
    assert all(Path(p).is_file() for p in out.values())
    t32 = pd.read_csv(out["table_3_2__csv"]).set_index("symbol")["value"]
    for key in ("mu_r", "mu_s", "mu_a", "mu_i"):
        assert float(t32[key]) == pytest.approx(comp["geometry"][key], rel=1e-12)
    t41 = pd.read_csv(out["table_4_1__csv"])
    assert sorted(t41["phi_stall_xhg_stallscope"]) == pytest.approx([0.46, 0.49], rel=1e-15)


@pytest.mark.parametrize(
    "smk, step_module, parts",
    [
        ("model.smk", steps, {"MODEL_FIGURE_PARTS": steps._FIGURE_STEPS, "MODEL_TABLE_PARTS": steps._TABLE_STEPS}),
        ("control.smk", control_steps, {"CONTROL_PARTS": control_steps._PARTS, "LQG_PARTS": control_steps._LQG_PARTS}),
    ],
)
def test_rule_parts_have_steps(smk, step_module, parts):
    """Every part named in the rule file has a step (the part names are the dicts' top-level keys)."""
    text = (ROOT / "workflow" / "rules" / smk).read_text()
    for table, known in parts.items():
        block = text.split(f"{table} = {{", 1)[1].split("\n}\n", 1)[0]
        names = re.findall(r'^    "(\w+)": \{', block, flags=re.M)
        assert names and set(names) == set(known), (table, names)


def test_setup_keys_match_the_rule_file():
    """The LQG designs shared in a job key on the ``control:`` keys the rules pass to every product."""
    from analysis.control.products import SETUP_KEYS

    text = (ROOT / "workflow" / "rules" / "control.smk").read_text()
    keys = re.search(r"^CONTROL_SETUP_KEYS = \((.*)\)$", text, flags=re.M).group(1)
    assert tuple(k.strip().strip('"') for k in keys.split(",")) == SETUP_KEYS
