"""The model part of the workflow: config keys, schema and the DAG of the model rules (dry run only)."""

import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from analysis.model import Distortion
from analysis.model.sweeps import ModelSettings, distortions_from_config, extent_sweep

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def model_config():
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["model"]


def test_config_matches_schema_and_settings(model_config):
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "model.schema.yaml").read_text())
    jsonschema.validate(model_config, schema)
    st = ModelSettings.from_config(model_config)
    assert (st.n_steady, st.n_perturbation) == (model_config["n_steady"], model_config["n_perturbation"])
    assert st.zero_band == tuple(model_config["dominant_zero_band"])
    assert st.tol == model_config["steady_tolerance"] and st.max_harmonic == model_config["stall_mode_max_harmonic"]
    dists = distortions_from_config(model_config["distortions"])
    assert dists["uniform"].is_uniform and dists["d19"].magnitude == 1.9 and dists["d08"].extent_deg == 120.0
    figs = model_config["figures"]
    for key in ("extent_sweep", "eigenvalue_map", "travelling_wave", "pole_zero"):
        assert figs[key]["distortion"] in dists
    assert set(figs["mode_shapes"].values()) <= set(dists)


def test_sweep_keeps_the_callers_order(compressor, coarse):
    unsorted = [120.0, 0.0, 360.0, 60.0]
    sw = extent_sweep(compressor, 1.9, 0.465, unsorted, settings=coarse)
    assert sw.values.tolist() == unsorted and sw.extent_deg.tolist() == unsorted
    ref = extent_sweep(compressor, 1.9, 0.465, sorted(unsorted), settings=coarse)
    order = np.argsort(unsorted)
    assert sw.pole[order] == pytest.approx(ref.pole, abs=1e-10)
    assert sw.zero[order] == pytest.approx(ref.zero, abs=1e-10)


def test_model_rules_dry_run():
    snakemake = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which("snakemake")
    if snakemake is None:
        pytest.skip("snakemake not installed")
    targets = [
        "reports/tables/thesis_comparison.csv",
        "reports/figures/fig_3_4.png",
        "reports/figures/fig_3_6.png",
        "reports/figures/fig_4_10.png",
        "reports/figures/fig_4_8.png",
        "reports/tables/table_3_2.md",
    ]
    res = subprocess.run(
        [snakemake, "-n", "--forceall", *targets], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr[-2000:]
    # the model stage's figures and tables are one job (model_products: fewer, fatter jobs, issue 11)
    for rule in ("model_stall_points", "model_products", "model_thesis_comparison"):
        assert rule in res.stdout
