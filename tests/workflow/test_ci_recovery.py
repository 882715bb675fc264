"""Ground-truth recovery on the simulated ``ci`` campaign (the only processing tests that read the truth), from the
products of the session's ``ci`` workflow run (one processing chain per session)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from analysis.config import load_config
from analysis.processing import stages
from analysis.processing.campaign import opsets
from analysis.processing.spectra import first_mode_from_psd
from analysis.processing.stall import prestall_analysis
from analysis.processing import recovery as rec

pytestmark = pytest.mark.slow
PROC = {"compressor": "config/compressors/mit_three_stage.yaml", "rig": "config/rigs/mit_three_stage.yaml"}
#: the project's processing settings as the workflow validates them (the schemas' defaults filled in)
PROC_CFG = load_config(Path(__file__).resolve().parents[2] / "config" / "config.yaml")["processing"]


def _runs(sheet, kind, **match) -> list[str]:
    """Run ids of ``kind`` whose columns equal ``match``."""
    rows = sheet[sheet["kind"] == kind]
    for col, val in match.items():
        rows = rows[rows[col] == val]
    return list(rows["run_id"])


@pytest.fixture(scope="session")
def ci_processed(ci_run):
    """The processing chain's products of the ``ci`` workflow (tests/workflow/conftest.py: ingest -> calibration ->
    harmonics -> spectra -> FRDs, run by ``snakemake -j2`` in the session's scratch checkout) and the simulator's
    truth beside them: the chain runs once per session, for the workflow tests and these."""
    from analysis.rigdata.formats import read_run_sheet
    from analysis.rigdata.frd import read_frd

    work, proc = ci_run
    assert proc.returncode == 0, proc.stderr[-3000:]
    out, sim = work / "data" / "processed" / "ci", work / "data" / "simulated" / "ci"
    sheet = read_run_sheet(sim / "raw" / "runs.tsv")
    ci = SimpleNamespace(raw=sim / "raw", truth=sim / "truth", runs=lambda kind, **match: _runs(sheet, kind, **match))
    kinds = sheet.set_index("run_id")["kind"]
    dyn = [r for r in sheet["run_id"] if kinds[r] in ("noise", "forced", "stall")]
    spectra = {r: stages.load_spectrum(out / "spectra" / f"{r}.npz") for r in ci.runs("noise") + ci.runs("stall")}
    frds = {name: read_frd(out / "frd" / f"{name}.npz") for name in opsets(sheet)}
    return SimpleNamespace(
        out=out, interim=work / "data" / "interim" / "ci", spectra=spectra, frds=frds, dyn=dyn, ci=ci
    )


def test_kings_law_within_1pct_rms(ci_processed):
    r = rec.kings_recovery(ci_processed.out / "calibration.json", ci_processed.ci.truth, ci_processed.dyn[0])
    assert all(w["ok"] for w in r["wires"])
    assert r["rms_pct_max"] < 1.0, r


def test_first_mode_frequency_from_psd(ci_processed):
    from analysis.rigdata.truth import read_truth

    checked = 0
    for rid in ci_processed.ci.runs("noise", controller="none"):
        tr = read_truth(ci_processed.ci.truth / rid / "truth.h5")
        fm = first_mode_from_psd(ci_processed.spectra[rid])
        assert abs(fm - float(tr["model"]["first_mode_frequency"])) < 0.02, (rid, fm)
        checked += 1
    assert checked >= 1


def test_phase_speed_of_harmonic_1_before_stall(ci_processed):
    """Open-loop stall runs (Fig. 4.14): the pre-stall phase speed of harmonic 1 is the model's first-mode
    frequency at the stall point. A closed-loop stall run's wave is the closed loop's mode, not the open-loop
    model's (its stall flow is checked against the model's closed loop in tests/rig/test_rig_control.py)."""
    from analysis.processing.pipeline import read_processed
    from analysis.rigdata.truth import read_truth

    open_loop = ci_processed.ci.runs("stall", controller="none")
    assert open_loop
    for rid in open_loop:
        p = read_processed(ci_processed.out / "runs" / f"{rid}.h5")
        k = stages.stall_index(p, 0.15)
        tr = read_truth(ci_processed.ci.truth / rid / "truth.h5")
        assert abs(k / p.fs - float(tr["stall"]["stall_time"])) < 0.2
        _, _, _, speeds = prestall_analysis(p, k, PROC_CFG["stall"])
        model = float(np.imag(complex(tr["stall"]["model_stall_eigenvalue"])))
        assert abs(speeds[1] - model) < 0.03, (speeds, model)


def _tf(ci_processed):
    return rec.tf_recovery(
        sorted((ci_processed.out / "frd").glob("*.npz")), ci_processed.ci.truth, ci_processed.interim
    )


def test_transfer_function_points_within_their_std(ci_processed):
    t = _tf(ci_processed)
    assert t["n_strong"] >= 2
    assert t["fraction_within"] >= 0.95, [(p["run_id"], p["p"], p["z"]) for p in t["points"]]


def test_reported_stds_describe_the_errors(ci_processed):
    """For right STDs (std^2 = E|error|^2, Eq. C.13) the mean of |error|^2/std^2 is 1, with a sampling spread of
    1/sqrt(n) for complex Gaussian errors. Bar: within 1 +/- (3/sqrt(n) + 0.3), i.e. STDs right to about 15 %
    (the thesis campaign: 1.17 over 890 points, rising with frequency; the ci campaign 1.05 over 80)."""
    c = _tf(ci_processed)["std_calibration"]
    assert c["n"] >= 20
    assert abs(c["mean_z2"] - 1.0) < 3 / np.sqrt(c["n"]) + 0.3, c
    assert c["fraction_beyond_gaussian"] == pytest.approx(np.exp(-(2.5**2)))


def test_transfer_function_points_within_std_plus_3pct(ci_processed):
    t = _tf(ci_processed)
    strong = [p for p in t["points"] if p["truth_db"] > -40 and p["separable"]]
    assert strong
    for p in strong:
        err = abs(complex(*p["measured"]) - complex(*p["truth"]))
        assert err <= 2.5 * p["std"] + 0.03 * abs(complex(*p["truth"])), p


def test_closed_loop_direct_biased_indirect_at_reference(ci_processed):
    rid = ci_processed.ci.runs("forced", controller="DF")[0]
    r = rec.closed_loop_direct_vs_indirect(
        ci_processed.out / "runs" / f"{rid}.h5",
        ci_processed.ci.truth,
        ci_processed.interim,
        anti_alias=PROC_CFG["transfer"]["anti_alias"],
    )
    assert r["median_rel_error_direct"] > 0.5  # u -> y under feedback: biased (thesis App. C.2)
    # one reference only: the loop-driven conjugate/other channels (~13 %, ~6 %) remain in the estimate
    assert r["rel_error_indirect"] < 0.2
    assert r["rel_error_indirect"] < 0.2 * r["median_rel_error_direct"]


def test_closed_loop_reference_set_separable(ci_processed):
    """With the 7-run reference set the DF opset is solved as a full matrix (no longer flagged not separable)."""
    frd = next(f for n, f in ci_processed.frds.items() if n.endswith("_DF"))
    assert frd.separable is not None and frd.separable[np.isfinite(frd.response)].all()
    assert not any("not separable" in f for f in frd.flags)
    assert len(frd.metadata["reference_sets"]) == 2  # +-0.4 omega_r
    assert frd.direct is not None and np.isfinite(frd.direct).any()
    # the FRD format reader of the sysid stage still reads it
    from analysis.rigdata.frd import read_frd

    d = read_frd(ci_processed.out / "frd" / f"{frd.metadata['opset']}.npz")
    assert np.asarray(d.response).shape == frd.response.shape


def test_closed_loop_mimo_indirect_unbiased_direct_biased(ci_processed):
    """Issue 4 bar: on the ci reference set (7 closed-loop runs at 0.4 omega_r, DF controller) the MIMO indirect
    estimate G2 G1^-1 matches the truth within 2.5 reported STDs for every entry with |G| > -40 dB, while the
    direct H1 u -> y estimate of the same runs is off by far more (> 20 % and > 5 STD on g_11)."""
    name = next(n for n in ci_processed.frds if n.endswith("_DF"))
    res = rec.closed_loop_mimo_recovery(
        [ci_processed.out / "frd" / f"{name}.npz"], ci_processed.ci.truth, ci_processed.interim
    )
    assert {round(m["frequency"], 2) for m in res} == {-0.4, 0.4}
    for m in res:
        assert m["n_strong"] >= 10
        bad = [(e["p"], e["j"], round(e["z_indirect"], 2)) for e in m["entries"] if e["z_indirect"] > 2.5]
        assert not bad, (m["frequency"], bad)
        assert m["indirect_median_rel_error"] < 0.1
        assert m["direct_median_rel_error"] > 0.5
        assert m["direct_median_rel_error"] > 5 * m["indirect_median_rel_error"]
        g = m["g11"]
        assert g["z_indirect"] <= 2.5 and g["rel_error_indirect"] < 0.1
        assert g["rel_error_direct"] > 0.2
    strong = next(m for m in res if m["frequency"] > 0)["g11"]  # co-rotating g_11 (+4.7 dB): the first mode
    assert strong["z_direct"] > 5


def test_bad_input_reported_in_run_report(ci_processed, tmp_path):
    """A dead wire and an ADC drop-out burst injected into a copy of a ci forced run: logged and in the report."""
    import shutil

    import h5py

    from analysis.processing.run_report import write_run_report

    rid = ci_processed.ci.runs("forced", controller="none")[0]
    run_dir = tmp_path / "raw" / rid
    shutil.copytree(ci_processed.ci.raw / rid, run_dir)
    with h5py.File(run_dir / "hotwire.h5", "r+") as f:
        d = f["acquisition/hotwire/data"]
        counts = d[()]
        counts[:, 4] = counts[0, 4]  # dead wire: no signal variation
        counts[1000:1050, :] = 0  # drop-out burst on every channel
        d[...] = counts
    rig = stages.rig_settings(PROC)
    flags = stages.run_ingest(run_dir, tmp_path / "interim" / f"{rid}.h5")
    assert any("dead" in f for f in flags) and any("ADC rail" in f for f in flags)
    p = stages.run_process(
        tmp_path / "interim" / f"{rid}.h5",
        ci_processed.out / "calibration.json",
        tmp_path / "runs" / f"{rid}.h5",
        mean_radius_m=rig["mean_radius_m"],
        hw_cfg=rig["hotwire"],
        vane_sector_deg=rig["vane_sector_deg"],
    )
    assert not p.valid[4]
    html_path = write_run_report(
        {
            "interim": tmp_path / "interim" / f"{rid}.h5",
            "calibration": ci_processed.out / "calibration.json",
            "processed": tmp_path / "runs" / f"{rid}.h5",
        },
        tmp_path / "report.html",
        {},
    )
    text = html_path.read_text()
    assert "found dead" in text and "ADC rail" in text and "uses 15 of 16 wires" in text
    assert "Transfer-function point" in text and "non-finite" in text
