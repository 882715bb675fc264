"""The model stage's workflow steps (analysis.model.steps) reached without Snakemake.

model_stall_points runs for real; model_thesis_comparison then compares its Table 4.1 and §4.2.1 rows with
config/thesis_reference.yaml (tolerances as in test_thesis_reproduction: 0.0025 in flow coefficient, 0.015 in
eigenvalues). The sweep products it reads are hand-made here with known answers (a zero whose real part is a
straight line in phi crosses at the line's root; a pole set with a known number inside 2 omega_r), so the rows
built from them are checked against those answers, not against the step's own output.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.config import load_config
from analysis.model import steps
from analysis.jobs import Job

ROOT = Path(__file__).resolve().parents[2]
CFG = load_config(ROOT / "config" / "config.yaml")["model"]
NUMERICS = {k: v for k, v in CFG.items() if k not in ("figures", "thesis_reference")}
REF_PATH = ROOT / CFG["thesis_reference"]
REF = yaml.safe_load(REF_PATH.read_text())


@pytest.fixture(scope="module")
def stall_points(tmp_path_factory):
    out = tmp_path_factory.mktemp("model_steps") / "stall_points.json"
    steps.model_stall_points(
        Job(input={"compressor": str(ROOT / CFG["compressor"])}, output={"json": str(out)}, params={"model": NUMERICS})
    )
    return out


def _sweep_products(d):
    """Hand-made sweep products with known answers."""
    phi = np.linspace(0.45, 0.52, 15)
    roots = {"uniform": 0.4641, "d08": 0.4672, "d19": 0.4855}  # zero_real = 2 (root - phi): NMP below the root
    zeros = pd.concat(
        [pd.DataFrame({"mean_flow": phi, "zero_real": 2.0 * (r - phi), "distortion": n}) for n, r in roots.items()]
    )
    zeros.to_csv(d / "zero.csv", index=False)
    (d / "ext.json").write_text(json.dumps({"pole_crossings_deg": [71.0, 229.0], "pole_max_deg": 136.0}))
    pd.DataFrame({"distortion": ["d08", "d19"], "loss_area_pct": [1.1, 4.0], "loss_mass_pct": [1.2, 4.3]}).to_csv(
        d / "loss.csv", index=False
    )
    # poles: 3 inside |lambda| < 2 with Im >= 0, one inside with Im < 0, two outside
    pz = pd.DataFrame(
        {
            "kind": ["pole"] * 6 + ["zero"],
            "real": [-0.3, 0.0, -0.2, -0.2, -1.9, -0.5, -0.1],
            "imag": [0.46, 0.38, 0.85, -0.85, 1.0, 2.5, 0.3],
        }
    )
    pz.to_csv(d / "pz.csv", index=False)
    return roots


def test_thesis_comparison_rows(stall_points, tmp_path):
    roots = _sweep_products(tmp_path)
    job = Job(
        input={
            "thesis_reference": str(REF_PATH),
            "stall_points": str(stall_points),
            "zero_sweep": str(tmp_path / "zero.csv"),
            "extent_sweep": str(tmp_path / "ext.json"),
            "peak_loss": str(tmp_path / "loss.csv"),
            "pole_zero": str(tmp_path / "pz.csv"),
        },
        output={"csv": str(tmp_path / "cmp.csv"), "md": str(tmp_path / "cmp.md")},
        params={"neutral": "d19"},
    )
    steps.model_thesis_comparison(job)
    df = pd.read_csv(tmp_path / "cmp.csv")
    assert (tmp_path / "cmp.md").is_file()
    row = {q: (t, s) for q, t, s in zip(df["quantity"], df["thesis"], df["stallscope"])}

    def find(*words):
        hits = [k for k in row if all(w in k for w in words)]
        assert len(hits) == 1, (words, hits)
        return row[hits[0]]

    for key, label in (("uniform", "uniform flow"), ("d08", "0.8 dynamic head"), ("d19", "1.9 dynamic head")):
        t, s = find("Table 4.1 XHG phi_stall", label)
        assert t == REF["table_4_1_xhg_stall"][key] and abs(s - t) < 0.0025
    for k, (re, im) in REF["eigenvalues_4_2_1"].items():
        n = k.removeprefix("lambda")
        assert abs(find(f"lambda_{n} real")[1] - re) < 0.015
        assert abs(find(f"lambda_{n} imaginary")[1] - im) < 0.015
    # the rows built from the hand-made sweeps carry their known answers
    assert find("§3.7 dominant zero", "uniform flow")[1] == pytest.approx(roots["uniform"], abs=1e-9)
    assert find("§3.7 dominant zero", "0.8 dynamic head")[1] == pytest.approx(roots["d08"], abs=1e-9)
    assert find("Table 6.1 dominant zero", "1.9 dynamic head")[1] == pytest.approx(roots["d19"], abs=1e-9)
    assert find("unstable from extent") == (REF["fig_3_7_extent_deg"]["unstable_from"], 71.0)
    assert find("unstable up to extent") == (REF["fig_3_7_extent_deg"]["unstable_to"], 229.0)
    assert find("most unstable extent")[1] == 136.0
    assert find("peak pressure rise loss", "mass-averaged", "1.9 dynamic head")[1] == 4.3
    assert find("modes inside the 2 omega_r circle") == (REF["modes_within_2_omega_r_5_1"], 3)


def test_stall_points_product(stall_points):
    doc = json.loads(stall_points.read_text())
    assert set(doc["stall_points"]) == set(CFG["distortions"])
    assert doc["settings"]["n_steady"] == CFG["n_steady"] and doc["settings"]["n_perturbation"] == CFG["n_perturbation"]
    # neutral stability: the least-stable non-trivial eigenvalue sits on the imaginary axis
    for rec in doc["stall_points"].values():
        assert abs(rec["eigenvalue"][0]) < 1e-6


def test_table_4_1_step_takes_the_experiment_column_from_the_reference(stall_points, tmp_path):
    job = Job(
        input={"stall_points": str(stall_points), "thesis_reference": str(REF_PATH)},
        output={"csv": str(tmp_path / "t41.csv"), "md": str(tmp_path / "t41.md")},
        params={"reference": "uniform"},
    )
    steps.model_table_4_1(job)
    text = (tmp_path / "t41.csv").read_text()
    for v in REF["table_4_1_experiment_stall"].values():
        assert f"{v:g}" in text


def test_model_and_sysid_scripts_only_call_their_step():
    import importlib

    for path in sorted((ROOT / "workflow" / "scripts").glob("*.py")):
        stage = path.stem.split("_")[0]
        if stage not in ("model", "sysid"):
            continue
        lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
        assert len(lines) <= 10, path
        assert f"run(snakemake, {path.stem}" in path.read_text(), path
        assert callable(getattr(importlib.import_module(f"analysis.{stage}.steps"), path.stem)), path
