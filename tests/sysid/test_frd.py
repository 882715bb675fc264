import json

import numpy as np
import pytest

from analysis.rigdata.frd import FRD, read_frd, write_frd


def test_npz_roundtrip(tmp_path):
    w = np.linspace(-2, 2, 9)
    g = (np.arange(2 * 1 * 9) + 1j).reshape(2, 1, 9)
    frd = FRD(w, g, np.full(g.shape, 0.1), {"phi": 0.47})
    p = write_frd(tmp_path / "a.npz", frd)
    back = read_frd(p)
    np.testing.assert_array_equal(back.response, g)
    np.testing.assert_array_equal(back.std, frd.std)
    assert back.metadata == {"phi": 0.47}


def test_csv_siso_and_mimo(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("# comment\nfrequency,re,im,std\n0.1,1,2,0.1\n0.2,3,4,0.1\n")
    f = read_frd(p)
    np.testing.assert_array_equal(f.response[0, 0], [1 + 2j, 3 + 4j])
    p = tmp_path / "m.csv"
    p.write_text("frequency,re_0_0,im_0_0,re_1_0,im_1_0\n0.1,1,2,5,6\n0.2,3,4,7,8\n")
    f = read_frd(p)
    assert f.response.shape == (2, 1, 2)
    assert f.std is None


def test_bad_files(tmp_path):
    p = tmp_path / "bad.npz"
    np.savez(p, frequency=np.array([0.2, 0.1]), response=np.ones(2))
    with pytest.raises(ValueError, match="frequency: expected strictly increasing"):
        read_frd(p)
    np.savez(p, frequency=np.array([0.1, 0.2]))
    with pytest.raises(ValueError, match="expected key 'response'"):
        read_frd(p)
    np.savez(p, frequency=np.array([0.1, 0.2]), response=np.ones(2), metadata=np.array("{bad"))
    with pytest.raises(ValueError, match="metadata"):
        read_frd(p)
    with pytest.raises(ValueError, match="path"):
        read_frd(tmp_path / "missing.npz")


def test_measurement_keys_roundtrip_and_one_class(tmp_path):
    """Processing and identification share one FRD class: a measurement FRD (conjugate channels, separability,
    closed-loop direct estimate, flags) written by processing is read back whole by the one reader."""
    import analysis.processing.transfer as tf
    from analysis.rigdata import frd as rf

    assert tf.FRD is rf.FRD and FRD is rf.FRD
    w = np.array([-0.4, 0.4])
    g = np.full((4, 4, 2), np.nan + 0j)
    g[1, 1] = [0.1 + 0.2j, 0.3 - 0.1j]
    sd = np.where(np.isfinite(g), 0.01, np.nan)
    sep = np.isfinite(g)
    f = FRD(
        w,
        g,
        sd,
        {"harmonics": [0, 1, 2, 3]},
        conjugate=g * 0.5,
        conjugate_std=sd,
        separable=sep,
        flags=["point at -0.4 not separable"],
        direct=g * 1.1,
        direct_std=sd,
    )
    back = read_frd(write_frd(tmp_path / "m.npz", f))
    for k in ("response", "std", "conjugate", "conjugate_std", "separable", "direct", "direct_std"):
        np.testing.assert_array_equal(getattr(back, k), getattr(f, k))
    assert back.flags == ["point at -0.4 not separable"] and back.metadata["harmonics"] == [0, 1, 2, 3]
    with pytest.raises(ValueError, match=r"std: expected non-negative finite values"):
        FRD(w, g, -sd)
