"""The recovery report's partial reads give what the whole-file readers give (read_truth, read_interim, read_processed).

The recovery job reads one truth file, one interim file and one processed run per run of the campaign: it reads
only the datasets / attributes it uses. Each partial read is checked against the full reader of the same file.
"""

import numpy as np
import pytest

from analysis.processing import ProcessingError, ingest, pipeline
from analysis.processing import recovery as rec
from analysis.rigdata.truth import read_truth, write_truth

import synthetic_raw as syn


@pytest.fixture(scope="module")
def forced_files(tmp_path_factory):
    """Interim and processed files of the synthetic forced run of tests/processing/synthetic_raw.py."""
    root = tmp_path_factory.mktemp("p2_reads")
    run_dir, _ = syn.write_forced_run(root / "raw", "f001", duration_s=4.0)
    interim = ingest.write_interim(ingest.ingest_run(run_dir), root / "interim" / "f001.h5")
    p = pipeline.process_run(ingest.read_interim(interim), syn.king_fits(), mean_radius_m=syn.R_MEAN)
    processed = pipeline.write_processed(p, root / "runs" / "f001.h5")
    return root, interim, processed


def _truth_tree(rng, controller: bool) -> dict:
    tree = {
        "excitation": {"g_pq": rng.normal(size=(4, 4)) + 1j * rng.normal(size=(4, 4)), "signed_frequency": -0.35},
        "instruments": {"vane_coefficient_matrix": rng.normal(size=(33, 12)), "servo_damping": 0.7},
        "model": {
            "A": rng.normal(size=(10, 10)),
            "Bz": rng.normal(size=(10, 33)),
            "C": rng.normal(size=(33, 10)),
            "Dz": rng.normal(size=(33, 33)),
            "first_mode_frequency": 0.31,
            "first_mode_eigenvalue": -0.02 + 0.31j,
        },
        "stall": {"stall_time": 3.5, "model_stall_eigenvalue": 0.001 + 0.3j},
    }
    if controller:
        tree["controller"] = {"name": "DF", "gain": np.arange(3.0)}
    return tree


@pytest.mark.parametrize("controller", [False, True])
def test_truth_datasets_are_read_truths_values(tmp_path, controller):
    rng = np.random.default_rng(7)
    write_truth(tmp_path / "r1" / "truth.h5", _truth_tree(rng, controller))
    full = read_truth(tmp_path / "r1" / "truth.h5")
    names = rec.TF_TRUTH + ("model/first_mode_frequency", "stall/model_stall_eigenvalue", "model/not_there")
    part = rec._truth_datasets(tmp_path, "r1", names)
    assert set(part) == set(full)  # every top-level group, so that "controller" in tr answers the same
    assert ("controller" in part) is controller
    for name in names[:-1]:
        group, key = name.split("/")
        a, b = part[group][key], full[group][key]
        assert type(a) is type(b) and np.asarray(a).dtype == np.asarray(b).dtype
        np.testing.assert_array_equal(a, b)
    assert "not_there" not in part["model"]
    assert set(part["model"]) == {"A", "Bz", "C", "Dz", "first_mode_frequency"}


def test_vane_angles_are_read_interims(forced_files):
    root, interim, processed = forced_files
    want = ingest.read_interim(interim).vane_angles_deg
    got = ingest.read_vane_angles(interim)
    if want is None:
        assert got is None
    else:
        assert got.dtype == want.dtype
        np.testing.assert_array_equal(got, want)
    with pytest.raises(ProcessingError):
        ingest.read_vane_angles(processed)  # a processed run is not an interim file


def test_processed_header_is_read_processeds(forced_files):
    root, interim, processed = forced_files
    p = pipeline.read_processed(processed)
    h = pipeline.read_processed_header(processed)
    assert h == {"run_id": p.run_id, "run": p.run, "unusable": p.unusable, "has_reference": p.reference is not None}
    with pytest.raises(ProcessingError):
        pipeline.read_processed_header(interim)


def test_effective_truth_of_many_frequencies_is_one_call_per_frequency():
    """The stacked solve gives the same bits as one call per frequency, and both the state-space response."""
    from analysis import fourier

    rng = np.random.default_rng(11)
    tr = _truth_tree(rng, False)
    tr["model"]["A"] = rng.normal(size=(10, 10)) - 6 * np.eye(10)  # stable
    vanes = np.arange(12) * 30.0 + 15.0
    w = np.array([-1.7, -0.35, 0.0, 0.2, 0.45, 2.5])
    many = rec.effective_truth_tf(tr, w, 2, "signed", vanes)
    assert many.shape == (w.size, 4)
    one = np.array([rec.effective_truth_tf(tr, wi, 2, "co", vanes) for wi in w])
    np.testing.assert_array_equal(many, one)
    m = tr["model"]
    th = np.deg2rad(vanes)
    c = tr["instruments"]["vane_coefficient_matrix"] @ (fourier.synthesis_matrix(2, th) @ fourier.wave_phasor(2, 2))
    for k, wi in enumerate(w):  # G(i w) c = (C (i w I - A)^-1 Bz + Dz) c, by an explicit inverse
        y = (m["C"] @ np.linalg.inv(1j * wi * np.eye(10) - m["A"]) @ m["Bz"] + m["Dz"]) @ c
        yh, uh = fourier.to_complex_harmonics(y[:7]), fourier.to_complex_harmonics(c[:7])
        np.testing.assert_allclose(many[k], yh / uh[2], rtol=1e-10)
    assert rec.effective_truth_tf(tr, w[:0], 1, "signed", vanes).shape == (0, 4)
