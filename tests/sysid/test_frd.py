import json

import numpy as np
import pytest

from analysis.sysid.frd import FRD, read_frd, write_frd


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
