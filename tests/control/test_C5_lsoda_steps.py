"""``lsoda_steps`` (the return test's stepping, C5) is scipy's LSODA stepped as ``OdeSolver.step`` steps it: the same
states bit for bit, and :meth:`QuadraticModel.returns` gives the verdict of the plain loop over
``LSODA.step()`` (kept here as the reference) at a returning start, a blow-up start and a start stopped by the
blow-up limit."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.integrate import LSODA

from analysis.control.nonlinear import lsoda_steps


def _plain_states(fun, y0, t_end):
    """The states after each ``LSODA.step()`` (None for a failed step): the reference stepping."""
    solver = LSODA(fun, 0.0, y0, t_end, rtol=1e-6, atol=1e-9)
    states = []
    while solver.status == "running":
        solver.step()
        if solver.status == "failed":
            states.append(None)
            break
        states.append(solver.y.copy())
    return states


def _plain_returns(qm, amplitude, t_end, blowup=0.5, chunk=64):
    """The return test as it was written over ``LSODA.step()`` (the reference verdict)."""
    solver = LSODA(qm.rhs, 0.0, qm.initial_state(amplitude), float(t_end), rtol=1e-6, atol=1e-9)
    face = np.empty((qm.m, chunk))
    while solver.status == "running":
        k = 0
        while solver.status == "running" and k < chunk:
            solver.step()
            if solver.status == "failed":
                return False
            face[:, k] = solver.y[: qm.m]
            k += 1
        if np.abs(qm.S @ face[:, :k]).max() >= blowup:
            return False
    return qm.peak(solver.y) < 0.05 * amplitude


def _same(a, b):
    return len(a) == len(b) and all(
        (x is None and y is None) or (x is not None and y is not None and np.array_equal(x, y, equal_nan=True))
        for x, y in zip(a, b)
    )


def test_states_are_those_of_lsoda_step(qm):
    x0 = qm.initial_state(1e-3)
    ours = [y.copy() for y in lsoda_steps(qm.rhs, x0, 40.0, rtol=1e-6, atol=1e-9)]
    assert len(ours) > 100 and _same(ours, _plain_states(qm.rhs, x0, 40.0))


@pytest.mark.parametrize(("amplitude", "t_end", "blowup"), [(1e-3, 150.0, 0.5), (0.3, 150.0, 0.5), (0.3, 300.0, 0.31)])
def test_returns_is_the_plain_loop(qm, amplitude, t_end, blowup):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert qm.returns(amplitude, t_end, blowup) == _plain_returns(qm, amplitude, t_end, blowup)
