"""The plant's numerics formed together or once (issue 11, helper M6), bit for bit the plain formulas.

* :func:`analysis.fourier.convolution_matrices` (a stack of ``F(g)``, Eq. 3.3) against the per-vector formula of
  the convolution matrix (the Toeplitz matrix of the two-sided coefficients between the real-layout transforms);
* :meth:`_PerturbationSpace.F_stack` (one FFT of the stack) against ``F`` of each function;
* :func:`linearize` against the same model assembled with each convolution matrix formed on its own and a fresh
  inertia inverse (the operators cached per compressor and harmonic count are read-only and equal fresh ones);
* the steady problem's residual and Jacobian (each characteristic evaluated once) against the formulas with
  ``Compressor.loss`` and ``Compressor.loss_slope``.

Equality is of the bytes (``tobytes``: signed zeros too), since the eigenvalues, stall points and zeros the
products hold are computed from these matrices.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis import fourier
from analysis.model import Compressor, Distortion, linearize, solve_steady_state
from analysis.model import linear as L
from analysis.model import steady as S


def _plain_convolution(g, n_out, n_in):
    """``F(g)`` of one coefficient vector, formed on its own (the formula before the stacked form)."""
    g = np.asarray(g, dtype=float)
    G = fourier._to_two_sided(fourier.pad(g, n_out + n_in))
    k_out = np.arange(-n_out, n_out + 1)
    k_in = np.arange(-n_in, n_in + 1)
    T = G[n_out + n_in + (k_out[:, None] - k_in[None, :])]
    Q = fourier._real_from_two_sided(n_out)
    R = fourier.real_to_complex_transform(n_in)
    return (Q @ T @ R).real.copy()


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.fixture(scope="module")
def operating_points():
    comp = Compressor.mit_three_stage()
    points = []
    for dist in (
        Distortion.uniform(),
        Distortion.square(1.0, 120.0, 180.0),  # symmetric about 180 deg: exact zeros in the sine coefficients
        Distortion.square(0.7, 90.0, 37.0),
    ):
        for model in ("xhg", "basic"):
            points.append(solve_steady_state(comp, dist, 0.52, model=model, n_steady=16))
    return points


def test_stacked_convolution_matrices_are_the_single_ones():
    rng = np.random.default_rng(11)
    for n_g, n_out, n_in in ((6, 3, 3), (12, 6, 6), (4, 6, 2), (32, 16, 16)):
        g = rng.normal(size=(5, 2 * n_g + 1))
        g[1, 2::2] = 0.0  # an even function: zero sine coefficients
        g[2] = 0.0
        stack = fourier.convolution_matrices(g, n_out, n_in)
        assert stack.shape == (5, 2 * n_out + 1, 2 * n_in + 1)
        for row, F in zip(g, stack):
            assert _same(F, _plain_convolution(row, n_out, n_in))
            assert _same(fourier.convolution_matrix(row, n_out, n_in), F)
    g = rng.normal(size=9)  # default harmonic counts: the full product
    assert _same(fourier.convolution_matrix(g), _plain_convolution(g, 8, 4))


def test_stacked_convolution_multiplies_on_the_grid():
    """Independent check of the values: ``F(g) f`` are the coefficients of ``g(theta) f(theta)``."""
    rng = np.random.default_rng(5)
    g, f = rng.normal(size=(2, 7)), rng.normal(size=7)
    theta = fourier.grid(64)
    for gi, F in zip(g, fourier.convolution_matrices(g, 6, 3)):
        expected = fourier.analyze(fourier.synthesize(gi, theta) * fourier.synthesize(f, theta), 6)
        np.testing.assert_allclose(F @ f, expected, atol=1e-12)


def test_space_stack_is_each_convolution(operating_points):
    for op in operating_points:
        space = L._PerturbationSpace(op, 8)
        values = [space.phi_g, op.compressor.dpsi_dphi(space.phi_g), 0.3 * space.phi_g**2]
        for F, v in zip(space.F_stack(values), values):
            assert _same(F, space.F(v))
            assert _same(F, _plain_convolution(fourier.analyze(v, 16), 8, 8))


def _plain_linearize(steady, N, keep_tau_perturbation):
    """:func:`linearize` with every convolution matrix formed on its own and the operators built fresh."""
    comp, m = steady.compressor, fourier.n_coefficients(N)
    M = fourier._fft_size(8 * max(steady.n_steady, N) + 8)
    th = fourier.grid(M)
    phi_g = fourier.synthesize(steady.phi, th)
    hidx, D, I = fourier.harmonic_index(N), fourier.d_theta(N), np.eye(m)
    e0 = I[0].copy()

    def F(values):
        return _plain_convolution(fourier.analyze(values, 2 * N), N, N)

    F_flow = F(phi_g)
    F_gamma = F(comp.mu_a * phi_g) @ D
    P_gammadot = -0.5 * comp.mu_a**2 * F_flow @ D
    A21 = L._duct_inertia(hidx, comp.l1)
    Ainv = np.linalg.inv(comp.mu_c * I - A21 @ I - (-comp.mu_a * I) - L._duct_inertia(hidx, comp.l4))
    plenum, throttle_pole = L._plenum_and_throttle(steady)
    B_phi = Ainv @ F(comp.dpsi_dgamma(phi_g))
    E_phi = Ainv @ (A21 @ F_gamma + P_gammadot)
    E_xm = np.diag(np.exp(hidx * comp.x_m))
    if steady.model == "basic":
        A = np.zeros((m + 1, m + 1))
        A[:m, :m] = Ainv @ (F(comp.dpsi_dphi(phi_g)) - comp.mu_r * D)
        A[:m, m] = -Ainv @ e0
        A[m, 0], A[m, m] = plenum, -throttle_pole
    else:
        r, tb_r, tb_s = comp.reaction, comp.tau_f * comp.b_r, comp.tau_f * comp.b_s
        A = np.zeros((3 * m + 1, 3 * m + 1))
        rr, ss, p = slice(m, 2 * m), slice(2 * m, 3 * m), 3 * m
        A[:m, :m] = Ainv @ (F(comp.dpsi_i_dphi(phi_g)) - comp.mu_r * D)
        A[:m, rr] = A[:m, ss] = -Ainv
        A[:m, p] = -Ainv @ e0
        coupling_r = phi_g * (r * comp.loss_slope(phi_g))
        if keep_tau_perturbation:
            coupling_r = coupling_r - (fourier.synthesize(steady.loss_rotor, th) - r * comp.loss(phi_g))
        A[rr, :m] = F(coupling_r) / tb_r
        A[rr, rr] = -(F_flow / tb_r + D)
        A[ss, :m] = F(phi_g * ((1.0 - r) * comp.loss_slope(phi_g))) / tb_s
        A[ss, ss] = -F_flow / tb_s
        A[p, 0], A[p, p] = plenum, -throttle_pole
    n = A.shape[0]
    B, E, G, C = np.zeros((n, m)), np.zeros((n, m)), np.zeros((n, m + 1)), np.zeros((m, n))
    B[:m], E[:m] = B_phi, E_phi
    G[:m, :m], G[-1, m] = Ainv, throttle_pole
    C[:, :m] = E_xm @ I
    return {"A": A, "B": B, "E": E, "C": C, "D": E_xm @ F_gamma, "G": G}


@pytest.mark.parametrize("keep_tau", [False, True])
def test_linearize_is_the_plain_assembly(operating_points, keep_tau):
    for op in operating_points:
        for N in (8, 5):
            lin = linearize(op, N, keep_tau_perturbation=keep_tau)
            for name, expected in _plain_linearize(op, N, keep_tau).items():
                assert _same(getattr(lin, name), expected), (op.model, op.distortion.label, N, name)
            assert lin.state_labels[0] == "phi_0" and lin.state_labels[-1] == "p5"
            assert len(lin.state_labels) == lin.n_states
            lin.state_labels.append("x")  # each model owns its labels
            assert linearize(op, N, keep_tau_perturbation=keep_tau).state_labels[-1] == "p5"


def test_shared_operators_are_read_only():
    comp = Compressor.mit_three_stage()
    M, hidx, D, I, e0, th = L._space_operators(6, 12)
    A21, Ainv = L._inertia(comp, 6)
    for a in (hidx, D, I, e0, th, A21, Ainv):
        assert not a.flags.writeable
    assert _same(D, fourier.d_theta(6)) and _same(I, np.eye(13)) and _same(th, fourier.grid(M))
    np.testing.assert_allclose(Ainv @ (comp.mu_c * I + comp.mu_a * I - A21 - L._duct_inertia(hidx, comp.l4)), I)


def test_steady_residual_and_jacobian_are_the_plain_formulas(operating_points):
    for op in operating_points:
        if op.model != "xhg":
            continue
        comp = op.compressor
        problem = S._Problem(comp, "xhg", op.n_steady, op.mean_flow, op.inlet_total_pressure)
        u = problem.initial_guess(op) * 1.01  # off the solution: a non-zero residual
        R, values = problem.residual(u)
        phi, p5, lr = problem.unpack(u)
        pg, lrg, r = problem.S @ phi, problem.S @ lr, comp.reaction
        e0 = np.eye(problem.m)[0]
        P, D = problem.P, problem.D
        loss = comp.loss(pg)
        Rm = P @ (-comp.psi_i(pg) + (1.0 - r) * loss) + lr + comp.mu_r * (D @ phi) + p5 * e0 - problem.pt1
        Rl = problem.tb * (D @ lr) - P @ (pg * (r * loss - lrg))
        assert _same(R, np.concatenate([Rm, Rl]))
        J = problem.jacobian(values)
        slope = comp.loss_slope(pg)
        Jm_phi = P @ ((-comp.dpsi_i_dphi(pg) + (1.0 - r) * slope)[:, None] * problem.S) + comp.mu_r * D
        assert _same(J[: problem.m, : problem.m - 1], Jm_phi[:, 1:])
        Jl_phi = -P @ ((r * loss + pg * (r * slope) - lrg)[:, None] * problem.S)
        assert _same(J[problem.m :, : problem.m - 1], Jl_phi[:, 1:])
