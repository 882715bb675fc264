"""The campaign fits split into one job per operating-point set (sysid_fit_opset) and a gather (sysid_fit_campaign).

Independent expectations: the model's own dominant g_11 pole, which each set's fit must recover within the pole
tolerance; and the products of the one-job computation (every FRD fitted in turn by fit_campaign_frd, the rows
tabulated, the summaries written), which the gather of the per-set jobs must reproduce byte for byte.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.jobs import Job
from analysis.report.io import write_json, write_table
from analysis.rigdata.frd import FRD, write_frd
from analysis.sysid import steps

ROOT = Path(__file__).resolve().parents[2]
ORDERS = [1, 6]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """Two processing-style FRD files (harmonics 0 and 1, model-generated, 1 % noise) and the model settings."""
    yaml = pytest.importorskip("yaml")
    from analysis.model import Compressor, Distortion, ModelSettings
    from analysis.sysid.campaign import model_frd

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["model"]
    cfg = dict(cfg, n_steady=8, n_perturbation=4, compressor=str(ROOT / cfg["compressor"]))
    comp = Compressor.from_yaml(cfg["compressor"])
    w = np.geomspace(0.05, 3, 30)
    folder = tmp_path_factory.mktemp("frd")
    paths = []
    # names whose sort order differs from that of their file names ("a x2" < "a" as files: " " < ".")
    for k, (name, phi) in enumerate([("a", 0.5), ("a x2", 0.52)]):
        lin = ModelSettings.from_config(cfg).linear(comp, Distortion.uniform(), phi)
        f = model_frd(lin, np.concatenate([-w[::-1], w]), (0, 1), noise_rel=0.01, seed=11 + k)
        meta = {"opset": name, "distortion": "uniform", "mean_flow": phi, "controller": "none", "harmonics": [0, 1]}
        paths.append(str(write_frd(folder / f"{name}.npz", FRD(f.frequency, f.response, f.std, meta))))
    return sorted(paths), cfg


def _one_job_products(frds, cfg, folder):
    """What the one-job sysid_fit_campaign wrote: fit_campaign_frd of every FRD in turn, tabulated."""
    from analysis.sysid.campaign import fit_campaign_frd

    results, rows = {}, []
    for path in frds:
        results[path], row = fit_campaign_frd(path, range(ORDERS[0], ORDERS[1] + 1), cfg, cfg["compressor"], 0.02)
        rows.append(row)
    write_table(pd.DataFrame(rows, columns=steps._CAMPAIGN_G11_COLUMNS), folder / "table.csv")
    write_json(results, folder / "fits.json")
    return [folder / "table.csv", folder / "table.md", folder / "fits.json"]


def _split_products(frds, cfg, folder):
    """The per-set jobs (in reverse order: they run in any order) and the gather over them in FRD-path order."""
    fit = {"orders": ORDERS, "pole_tolerance": 0.02}
    outs = [folder / f"opset_{k}.json" for k in range(len(frds))]
    for path, out in reversed(list(zip(frds, outs))):
        steps.sysid_fit_opset(
            Job(
                input={"frd": path, "compressor": cfg["compressor"]},
                output={"_0": str(out)},
                params={"fit": fit, "model": cfg},
            )
        )
    csv, js = folder / "table.csv", folder / "fits.json"
    steps.sysid_fit_campaign(
        Job(
            input={"fits": [str(o) for o in outs]},
            output={"json": str(js), "csv": str(csv), "md": str(folder / "t.md")},
        )
    )
    return [csv, csv.with_suffix(".md"), js]


def test_gathered_opset_fits_are_the_one_job_products(campaign, tmp_path):
    frds, cfg = campaign
    (tmp_path / "one").mkdir()
    (tmp_path / "split").mkdir()
    one = _one_job_products(frds, cfg, tmp_path / "one")
    split = _split_products(frds, cfg, tmp_path / "split")
    for a, b in zip(one, split):
        assert a.read_bytes() == b.read_bytes(), (a.name, b.name)
    fits = json.loads(split[2].read_text())
    assert list(fits) == frds  # keyed and ordered by FRD path
    table = pd.read_csv(split[0])
    assert list(table["opset"]) == ["a x2", "a"]
    # independent check: each set's identified first mode is the model's dominant g_11 pole
    assert table["within_tolerance"].all(), table[["opset", "distance", "cd_distance"]]


def test_gather_of_no_sets_writes_the_placeholder_row(tmp_path):
    csv = tmp_path / "t.csv"
    steps.sysid_fit_campaign(
        Job(
            input={"fits": []}, output={"json": str(tmp_path / "f.json"), "csv": str(csv), "md": str(tmp_path / "t.md")}
        )
    )
    assert pd.read_csv(csv)["opset"].tolist() == ["(no measured FRD files)"]
    assert json.loads((tmp_path / "f.json").read_text()) == {}
