"""The model's cheaper paths give the numbers of the plain ones bit for bit (issue 11, slice M4).

* :mod:`analysis.model.memo`: inside ``memoised()`` a repeated steady solve, linearization, eigenproblem or stall
  search returns what the computation returns outside it (compared with the same call outside the memo);
* the Newton step of the steady solve (LAPACK ``gesv``) against ``scipy.linalg.solve``, and its residual and
  Jacobian against the formulas evaluated term by term (``np.block``, each loss evaluated where it appears);
* ``SteadyState.flow_on_grid`` and the mass-averaged pressure rise against ``fourier.synthesize`` on the grid.
"""

import numpy as np
import pytest
import scipy.linalg

from analysis import fourier
from analysis.model import memo
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import linearize
from analysis.model.settings import ModelSettings
from analysis.model.stall import stall_point
from analysis.model.steady import _Problem, solve_steady_state
from analysis.resources import default_compressor

DISTORTIONS = {
    "uniform": Distortion.uniform(),
    "d08": Distortion.square(0.8, 120.0, 180.0),
    "d19": Distortion.square(1.9, 120.0, 180.0),
}


@pytest.fixture(scope="module")
def compressor():
    return Compressor.from_yaml(default_compressor())


def _same_steady(a, b):
    for name in ("phi", "loss_rotor", "loss_stator", "inlet_total_pressure"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a.mean_flow, a.plenum_pressure, a.iterations) == (b.mean_flow, b.plenum_pressure, b.iterations)


@pytest.mark.parametrize("name", ["uniform", "d19"])
def test_memoised_stall_search_is_the_plain_one(compressor, name):
    plain = stall_point(compressor, DISTORTIONS[name], n_steady=16, n_perturbation=8)
    with memo.memoised():
        first = stall_point(compressor, DISTORTIONS[name], n_steady=16, n_perturbation=8)
        again = stall_point(
            Compressor.from_yaml(default_compressor()), DISTORTIONS[name], n_steady=16, n_perturbation=8
        )
    assert again is first  # the same search (an equal compressor, another object) is made once
    assert first.mean_flow == plain.mean_flow and first.eigenvalue == plain.eigenvalue
    assert first.evaluations == plain.evaluations
    _same_steady(first.steady, plain.steady)
    assert np.array_equal(first.linear_model.A, plain.linear_model.A)


def test_memoised_operating_point_and_eigenproblem(compressor):
    d = DISTORTIONS["d08"]
    warm = solve_steady_state(compressor, d, 0.48, n_steady=16)
    plain = solve_steady_state(compressor, d, 0.47, n_steady=16, initial=warm)
    w_plain, V_plain = linearize(plain, 8).eig()
    with memo.memoised():
        assert memo.active()
        warm_m = solve_steady_state(compressor, d, 0.48, n_steady=16)
        s1 = solve_steady_state(compressor, d, 0.47, n_steady=16, initial=warm_m)
        s2 = solve_steady_state(compressor, d, mean_flow=0.47, n_steady=16, initial=warm_m)
        other = solve_steady_state(compressor, d, 0.47, n_steady=16)  # another warm start: solved again
        lin1, lin2 = linearize(s1, 8), linearize(s2, n_perturbation=8)
        # the same matrix in another object: its eigenproblem is not solved again
        again = linearize(solve_steady_state(compressor, d, 0.47, n_steady=16, initial=s1), 8)
        assert again is not lin1 and np.array_equal(again.A, lin1.A)
        assert again.eig()[0] is lin1.eig()[0]
    assert not memo.active()
    assert s2 is s1 and other is not s1 and lin2 is lin1
    _same_steady(s1, plain)
    w, V = lin1.eig()
    assert np.array_equal(w, w_plain) and np.array_equal(V, V_plain)


def test_memo_keeps_recent_entries_only(monkeypatch):
    monkeypatch.setitem(memo._SIZES, "eig", 2)
    calls = []
    with memo.memoised():
        for k in (1, 2, 1, 3, 2, 1):
            memo.cached("eig", k, lambda k=k: calls.append(k))
    assert calls == [1, 2, 3, 2, 1]  # 1 hit while kept; 2 and 1 dropped as the least recently used


def _reference_residual_jacobian(problem, u):
    """The residual and Jacobian of the XHG steady problem as the formulas read: each loss where it appears."""
    comp, m, S, P, D = problem.comp, problem.m, problem.S, problem.P, problem.D
    phi, p5, lr = problem.unpack(u)
    pg, lrg = S @ phi, S @ lr
    e0 = np.eye(m)[0]
    r = comp.reaction
    Rm = P @ (-comp.psi_i(pg) + (1 - r) * comp.loss(pg)) + lr + comp.mu_r * (D @ phi) + p5 * e0 - problem.pt1
    Rl = problem.tb * (D @ lr) - P @ (pg * (r * comp.loss(pg) - lrg))
    Jm = P @ ((-comp.dpsi_i_dphi(pg) + (1 - r) * comp.loss_slope(pg))[:, None] * S) + comp.mu_r * D
    Jl = -P @ ((r * comp.loss(pg) + pg * (r * comp.loss_slope(pg)) - lrg)[:, None] * S)
    Jlr = problem.tb * D + P @ (pg[:, None] * S)
    J = np.block([[Jm[:, 1:], e0[:, None], np.eye(m)], [Jl[:, 1:], np.zeros((m, 1)), Jlr]])
    return np.concatenate([Rm, Rl]), J


@pytest.mark.parametrize("name", sorted(DISTORTIONS))
@pytest.mark.parametrize("mean_flow", [0.44, 0.47, 0.55])
def test_newton_pieces_against_the_formulas_and_scipy_solve(compressor, name, mean_flow):
    pt1 = DISTORTIONS[name].coefficients(16, mean_flow)
    problem = _Problem(compressor, "xhg", 16, mean_flow, pt1)
    u = problem.initial_guess(None)
    rng = np.random.default_rng(7)
    for _ in range(3):  # the initial guess and two points off it
        R, values = problem.residual(u)
        J = problem.jacobian(values)
        R_ref, J_ref = _reference_residual_jacobian(problem, u)
        assert np.array_equal(R, R_ref) and np.array_equal(J, J_ref)
        assert np.array_equal(problem.step(J, R), scipy.linalg.solve(J, -R, check_finite=True))
        u = u + 1e-3 * rng.standard_normal(u.size)


def test_newton_step_refuses_a_singular_or_non_finite_jacobian(compressor):
    problem = _Problem(compressor, "xhg", 4, 0.47, np.zeros(9))
    R, values = problem.residual(problem.initial_guess(None))
    J = problem.jacobian(values)
    with pytest.raises(ValueError, match="singular"):
        problem.step(np.zeros_like(J), R)
    J[0, 0] = np.nan
    with pytest.raises(ValueError, match="infs or NaNs"):
        problem.step(J, R)


@pytest.mark.parametrize("settings", [ModelSettings(), ModelSettings(model="basic")])
def test_flow_on_grid_and_mass_averaged_rise(compressor, settings):
    st = settings.steady(compressor, DISTORTIONS["d19"], 0.47)
    for M in (54, 264, 1024):
        assert np.array_equal(st.flow_on_grid(M), fourier.synthesize(st.phi, fourier.grid(M)))
    th = fourier.grid(1024)
    w = st.flow_at(th)
    direct = st.plenum_pressure - np.sum(w * fourier.synthesize(st.inlet_total_pressure, th)) / np.sum(w)
    assert st.pressure_rise("mass") == float(direct)
