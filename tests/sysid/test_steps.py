"""The sysid stage's workflow steps and its truth reader, reached without Snakemake.

Independent expectations: the parameter values written into truth files (analysis.rigdata.truth.write_truth),
and the model's own dominant g_11 pole, which the fit of its noisy FRD must recover within the configured
pole tolerance (thesis §4.4: the identified first mode agrees with the model's).
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.config import load_config
from analysis.rigdata.truth import write_truth
from analysis.jobs import Job
from analysis.sysid import steps
from analysis.sysid.validation import uniform_flow_truth

ROOT = Path(__file__).resolve().parents[2]
CONFIG = load_config(ROOT / "config" / "config.yaml")
XI = {"m": 1.75, "lam": 0.68, "mu": 1.01, "tau": 0.3}


def _truth(path, xi):
    tree = {"other": {"x": 1.0}}
    if xi is not None:
        tree["uniform_flow_parameters"] = {k: (v, "1") for k, v in xi.items()}
    return write_truth(path, tree)


def test_uniform_flow_truth_reads_what_the_simulator_wrote(tmp_path):
    a, b = _truth(tmp_path / "a" / "truth.h5", XI), _truth(tmp_path / "b" / "truth.h5", XI)
    assert uniform_flow_truth([a, b]) == XI
    c = _truth(tmp_path / "c" / "truth.h5", {**XI, "m": 1.8})
    assert uniform_flow_truth([a, c]) is None  # the runs disagree
    d = _truth(tmp_path / "d" / "truth.h5", None)
    assert uniform_flow_truth([a, d]) is None  # a run without the group
    assert uniform_flow_truth([]) is None  # recorded campaign: no truth files


def test_model_frd_fit_and_pole_table_recover_the_model_pole(tmp_path):
    model = {k: v for k, v in CONFIG["model"].items() if k not in ("figures", "thesis_reference")}
    model.update(n_steady=16, n_perturbation=8)  # a smaller model: the same chain, faster
    syn = dict(
        CONFIG["sysid"]["synthetic"],
        harmonics=[0, 1],
        n_frequencies=40,
        points={"d19_0.500": {"distortion": "d19", "mean_flow": 0.5}},
    )
    fit = CONFIG["sysid"]["fit"]
    frd, fits = tmp_path / "d19_0.500.npz", tmp_path / "d19_0.500.json"
    comp = str(ROOT / CONFIG["model"]["compressor"])
    steps.sysid_model_frd(
        Job(
            input={"compressor": comp},
            output={"frd": str(frd)},
            params={"model": model, "synthetic": syn},
            wildcards={"point": "d19_0.500"},
        )
    )
    steps.sysid_fit(Job(input={"frd": str(frd)}, output={"json": str(fits)}, params={"fit": fit}))
    assert json.loads(fits.read_text())["fits"]["g_11"]["status"] == "ok"
    out = {k: str(tmp_path / f"f.{k}") for k in ("png", "svg")} | {
        "csv": str(tmp_path / "t.csv"),
        "md": str(tmp_path / "t.md"),
    }
    steps.sysid_pole_zero(
        Job(
            input={"frds": [str(frd)], "fits": [str(fits)]},
            output=out,
            params={"points": ["d19_0.500"], "figure": {"point": "d19_0.500", "radius": 3.0}, "fit": fit},
        )
    )
    row = pd.read_csv(out["csv"]).iloc[0]
    # the model's dominant g_11 pole, from the model directly (not from the step)
    from analysis.model import Compressor, Distortion, ModelSettings
    from analysis.sysid.campaign import dominant_pole

    lin = ModelSettings.from_config(model).linear(
        Compressor.from_yaml(comp), Distortion.from_config(model["distortions"]["d19"]), 0.5
    )
    m1 = dominant_pole(lin, 1, 1)
    assert np.isclose(row["model_re"], m1.real) and np.isclose(row["model_im"], m1.imag)
    assert abs(complex(row["identified_re"], row["identified_im"]) - m1) <= fit["pole_tolerance"]
    assert bool(row["within_tolerance"])
