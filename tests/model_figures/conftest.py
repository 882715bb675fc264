"""Fixtures of the model-figure tests (sweeps, figure data, tables)."""

import os

# Small dense matrices: one BLAS thread (effective only if numpy is not imported yet; `make test` exports it).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402

from analysis.model import Compressor  # noqa: E402
from analysis.model.sweeps import ModelSettings  # noqa: E402


@pytest.fixture(scope="session")
def compressor():
    return Compressor.mit_three_stage()


@pytest.fixture(scope="session")
def settings():
    """Default harmonic counts of the workflow (32 steady / 16 perturbation)."""
    return ModelSettings()


@pytest.fixture(scope="session")
def coarse():
    """Fewer harmonics for the longer sweeps (stall points settle to ~1e-4 by 12/6, errata notes)."""
    return ModelSettings(n_steady=16, n_perturbation=8)
