"""The excitation-frequency refinement: the block-separable grid correlations are the direct sums (to rounding),
the refined frequency is the true one of a synthetic sine placed on the grid, and near-ties and NaN samples are
decided by the direct sums."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.processing import pipeline


def _direct(xs, fs, grid):
    t = np.arange(xs.size) / fs
    return np.array([abs(np.sum(xs * np.exp(-2j * np.pi * f * t))) for f in grid])


@pytest.mark.parametrize("n", [1, 7, 64, 1001, 5050])
def test_grid_correlations_are_the_direct_sums(n):
    rng = np.random.default_rng(n)
    xs = rng.normal(size=n) + 1j * rng.normal(size=n)
    grid = 8.0 * (1 + np.linspace(-3e-3, 3e-3, 121))
    got = pipeline._grid_correlations(xs, 500.0, grid)
    assert np.allclose(got, _direct(xs, 500.0, grid), rtol=0, atol=1e-11 * np.sum(np.abs(xs)))


@pytest.mark.parametrize("direction", [+1, -1])
def test_refined_frequency_is_the_sines(direction):
    fs, n = 500.0, 5000
    f_guess = direction * 8.0
    grid = f_guess * (1 + np.linspace(-3e-3, 3e-3, 121))
    f_true = grid[83]
    rng = np.random.default_rng(3)
    t = np.arange(n) / fs
    x = 0.02 * np.exp(2j * np.pi * f_true * t + 0.4j) + 1e-3 * (rng.normal(size=n) + 1j * rng.normal(size=n)) + 0.1
    assert pipeline.refine_frequency(x, fs, f_guess) == f_true


def test_ties_and_nan_are_decided_by_the_direct_sums():
    fs = 500.0
    # a constant signal: every correlation is zero after the mean is removed; the direct sums keep the first
    x = np.full(3000, 0.3 + 0.1j)
    assert pipeline.refine_frequency(x, fs, 8.0) == 8.0 * (1 - 3e-3)
    # a NaN sample: no correlation compares, the guess stands
    y = np.exp(2j * np.pi * 8.0 * np.arange(3000) / fs)
    y[100] = np.nan
    assert pipeline.refine_frequency(y, fs, 8.0) == 8.0
