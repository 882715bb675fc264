"""Time-domain dynamics for the rig simulator: exact discretization of the extended model.

* :class:`ModalPlant` — the z-form state space (Eqs. 3.50–3.51) discretized exactly for piecewise-constant
  inputs (zero-order hold) in modal coordinates: each mode is a first-order complex recursion run with
  :func:`scipy.signal.lfilter`, so a whole run is a handful of vectorised filter calls (no Euler steps,
  no Python loop over samples).
* :func:`lifted` — exact sampled-data map of a continuous linear system over one hold interval
  (augmented matrix exponential), for the step-by-step closed-loop and nonlinear recursions;
  :func:`gemv_blocks` — its per-step products by the blocks that are not zero (the same numbers).
* :class:`StalledCharacteristic` — the quasi-steady total-to-static characteristic extended below the
  measured range by a stalled branch (a valley and a reverse-flow rise), used by the nonlinear
  stall-inception model in :mod:`analysis.rig.simulator`.
* :class:`PsiResidual`, :func:`residual_correction` — the pressure rise beyond its linearization,
  ``psi(phi_s + dphi) - psi(phi_s) - psi'(phi_s) dphi`` (for the measured quadratic ``psi`` exactly the
  second-order term ``1/2 psi'' dphi^2`` of thesis Eq. 5.10), pseudo-spectral, and the state it drives in a
  linear plant on top of a linear solution (the open-loop forced runs).

Time is nondimensional (``tau = t u_w / r``) inside this module; the step ``h`` is in tau.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

from analysis import fourier

__all__ = ["ModalPlant", "lifted", "gemv_blocks", "StalledCharacteristic", "PsiResidual", "residual_correction"]

_min = np._core.umath.minimum.reduce  # ``ndarray.min`` without its Python wrappers (per step of the stall loops)
_add, _sub, _mul, _square, _copyto, _matmul = np.add, np.subtract, np.multiply, np.square, np.copyto, np.matmul
_less, _greater_equal, _and = np.less, np.greater_equal, np.logical_and


def _horner_into(coeffs, x, out):
    """:func:`horner` of coefficient arrays (each like ``x``) written into ``out`` (the same operations).

    Parameters
    ----------
    coeffs : list of ndarray
        At least two, highest power first, each shaped like ``x``.
    x : ndarray
        Where to evaluate.
    out : ndarray
        The result's array (not ``x``).

    Returns
    -------
    ndarray
        ``out``.
    """
    _mul(coeffs[0], x, out)
    _add(out, coeffs[1], out)
    for c in coeffs[2:]:
        _mul(out, x, out)
        _add(out, c, out)
    return out


class ModalPlant:
    """Exact ZOH discretization of ``z' = A z + B u``, ``y = C z + D u`` in modal form.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    C : ndarray, shape (p, n)
    D : ndarray, shape (p, m)
    h : float
        Sample interval (nondimensional time).
    hold : {"foh", "zoh"}
        Inputs are piecewise linear between samples (first-order hold, default: the right model for sampled
        continuous signals such as the servo outputs) or piecewise constant (zero-order hold).

    Notes
    -----
    ``A = V diag(lam) V^-1``; the modal state ``w = V^-1 z`` obeys, exactly for the assumed hold,
    ``w_k[j+1] = p_k w_k[j] + g0_k q_k[j] + g1_k (q_k[j+1] - q_k[j])`` with ``p = e^{lam h}``,
    ``g0 = (p - 1)/lam``, ``g1 = (p - 1 - lam h)/(lam^2 h)`` (``g1 = 0`` for ZOH) and ``q = V^-1 B u``.
    Of each complex-conjugate pair only the member with positive imaginary part is propagated (its output
    contribution is doubled, real part taken). The eigenvector matrix's condition number is checked.
    """

    def __init__(self, A, B, C, D, h: float, hold: str = "foh"):
        lam, V = np.linalg.eig(A)
        Vinv = np.linalg.inv(V)
        cond = np.linalg.norm(V, 1) * np.linalg.norm(Vinv, 1)
        if not cond < 1e8:
            raise ValueError(
                f"modal discretization needs a well-conditioned eigenvector matrix; cond_1(V) = {cond:.3g}"
            )
        keep = lam.imag >= 0
        weight = np.where(lam[keep].imag > 0, 2.0, 1.0)
        self.lam = lam[keep]
        self.h = float(h)
        self.pole = np.exp(self.lam * h)
        if hold not in ("foh", "zoh"):
            raise ValueError(f"hold must be 'foh' or 'zoh'; got {hold!r}")
        lh = self.lam * h
        small = np.abs(lh) < 1e-6
        safe = np.where(small, 1.0, self.lam)
        self.gain = np.where(small, h * (1 + lh / 2), (self.pole - 1.0) / safe)  # g0
        g1 = np.where(small, h * (0.5 + lh / 6), (self.pole - 1.0 - lh) / (safe**2 * h))
        self.gain1 = g1 if hold == "foh" else np.zeros_like(g1)  # g1
        self.hold = hold
        self.Bm = Vinv[keep] @ B  # (k, m)
        self.Cm = (C @ V[:, keep]) * weight  # (p, k)
        self.D = np.asarray(D, float)
        self.Vinv_keep = Vinv[keep]
        self.n_inputs = B.shape[1]

    def simulate(self, U, z0=None, chunk: int = 32768) -> np.ndarray:
        """Outputs for held inputs ``U``: ``Y[j] = C z[j] + D U[j]``, ``z[j+1] = Ad z[j] + Bd U[j]``.

        Parameters
        ----------
        U : ndarray, shape (n_samples, m), or list of ndarray
            Inputs at the samples (held as the plant's ``hold`` says), in the units of ``B``'s columns; or a list
            of column blocks ``[U1, U2, ...]`` (concatenated along axis 1, e.g. ``[gamma, W]``: AGV deflection
            coefficients in rad and process noise), which avoids building the stacked array.
        z0 : ndarray, shape (n,), optional
            Initial state ``z[0]`` (default 0).
        chunk : int
            Samples per block of the modal recursion (memory, not results).

        Returns
        -------
        ndarray, shape (n_samples, p)
            The outputs ``Y``.
        """
        blocks = [np.asarray(b, float) for b in (U if isinstance(U, (list, tuple)) else [U])]
        widths = np.cumsum([0] + [b.shape[1] for b in blocks])
        # an input block's feedthrough only where it is not all zero: a product by zeros adds +-0 to the sum, which
        # starts at 0 + (first product) (never -0.0), so leaving it out gives the same numbers for finite inputs
        D = [self.D[:, a:b] for a, b in zip(widths[:-1], widths[1:])]
        Bs = [
            (self.Bm.real[:, a:b], self.Bm.imag[:, a:b], d if d.any() else None)
            for (a, b), d in zip(zip(widths[:-1], widths[1:]), D)
        ]
        nonzero = [bool(np.any(b)) for b in blocks]  # skip all-zero input blocks (e.g. no AGV input)
        blocks = [b for b, nz in zip(blocks, nonzero) if nz] or blocks[:1]
        Bs = [x for x, nz in zip(Bs, nonzero) if nz] or Bs[:1]
        Cr, Ci = self.Cm.real, self.Cm.imag
        n = blocks[0].shape[0]
        Y = np.empty((n, self.Cm.shape[0]))
        w = np.zeros(self.lam.size, complex) if z0 is None else self.Vinv_keep @ z0
        b0, b1 = self.gain1, self.gain - self.gain1
        state = None  # lfilter (transposed direct form II) state per mode
        for start in range(0, n, chunk):
            sl = slice(start, start + chunk)
            # modal forcing, modes on rows (contiguous along time for lfilter)
            Q = np.empty((self.lam.size, min(chunk, n - start)), complex)
            Q.real = sum(br @ b[sl].T for b, (br, _, _) in zip(blocks, Bs))
            Q.imag = sum(bi @ b[sl].T for b, (_, bi, _) in zip(blocks, Bs))
            Wc = np.empty_like(Q)
            if state is None:  # w[0] = w0: y[0] = b0 q[0] + zi
                state = w - b0 * Q[:, 0]
            for k in range(self.lam.size):
                # w[j] = p w[j-1] + g1 q[j] + (g0 - g1) q[j-1]:  b = [g1, g0 - g1], a = [1, -p]
                Wc[k], zf = scipy.signal.lfilter([b0[k], b1[k]], [1.0, -self.pole[k]], Q[k], zi=[state[k]])
                state[k] = zf[0]
            Y[sl] = (Cr @ Wc.real - Ci @ Wc.imag).T + sum(
                b[sl] @ d.T for b, (_, _, d) in zip(blocks, Bs) if d is not None
            )
        return Y

    def transfer_function(self, omega, outputs=None, inputs=None) -> np.ndarray:
        """Real-coefficient frequency response ``C (i w - A)^-1 B + D`` from the modal form.

        Conjugate modes are restored explicitly, so any sign of ``omega`` is valid.

        Parameters
        ----------
        omega : float or array_like, shape (n_freq,)
            Frequencies in the plant's time unit (rotor frequencies ω_r for the nondimensional model), any sign.
        outputs, inputs : array_like of int, optional
            Rows of C and columns of B to keep (default all).

        Returns
        -------
        ndarray of complex, shape (n_outputs, n_inputs, n_freq)
            The response, indexed ``[output, input, frequency]``.
        """
        omega = np.atleast_1d(np.asarray(omega, float))
        outputs = slice(None) if outputs is None else np.asarray(outputs)
        inputs = slice(None) if inputs is None else np.asarray(inputs)
        lam = self.lam
        weight = np.where(lam.imag > 0, 2.0, 1.0)
        Cm = (self.Cm / weight)[outputs]  # undo the doubling
        Bm = self.Bm[:, inputs]
        cplx = lam.imag > 0
        lam_all = np.concatenate([lam, np.conj(lam[cplx])])
        C_all = np.hstack([Cm, np.conj(Cm[:, cplx])])
        B_all = np.vstack([Bm, np.conj(Bm[cplx])])
        R = 1.0 / (1j * omega[None, :] - lam_all[:, None])  # (k, f)
        return np.einsum("pk,kf,km->pmf", C_all, R, B_all, optimize=True) + self.D[outputs][:, inputs][:, :, None]


def lifted(A, B, T: float):
    """Exact sampled-data map over a hold of length ``T``: ``x[k+1] = Phi x[k] + Gamma u[k]`` for
    ``x' = A x + B u`` and ``u`` constant over the interval (augmented matrix exponential).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix (per unit of the time of ``T``, e.g. 1/tau).
    B : ndarray, shape (n, m)
        Input matrix.
    T : float
        Hold interval (e.g. the simulation step ``h`` in tau).

    Returns
    -------
    Phi : ndarray, shape (n, n)
        ``e^{A T}``.
    Gamma : ndarray, shape (n, m)
        ``int_0^T e^{A s} ds B``.
    """
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = scipy.linalg.expm(M * T)
    return E[:n, :n], E[:n, n:]


def gemv_blocks(M, bounds=None, *, zero_blocks=True):
    """The blocks of ``M`` whose products give ``M @ x`` bit for bit with fewer operations.

    OpenBLAS's ``dgemv`` (numpy's ``matrix @ vector``) sums each row of the product along 4-wide lanes, columns
    ``c`` into lane ``c % 4``: the columns of exact zeros before the first and after the last nonzero group of 4
    add nothing to any lane (an exact zero, never ``-0.0``), so the product of the 4-aligned columns that hold a row
    block's nonzeros is the same number; and the rows are taken 4 at a time, so ``M``'s rows split into blocks
    when every block (and ``M``) has a multiple of 4 rows. ``tests/rig/test_S2_loop_blocks.py`` checks both on
    random matrices against the whole product.

    Parameters
    ----------
    M : ndarray, shape (r, c)
        The matrix.
    bounds : list of (int, int), optional
        Row blocks ``(r0, r1)`` covering ``0..r`` (default one block: only the columns are cut).
    zero_blocks : bool
        Keep the blocks of zeros (a product of 4 zero columns: the rows' exact zeros, for products that write the
        rows); else leave them out (for products that are added).

    Returns
    -------
    list of tuple
        ``(r0, r1, c0, c1, B)`` with ``B = M[r0:r1, c0:c1]`` (C-contiguous): ``(M @ x)[r0:r1]`` is
        ``B @ x[c0:c1]`` bit for bit; adjacent row blocks with the same columns merged.
    """
    r, c = M.shape
    if bounds is None or r % 4 or any((r1 - r0) % 4 for r0, r1 in bounds):
        bounds = [(0, r)]
    spans = []
    for r0, r1 in bounds:
        nz = np.flatnonzero(np.any(M[r0:r1] != 0.0, axis=0))
        if nz.size:
            c0, c1 = int(nz[0]) // 4 * 4, min(c, -(-(int(nz[-1]) + 1) // 4) * 4)
        elif zero_blocks:
            c0, c1 = 0, min(c, 4)
        else:
            continue
        if spans and spans[-1][1] == r0 and spans[-1][2:] == (c0, c1):
            spans[-1] = (spans[-1][0], r1, c0, c1)
        else:
            spans.append((r0, r1, c0, c1))
    return [(r0, r1, c0, c1, np.ascontiguousarray(M[r0:r1, c0:c1])) for r0, r1, c0, c1 in spans]


@dataclass
class StalledCharacteristic:
    """Total-to-static characteristic with a stalled branch (for the nonlinear stall model).

    For ``phi >= phi_branch`` it is the measured cubic/quadratic ``psi`` of the compressor; between
    ``phi_valley`` and ``phi_branch`` a monotone cubic Hermite joins it (value and slope) to the valley
    ``psi_valley`` (zero slope); below the valley the pressure rises again for reverse flow,
    ``psi_valley + reverse_curvature (phi - phi_valley)^2``. C1-continuous.
    """

    psi_coeffs: tuple
    phi_branch: float = 0.30
    phi_valley: float = 0.10
    psi_valley: float = 0.35
    reverse_curvature: float = 5.0

    def __post_init__(self):
        p = np.asarray(self.psi_coeffs, float)
        self._p = p
        self._dp = np.polyder(p)
        x0, x1 = self.phi_valley, self.phi_branch
        y0, y1 = self.psi_valley, float(np.polyval(p, x1))
        m1 = float(np.polyval(self._dp, x1))
        if not y1 > y0:
            raise ValueError(f"stalled branch: psi({x1}) = {y1:.3f} must exceed the valley psi = {y0:.3f}")
        self._herm = _hermite(x0, x1, y0, y1, 0.0, m1)

    def __call__(self, phi):
        phi = np.asarray(phi, float)
        out = horner(self._p, phi)
        if not (phi.size and _min(phi, axis=None) < self.phi_branch):  # the measured branch only (NaN too, as before)
            return out
        mid = (phi < self.phi_branch) & (phi >= self.phi_valley)
        if mid.any():
            out = np.where(mid, horner(self._herm, phi), out)
        low = phi < self.phi_valley
        if low.any():
            out = np.where(low, self.psi_valley + self.reverse_curvature * (phi - self.phi_valley) ** 2, out)
        return out


def horner(coeffs, x):
    """``numpy.polyval(coeffs, x)`` with the same operations (Horner, highest power first), without its overhead.

    Parameters
    ----------
    coeffs : sequence of float, shape (deg + 1,)
        Polynomial coefficients, highest power first (``numpy.polyval`` order); at least one.
    x : float or ndarray
        Where to evaluate (any shape).

    Returns
    -------
    float or ndarray
        The polynomial at ``x``: for finite ``x`` bit for bit ``numpy.polyval``'s (its first step ``0 x + c_0`` is
        ``c_0`` exactly, so it starts at ``c_0 x + c_1``).
    """
    if len(coeffs) < 2:
        return coeffs[0] + 0.0 * x
    y = coeffs[0] * x + coeffs[1]
    for c in coeffs[2:]:
        y = y * x + c
    return y


def _hermite(x0, x1, y0, y1, m0, m1):
    """Cubic polynomial (numpy.polyval order) with given end values and slopes."""
    A = np.array(
        [[x0**3, x0**2, x0, 1.0], [x1**3, x1**2, x1, 1.0], [3 * x0**2, 2 * x0, 1.0, 0.0], [3 * x1**2, 2 * x1, 1.0, 0.0]]
    )
    return np.linalg.solve(A, np.array([y0, y1, m0, m1]))


class PsiResidual:
    """Fourier coefficients of the pressure rise beyond its linearization about a steady flow.

    ``r(theta) = psi_c(phi_s + dphi) - psi(phi_s) - psi'(phi_s) dphi`` with ``psi_c`` a characteristic
    (:class:`StalledCharacteristic`: the compressor's total-to-static ``psi`` above ``phi_branch``) and
    ``psi``, ``psi'`` the compressor's polynomial; for the quadratic ``psi`` of Table 3.2 this is exactly
    Eq. 5.10's ``1/2 psi'' dphi^2`` while the flow stays above the branch. Evaluated on ``n_grid`` equally
    spaced angles (``n_grid >= 3 N + 1``: products of two N-harmonic signals are alias-free). The result is
    a forcing on the far-upstream total pressure ``dp_t1`` (the model's ``G[:, :2N+1]`` inputs), which
    enters the momentum row exactly as a change of the compressor's pressure rise does.

    Parameters
    ----------
    compressor : analysis.model.Compressor
        Its ``psi`` and ``dpsi_dphi`` are the linearized part.
    characteristic : callable
        ``psi_c(phi)``, vectorised (e.g. :class:`StalledCharacteristic` of the same compressor).
    n_harmonics : int
        ``N`` of the perturbation states (coefficients ``2N+1``).
    n_grid : int
        Angles of the pseudo-spectral products.
    taylor : bool
        Where the flow stays above the branch, evaluate the residual as the Taylor polynomial of the steady flow
        (exact there and cheaper; the forced runs) instead of the characteristic itself (the stall runs, whose
        numbers were made that way: the two differ in the last bits).

    Notes
    -----
    The one implementation of Eq. 5.10's residual in the simulator: the open-loop forced runs
    (:func:`residual_correction`) and the stall-inception loops (open and closed loop) call it.
    """

    def __init__(self, compressor, characteristic, n_harmonics: int, n_grid: int = 64, *, taylor: bool = True):
        N = int(n_harmonics)
        if n_grid < 3 * N + 1:
            raise ValueError(f"n_grid = {n_grid} aliases the products of {N} harmonics; need >= {3 * N + 1}")
        self.compressor = compressor
        self.characteristic = characteristic
        same = tuple(getattr(characteristic, "psi_coeffs", ())) == tuple(compressor.psi_coeffs)
        # the Taylor polynomial above this flow (None: always the characteristic)
        self._branch = getattr(characteristic, "phi_branch", None) if same and taylor else None
        self.theta = fourier.grid(n_grid)  # rad, (n_grid,)
        self.S = fourier.synthesis_matrix(N, self.theta)  # (n_grid, 2N+1)
        self.P = fourier.analysis_matrix(N, n_grid)  # (2N+1, n_grid)

    def about(self, flow_at):
        """The steady flow and the compressor's polynomial on the grid: the base of :meth:`on_grid`.

        Parameters
        ----------
        flow_at : callable
            The steady flow coefficient ``phi_s(theta)`` at the compressor face, theta in rad (vectorised, e.g.
            ``SteadyState.flow_at``).

        Returns
        -------
        tuple
            ``(phi_s, psi(phi_s), psi'(phi_s), taylor)``: flow coefficient, pressure rise and its slope, each
            (n_grid,), and ``taylor`` (deg - 1, n_grid), the Taylor coefficients ``psi^(j)(phi_s) / j!``,
            ``j = 2..deg``, of the polynomial (the residual above the branch); dimensionless.
        """
        phis = np.asarray(flow_at(self.theta), float)
        coeffs = np.asarray(self.compressor.psi_coeffs, float)
        taylor, fact = [], 1.0
        for j in range(2, coeffs.size):
            fact *= j
            taylor.append(np.polyval(np.polyder(coeffs, j), phis) / fact)
        return phis, self.compressor.psi(phis), self.compressor.dpsi_dphi(phis), np.array(taylor).reshape(-1, phis.size)

    def on_grid(self, d, base) -> np.ndarray:
        """Residual pressure rise ``r(theta)`` on the grid for a face-flow perturbation on the grid.

        Where the flow stays above the characteristic's ``phi_branch`` (a :class:`StalledCharacteristic` of the
        compressor's own polynomial) the Taylor polynomial of ``base`` is used (exact there, and cheap); else
        the characteristic itself.

        Parameters
        ----------
        d : ndarray, shape (n_grid,)
            Face-flow perturbation (flow coefficient) at the grid angles.
        base : tuple
            :meth:`about` of the steady flow.

        Returns
        -------
        ndarray, shape (n_grid,)
            ``r(theta)``, in pressure rise over ``rho u_w^2``.
        """
        phis, psis, dpsis, taylor = base
        if self._branch is not None and (phis + d).min() >= self._branch:
            acc = np.zeros_like(d)
            for t in taylor[::-1]:  # Horner in d: d^2 (t2 + d (t3 + ...))
                acc = (acc + t) * d
            return acc * d
        return self.characteristic(phis + d) - psis - dpsis * d

    def __call__(self, coeffs, base) -> np.ndarray:
        """Residual coefficients (2N+1,) for face-flow coefficients ``coeffs`` (2N+1,) about ``base`` (:meth:`about`)."""
        return self.P @ self.on_grid(self.S @ coeffs, base)

    def stepper(self, base):
        """``self(coeffs, base)`` as a function of ``coeffs`` alone, for the per-step calls of the stall loops.

        The same floating-point operations on the same values (bit for bit ``self(coeffs, base)``), with the
        work arrays allocated once: where the characteristic is a :class:`StalledCharacteristic` and the
        Taylor shortcut is off, its Horner polynomial, its stalled branches (the Hermite join and the
        reverse-flow rise, where the flow is below ``phi_branch``) and the residual's differences are written
        into them, as :meth:`StalledCharacteristic.__call__` and :meth:`on_grid` compute them.

        Parameters
        ----------
        base : tuple
            :meth:`about` of the steady flow.

        Returns
        -------
        callable
            ``f(coeffs) -> ndarray, shape (2N+1,)``: face-flow coefficients (2N+1,) to residual coefficients (a new
            array per call).
        """
        char = self.characteristic
        if self._branch is not None or not isinstance(char, StalledCharacteristic) or char._p.size < 2:
            return lambda coeffs: self(coeffs, base)
        phis, psis, dpsis = base[:3]
        S, P, branch, valley = self.S, self.P, char.phi_branch, char.phi_valley
        # the coefficients on the grid (``c * x`` as ``c x``, the same numbers); work arrays: the flow and its
        # perturbation as one (2, n_grid) array, whose products by (c_0, psi') are one call
        poly, herm = [np.full_like(phis, c) for c in char._p], [np.full_like(phis, c) for c in char._herm]
        psi_v, curv, phi_v = (np.full_like(phis, c) for c in (char.psi_valley, char.reverse_curvature, valley))
        first = np.stack([poly[0], dpsis])
        flow, prod, tmp = np.empty((2,) + phis.shape), np.empty((2,) + phis.shape), np.empty_like(phis)
        (phi, d), (out, dpsi_d) = flow, prod
        below, above = np.empty(phis.shape, bool), np.empty(phis.shape, bool)

        def residual(coeffs):
            _matmul(S, coeffs, d)
            _add(phis, d, phi)
            _mul(first, flow, prod)  # c_0 phi (Horner's first product), psi' d
            _add(out, poly[1], out)
            for c in poly[2:]:
                _mul(out, phi, out)
                _add(out, c, out)
            lowest = _min(phi)
            if lowest < branch:  # StalledCharacteristic.__call__: the Hermite join, the reverse-flow rise
                _less(phi, branch, below)
                _greater_equal(phi, valley, above)
                _and(below, above, below)
                _copyto(out, _horner_into(herm, phi, tmp), where=below)
                if lowest < valley:
                    _sub(phi, phi_v, tmp)
                    _square(tmp, tmp)
                    _mul(curv, tmp, tmp)
                    _add(psi_v, tmp, tmp)
                    _less(phi, valley, below)
                    _copyto(out, tmp, where=below)
            _sub(out, psis, out)
            _sub(out, dpsi_d, out)
            return P @ out

        return residual


def residual_correction(A, G, face, residual: PsiResidual, base, h: float, *, blowup: float = 0.5) -> np.ndarray:
    """The state driven by the residual pressure rise on top of a linear solution, step by step.

    The full state is ``z_lin + z_nl``; ``z_lin`` (from :class:`ModalPlant`, exact for the linear inputs)
    gives the face flow ``face`` and ``z_nl' = A z_nl + G r(face + z_nl[:2N+1])`` is stepped with the exact
    exponential map over each step (:func:`lifted`), the residual held at its Adams–Bashforth estimate of
    the step's midpoint, ``(3 r_k - r_{k-1}) / 2`` (second order in ``h``; explicit, as the stall model).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix (1/tau).
    G : ndarray, shape (n, 2N+1)
        Input matrix of ``dp_t1`` (the residual's entry point).
    face : ndarray, shape (n_samples, 2N+1)
        Compressor-face flow coefficients of the linear solution at each sample.
    residual : PsiResidual
    base : tuple
        ``residual.about(...)`` of the operating point.
    h : float
        Step (tau).
    blowup : float
        Raise ``FloatingPointError`` when a face-flow coefficient of the correction exceeds this (the run has
        left the neighbourhood of its operating point, e.g. stalled).

    Returns
    -------
    ndarray, shape (n_samples, n)
        ``z_nl`` at each sample (``z_nl[0] = 0``).
    """
    Phi, Gam = lifted(np.asarray(A, float), np.asarray(G, float), h)
    m = face.shape[1]
    GP = Gam @ residual.P  # grid residual -> state increment, (n, n_grid)
    Sz = residual.S @ np.eye(m, Phi.shape[0])  # state -> face-flow perturbation on the grid
    Sf = face @ residual.S.T  # the linear solution on the grid, (n_samples, n_grid)
    Z = np.empty((face.shape[0], Phi.shape[0]))
    z = np.zeros(Phi.shape[0])
    r_prev = None
    for k in range(face.shape[0]):
        Z[k] = z
        r = residual.on_grid(Sf[k] + Sz @ z, base)
        u = r if r_prev is None else 1.5 * r - 0.5 * r_prev
        r_prev = r
        z = Phi @ z + GP @ u
        if k % 50 == 0 and not np.abs(z[:m]).max() < blowup:
            raise FloatingPointError(
                f"the residual pressure rise drove the face flow {np.abs(z[:m]).max():.3g} away "
                f"from the linear solution at step {k} of {face.shape[0]}"
            )
    return Z
