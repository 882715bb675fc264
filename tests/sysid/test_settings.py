"""fit_frd's options as one FitSettings: a known system recovered either way; unknown options named."""

import numpy as np
import pytest

from analysis.sysid import FitSettings, fit_frd


def _data():
    w = np.geomspace(0.05, 5.0, 60)
    s = 1j * w
    return w, 2.0 / (s + 0.5) + (0.3 - 0.1j) / (s + 0.2 - 1.3j) + (0.3 + 0.1j) / (s + 0.2 + 1.3j)


def test_settings_object_and_keyword_options_recover_the_poles():
    w, g = _data()
    true = np.array([-0.5, -0.2 + 1.3j, -0.2 - 1.3j])
    for res in (
        fit_frd(w, g, 3, settings=FitSettings(real=True, basis="chebyshev")),
        fit_frd(w, g, 3, real=True, basis="chebyshev"),
        fit_frd(w, g, 3, settings=FitSettings(basis="chebyshev"), real=True),
    ):
        p = np.sort_complex(res.model.poles)
        assert np.allclose(p, np.sort_complex(true), atol=1e-10)
        assert res.basis == "chebyshev"


def test_unknown_option_and_bad_choice_are_named():
    w, g = _data()
    with pytest.raises(TypeError, match="unknown option.*bassis"):
        fit_frd(w, g, 3, bassis="chebyshev")
    with pytest.raises(ValueError, match="start"):
        FitSettings(start="cold")
