"""The quadratic model's return test (§5.4.1 (a)) on its own stepping: a small start decays as the linear model
(its least-stable eigenvalue, an independent rate), a start far above the critical amplitude is stopped at the
blow-up, and the verdict agrees with solve_ivp's LSODA with a terminal blow-up event (the reference integrator)."""

from __future__ import annotations


import numpy as np
import pytest
from scipy.integrate import solve_ivp


def _reference(qm, amplitude, t_end, blowup=0.5):
    def big(t, x):
        return blowup - qm.peak(x)

    big.terminal = True
    x0 = qm.initial_state(amplitude)
    sol = solve_ivp(qm.rhs, (0.0, t_end), x0, method="LSODA", events=big, rtol=1e-6, atol=1e-9)
    return sol.status == 0 and qm.peak(sol.y[:, -1]) < 0.05 * amplitude


def test_small_start_returns_at_the_linear_rate(qm):
    rate = qm.lin.least_stable().growth_rate
    assert rate < 0
    t_end = np.log(0.05) / rate * 1.3  # 30 % longer than the linear decay to 5 %
    assert qm.returns(1e-4, t_end)
    assert not qm.returns(1e-4, 0.5 * t_end)  # not yet below 5 % at 0.65 of the linear decay time


@pytest.mark.parametrize("amplitude", [1e-3, 0.3])
def test_verdict_is_solve_ivp_with_a_terminal_event(qm, amplitude):
    assert qm.returns(amplitude, 150.0) == _reference(qm, amplitude, 150.0)


def test_large_start_stops_at_the_blow_up(qm):
    assert not qm.returns(0.3, 300.0, blowup=0.31)
