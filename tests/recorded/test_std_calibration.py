"""Calibration of the transfer-function STDs on independently written data (issue 15, item 4).

Campaigns written with h5py from docs/raw-formats.md (:mod:`docwriter`, not the simulator), each with its own
King's-law coefficients, shaft speed, temperatures, AGV clock (offset, drift: random in the documented
range, or pinned at the +-78 ppm edge where the latching data determine the clock best and the old
uncertainty was too tight) and noise, are processed ingest -> calibration -> pipeline -> transfer by the
:mod:`analysis.processing.stages` drivers. For every forced run

    z = |g11_meas - g11_true| / std,

with ``std`` the FRD's complex total standard deviation (``E|g_hat - g|^2 = std^2``, docs/frd-format.md), so a
correct STD gives E z^2 = 1 (z^2 ~ Exp(1) for a circular complex Gaussian error). Over N >= 30 points the
mean z^2 of a correct model has a spread of about 1/sqrt(N); the issue's acceptance window 1.00 +- 0.24 and
max |z| <= 3 are asserted. The seeds are fixed (the first ones tried), so the test is deterministic.
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

import chain
import docwriter as dw

FORCED = (
    (0.25, "counter"),
    (0.4, "counter"),
    (0.55, "counter"),
    (0.8, "counter"),
    (0.3, "co"),
    (0.45, "co"),
    (0.6, "co"),
    (0.9, "co"),
)
CLOCKS = ({}, {"drift": 78e-6}, {}, {"drift": -78e-6}, {}, {"drift": 78e-6})


@pytest.fixture(scope="module")
def points(tmp_path_factory):
    logging.disable(logging.WARNING)
    try:
        rows = []
        for i, clock in enumerate(CLOCKS):
            root = tmp_path_factory.mktemp(f"std{i}")
            spec = dw.standard_spec(
                500 + i, forced=FORCED, duration_s=3.0, noise_run=False, steady_run=False, cal_record_s=0.5, clock=clock
            )
            truth = dw.write_campaign(root / "raw", spec)
            frds = chain.process_campaign(root / "raw", root / "work")
            assert len(frds) == 1
            frd = next(iter(frds.values()))
            _, r = chain.z_scores(frd, truth)
            for x in r:
                x["campaign"] = i
                pt = [p for p in frd.metadata["run_points"] if p["run_id"] == x["run_id"]][0]
                x["timing_std_us"] = 1e6 * pt["timing_std_s"]
                x["gain_std_rel"] = pt["gain_std_rel"]
            rows += r
            # the FRD documents its harmonics and carries an STD for the conjugate channels too
            assert frd.metadata["harmonics"] == [0, 1, 2, 3]
            assert frd.conjugate_std is not None and frd.conjugate_std.shape == frd.conjugate.shape
    finally:
        logging.disable(logging.NOTSET)
    return rows


def test_std_calibrated_on_independently_written_data(points):
    z = np.array([p["z"] for p in points])
    for p in points:
        print(
            f"c{p['campaign']} {p['frequency']:+.2f}  |g| err {100 * p['rel_err']:.3f} %  std/|g| "
            f"{100 * p['std'] / abs(p['g_true']):.3f} %  z {p['z']:.2f}  timing {p['timing_std_us']:.0f} us  "
            f"gain {100 * p['gain_std_rel']:.3f} %"
        )
    print(f"N = {z.size}, mean z^2 = {np.mean(z**2):.3f}, max z = {z.max():.2f}")
    assert z.size >= 30
    assert abs(np.mean(z**2) - 1.0) <= 0.24, np.mean(z**2)
    assert z.max() <= 3.0, z.max()


def test_quantizer_bias_is_corrected(points):
    # the describing-function correction is applied (gain ~ +0.15 % at 2 deg) and leaves no mean bias in
    # |g| beyond its STD: mean of (|g_meas|/|g_true| - 1) within 3 standard errors
    rel = np.array([abs(p["g_meas"]) / abs(p["g_true"]) - 1 for p in points])
    s = np.array([p["std"] / abs(p["g_true"]) / np.sqrt(2) for p in points])  # radial quadrature
    w = 1 / s**2
    mean = np.sum(w * rel) / np.sum(w)
    assert abs(mean) < 3 / np.sqrt(np.sum(w)), (mean, 1 / np.sqrt(np.sum(w)))
