"""Linearized dynamics about a nonuniform steady flow (thesis Eqs. 3.41–3.51, Table 3.1 with errata).

State vector (extended model, Eq. 3.68)::

    x = [dphi^(3) (2N+1), dl_r (2N+1), dl_s (2N+1), dp_s5]          basic: [dphi^(3), dp_s5]

Inputs are the AGV deflection coefficients ``dgamma`` (2N+1, radians); outputs the flow coefficients at
the measurement station ``x_m`` (2N+1); process-noise inputs ``G`` act on ``[dp_t1 (2N+1), dp_s6]``.
Corrections from ``shared/docs/thesis-errata.md`` used here: A21/A54 zeroth entries are the duct
lengths; the plenum coupling in the momentum row is ``-A_phidot^-1 A_phi5``; ``Dz = D + C E``; the
first block row of Table 3.1 uses ``d psi_i / d phi``; the loss rows use ``tau_f`` with rotor-frame
convection on the rotor row only.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from analysis import fourier
from analysis.model import memo
from analysis.model.steady import SteadyState

__all__ = ["LinearModel", "Mode", "linearize"]


@dataclass
class Mode:
    """One eigenmode of the linearized model (§3.6).

    Attributes
    ----------
    number : int
        Mode number by harmonic content (0 = surge-like, then 1, 2, ...); -1 if unnumbered.
    eigenvalue : complex
        In the complex-harmonic convention: positive imaginary part = co-rotating wave.
    content : ndarray, shape (N+2,)
        Relative strength ``[p, h0, h1, ..., hN]`` (plenum pressure, then harmonics) normalised to max 1.
    eigenvector : ndarray, complex, shape (n_states,)
    dominant_harmonic : int
        ``argmax`` of the harmonic content (plenum pressure counts as harmonic 0).
    """

    number: int
    eigenvalue: complex
    content: np.ndarray
    eigenvector: np.ndarray
    dominant_harmonic: int

    @property
    def growth_rate(self) -> float:
        return float(self.eigenvalue.real)

    @property
    def frequency(self) -> float:
        """Frequency in rotor frequencies (signed: > 0 co-rotating)."""
        return float(self.eigenvalue.imag)


@dataclass
class LinearModel:
    """Real state-space model ``x' = A x + B g + E g' + G w``, ``y = C x + D g`` (Eqs. 3.67, 3.48).

    ``Bz = B + A E`` and ``Dz = D + C E`` give the usual form after ``z = x - E g`` (Eqs. 3.49–3.51).
    Time is nondimensional (``tau = t u_w / r``): eigenvalues are in rotor frequencies.
    """

    steady: SteadyState
    n_harmonics: int
    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    G: np.ndarray
    state_labels: list = field(default_factory=list)
    _eig: tuple | None = field(default=None, repr=False)

    @property
    def model(self) -> str:
        return self.steady.model

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def Bz(self) -> np.ndarray:
        """Input matrix of the z-form, ``B + A E`` (Eq. 3.50)."""
        return self.B + self.A @ self.E

    @property
    def Dz(self) -> np.ndarray:
        """Feedthrough of the z-form, ``D + C E`` (Eq. 3.51, errata 3)."""
        return self.D + self.C @ self.E

    # ------------------------------------------------------------------ eigenstructure
    def eig(self):
        """Eigenvalues and right eigenvectors of ``A`` (cached).

        Returns
        -------
        w : ndarray, complex, shape (n_states,)
            Eigenvalues, rotor frequencies (unsorted, as LAPACK returns them).
        V : ndarray, complex, shape (n_states, n_states)
            Right eigenvectors, column ``k`` for ``w[k]``.
        """
        if self._eig is None:
            if memo.active():  # inside a fat job: the same matrix (an operating point solved again) decomposed once
                self._eig = memo.cached("eig", memo.array_key(self.A), self._decompose)
            else:
                self._eig = self._decompose()
        return self._eig

    def _decompose(self):
        return scipy.linalg.eig(self.A, check_finite=False)

    def eigenvalues(self) -> np.ndarray:
        """All eigenvalues of ``A`` (rotor frequencies), sorted by distance from the origin.

        Returns
        -------
        ndarray, complex, shape (n_states,)
            Both members of each conjugate pair; real part = growth rate, imaginary part = frequency.
        """
        w = self.eig()[0]
        return w[np.argsort(np.abs(w))]

    def harmonic_content(self, vectors) -> np.ndarray:
        """``[|p5|, h0, h1, ..., hN]`` of state vectors (columns), ``h_n = sqrt(|v_cn|^2 + |v_sn|^2)``.

        Parameters
        ----------
        vectors : array_like, shape (n_states,) or (n_states, k)
            State vectors (e.g. eigenvectors): the flow harmonics ``phi`` first (layout of Eq. 3.2; XHG: then the
            loss harmonics ``l_r``, ``l_s``), the plenum pressure ``p5`` last.

        Returns
        -------
        ndarray, shape (N + 2, k)
            Row 0 the plenum-pressure magnitude, row ``n + 1`` the magnitude of flow harmonic ``n``.
        """
        V = np.asarray(vectors)
        if V.ndim == 1:
            V = V[:, None]
        N = self.n_harmonics
        phi = V[: 2 * N + 1]
        h = np.empty((N + 1, V.shape[1]))
        h[0] = np.abs(phi[0])
        h[1:] = np.sqrt(np.abs(phi[1::2]) ** 2 + np.abs(phi[2::2]) ** 2)
        p = np.abs(V[-1])[None, :]
        return np.vstack([p, h])

    def modes(self, radius: float | None = None, max_modes: int | None = None) -> list[Mode]:
        """Eigenmodes numbered by harmonic content (§3.6).

        Each conjugate pair is represented once, by the eigenvalue whose complex-harmonic
        representation dominates (``Im > 0`` for a co-rotating wave). The zeroth mode is the mode,
        among the dominant ones, with the largest plenum-pressure/zeroth-harmonic share; mode ``n``
        is the mode closest to the origin whose dominant harmonic is ``n``.

        Parameters
        ----------
        radius : float, optional
            Only modes with ``|lambda| <= radius`` (rotor frequencies).
        max_modes : int, optional
            Only the ``max_modes`` modes closest to the origin.

        Returns
        -------
        list of Mode, sorted by ``|lambda|``.
        """
        w, V = self.eig()
        N = self.n_harmonics
        keep = w.imag >= -1e-12 * np.maximum(1.0, np.abs(w))
        # for real eigenvalue pairs keep all; for complex pairs keep the upper member
        w, V = w[keep], V[:, keep]
        content = self.harmonic_content(V)
        phi = V[: 2 * N + 1]
        forward = np.abs(phi[1::2] + 1j * phi[2::2])  # amplitude at +Im(lambda)
        backward = np.abs(phi[1::2] - 1j * phi[2::2])  # amplitude at -Im(lambda)
        fw = np.sum(forward**2, axis=0)
        bw = np.sum(backward**2, axis=0)
        rep = np.where((bw > fw) & (np.abs(w.imag) > 0), np.conj(w), w)
        order = np.argsort(np.abs(rep))
        if radius is not None:
            order = order[np.abs(rep[order]) <= radius]
        if max_modes is not None:
            order = order[:max_modes]
        cnorm = content / content.max(axis=0, keepdims=True)
        dominant = np.argmax(content[1:], axis=0)  # over harmonics h0..hN
        dominant = np.where(content[0] >= content[1:].max(axis=0), 0, dominant)
        conj = rep != w
        modes = [
            Mode(-1, complex(rep[i]), cnorm[:, i], np.conj(V[:, i]) if conj[i] else V[:, i], int(dominant[i]))
            for i in order
        ]
        self._number_modes(modes)
        return modes

    @staticmethod
    def _number_modes(modes: list[Mode], n_dominant: int = 4) -> None:
        if not modes:
            return
        # candidate set: the modes closest to the origin (the "dominant" ones, §3.6)
        dominant_pool = modes[: max(n_dominant + 2, 6)]
        surge_share = [m.content[0] ** 2 + m.content[1] ** 2 for m in dominant_pool]
        zeroth = dominant_pool[int(np.argmax(surge_share))]
        zeroth.number = 0
        taken = {0}
        for m in modes:
            if m.number == 0:
                continue
            n = m.dominant_harmonic
            if n >= 1 and n not in taken:
                m.number = n
                taken.add(n)
        # Where two low-frequency modes share the plenum-pressure/first-harmonic content (e.g. the 1.9
        # dynamic-head point well above stall), the mode with the strongest first harmonic among the
        # remaining dominant modes is the first mode, even if its plenum content is slightly larger.
        for n in range(1, n_dominant):
            if n in taken:
                continue
            rest = [m for m in dominant_pool if m.number < 0 and m.content[n + 1] >= 0.5]
            if rest:
                pick = max(rest, key=lambda m: m.content[n + 1])
                pick.number = n
                taken.add(n)

    # ------------------------------------------------------------------ frequency responses
    def process_noise_response(self, omega, outputs=(0, 1, 2, 3)) -> np.ndarray:
        """Response of the complex flow harmonics at ``x_m`` to the process-noise inputs (Eq. 3.67, ``G``).

        Parameters
        ----------
        omega : array_like, shape (n_freq,), rotor frequencies (any sign)
        outputs : sequence of int, harmonic numbers p

        Returns
        -------
        ndarray, complex, shape (len(outputs), 2N+2, n_freq)
            Column ``j < 2N+1`` is the real coefficient ``j`` of ``dp_t1`` (layout of Eq. 3.2), the last
            column ``dp_s6``. For white noise of intensity ``S_j`` on input ``j`` the two-sided PSD of
            harmonic p is ``sum_j |H[p, j]|^2 S_j`` (Fig. 4.17).
        """
        outputs = list(outputs)
        if max(outputs) > self.n_harmonics:
            raise ValueError(f"harmonic {max(outputs)} requested; the model keeps {self.n_harmonics}")
        idx = _coefficient_indices(outputs)
        H = self.frequency_response_real(omega, outputs=idx, input_matrix=self.G, feedthrough=0.0)
        out = np.empty((len(outputs),) + H.shape[1:], dtype=complex)
        row = 0
        for a, p in enumerate(outputs):
            if p == 0:
                out[a] = H[row]
                row += 1
            else:
                out[a] = H[row] + 1j * H[row + 1]
                row += 2
        return out

    def frequency_response_real(
        self, omega, inputs=None, outputs=None, *, chunk: int = 64, input_matrix=None, feedthrough=None
    ) -> np.ndarray:
        """Real-coefficient transfer matrix ``C (i w - A)^-1 Bz + Dz`` at frequencies ``omega``.

        Parameters
        ----------
        omega : array_like, shape (n_freq,), rotor frequencies (any sign)
        inputs, outputs : index arrays into the coefficient vectors (default all)
        chunk : int
            Frequencies solved per batched linear solve (memory ``chunk n_states^2``; the result does not depend
            on it).
        input_matrix, feedthrough : optional replacements of ``Bz`` and ``Dz`` (e.g. ``G`` and 0)

        Returns
        -------
        ndarray, complex, shape (n_out, n_in, n_freq)
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        inputs = slice(None) if inputs is None else np.asarray(inputs)
        outputs = slice(None) if outputs is None else np.asarray(outputs)
        Bfull = self.Bz if input_matrix is None else np.asarray(input_matrix)
        Bz = Bfull[:, inputs]
        C = self.C[outputs]
        if feedthrough is None:
            Dz = self.Dz[outputs][:, inputs]
        else:
            Dz = np.broadcast_to(np.asarray(feedthrough, dtype=float), (C.shape[0], Bz.shape[1]))
        # Hessenberg form keeps the per-frequency solves cheap and well conditioned
        H, Q = scipy.linalg.hessenberg(self.A, calc_q=True)
        QB = Q.T @ Bz
        CQ = C @ Q
        n = self.n_states
        out = np.empty((C.shape[0], Bz.shape[1], omega.size), dtype=complex)
        eye = np.eye(n)
        for start in range(0, omega.size, chunk):
            w = omega[start : start + chunk]
            M = 1j * w[:, None, None] * eye[None] - H[None]
            X = np.linalg.solve(M, np.broadcast_to(QB, (w.size,) + QB.shape))
            out[:, :, start : start + chunk] = np.einsum("ij,fjk->ikf", CQ, X) + Dz[:, :, None]
        return out

    def transfer_function(self, omega, outputs=(0, 1, 2, 3), inputs=(0, 1, 2, 3)) -> np.ndarray:
        """Complex-harmonic transfer functions ``g_pq(i omega)`` from AGV harmonic q to flow harmonic p.

        Measured at ``x_m`` (Eq. 3.48), complex harmonics ``c + i s`` (Eq. 3.75, App. C.1).

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Rotor frequencies; negative values give the counter-rotating response (Eqs. C.6–C.8).
        outputs, inputs : sequence of int
            Harmonic numbers p and q (each ``<= n_harmonics``).

        Returns
        -------
        ndarray, complex, shape (len(outputs), len(inputs), n_freq), indexed ``[output, input, freq]``.
        """
        outputs, inputs = list(outputs), list(inputs)
        top = max(outputs + inputs)
        if top > self.n_harmonics:
            raise ValueError(
                f"harmonic {top} requested but the model keeps n_perturbation = {self.n_harmonics} harmonics; "
                f"use n_perturbation >= {top}"
            )
        idx_out = _coefficient_indices(outputs)
        idx_in = _coefficient_indices(inputs)
        Greal = self.frequency_response_real(omega, inputs=idx_in, outputs=idx_out)
        # re-index so that complex_transfer_matrix sees a full layout up to `top`
        full = np.zeros((fourier.n_coefficients(top), fourier.n_coefficients(top)) + Greal.shape[2:], dtype=complex)
        full[np.ix_(idx_out, idx_in)] = Greal
        return fourier.complex_transfer_matrix(full, outputs, inputs)

    def complex_siso(self, p: int, q: int):
        """Complex state-space ``(A, b, c, d)`` of ``g_pq`` (AGV harmonic q -> flow harmonic p).

        The input is the complex AGV harmonic ``gamma_q = gamma_cq + i gamma_sq`` and the output the complex flow
        harmonic at ``x_m`` (Eq. 3.75), as in App. C.1 (Eqs. C.4–C.5); z-form matrices ``Bz``, ``Dz``.

        Parameters
        ----------
        p : int
            Output (flow) harmonic, ``0..n_harmonics``.
        q : int
            Input (AGV deflection) harmonic, ``0..n_harmonics``.

        Returns
        -------
        A : ndarray, complex, shape (n_states, n_states)
        b : ndarray, complex, shape (n_states,)
        c : ndarray, complex, shape (n_states,)
        d : complex
            ``g_pq(s) = c (s - A)^-1 b + d``, ``s`` in rotor frequencies.
        """
        Bz, C, Dz = self.Bz, self.C, self.Dz
        if q == 0:
            b = Bz[:, 0].astype(complex)
            dcol = Dz[:, 0].astype(complex)
        else:
            b = 0.5 * (Bz[:, 2 * q - 1] - 1j * Bz[:, 2 * q])
            dcol = 0.5 * (Dz[:, 2 * q - 1] - 1j * Dz[:, 2 * q])
        if p == 0:
            c = C[0].astype(complex)
            d = dcol[0]
        else:
            c = C[2 * p - 1] + 1j * C[2 * p]
            d = dcol[2 * p - 1] + 1j * dcol[2 * p]
        return self.A.astype(complex), b, c, complex(d)

    def zeros(self, p: int, q: int | None = None) -> np.ndarray:
        """Transmission zeros of the complex SISO transfer function ``g_pq`` (default ``g_pp``).

        Parameters
        ----------
        p : int
            Output (flow) harmonic.
        q : int, optional
            Input (AGV) harmonic; default ``p``.

        Returns
        -------
        ndarray, complex
            The zeros (rotor frequencies) of :meth:`complex_siso`, sorted by distance from the origin; with a
            non-zero feedthrough the eigenvalues of ``A - b c / d``, else the finite generalized eigenvalues of
            the system pencil. Not conjugate-symmetric: a complex SISO system.
        """
        q = p if q is None else q
        A, b, c, d = self.complex_siso(p, q)
        n = A.shape[0]
        scale = max(np.linalg.norm(b) * np.linalg.norm(c), 1e-300)
        if abs(d) > 1e-8 * scale:
            # non-zero feedthrough: the zeros are the eigenvalues of A - b c / d (cheaper than the pencil)
            z = scipy.linalg.eigvals(A - np.outer(b, c) / d, check_finite=False)
            return z[np.argsort(np.abs(z))]
        M = np.block([[A, b[:, None]], [c[None, :], np.array([[d]])]])
        N = np.zeros((n + 1, n + 1))
        N[:n, :n] = np.eye(n)
        z = scipy.linalg.eigvals(M, N, check_finite=False)
        z = z[np.isfinite(z)]
        return z[np.argsort(np.abs(z))]

    def transmission_zeros(self, harmonics=(0, 1, 2, 3)) -> np.ndarray:
        """Invariant zeros of the square real system from AGV harmonics to flow harmonics (Fig. 5.1).

        Parameters
        ----------
        harmonics : sequence of int
            Harmonics used as inputs (AGV deflection) and outputs (flow at ``x_m``): harmonic 0 one real
            coefficient, each other two (cosine and sine).

        Returns
        -------
        ndarray, complex
            Finite zeros with ``|z| < 1e8`` (rotor frequencies), sorted by distance from the origin.
        """
        idx = _coefficient_indices(list(harmonics))
        A, B, C, D = self.A, self.Bz[:, idx], self.C[idx], self.Dz[np.ix_(idx, idx)]
        n, k = A.shape[0], len(idx)
        M = np.block([[A, B], [C, D]])
        N = np.zeros((n + k, n + k))
        N[:n, :n] = np.eye(n)
        z = scipy.linalg.eigvals(M, N, check_finite=False)
        z = z[np.isfinite(z) & (np.abs(z) < 1e8)]
        return z[np.argsort(np.abs(z))]

    def to_statespace(self, inputs=None, outputs=None):
        """The z-form (Eqs. 3.50–3.51) as a ``control.StateSpace`` (nondimensional time).

        Parameters
        ----------
        inputs : array_like of int, optional
            Columns of ``Bz`` kept: indices into the AGV coefficient vector (layout of Eq. 3.2); default all.
        outputs : array_like of int, optional
            Rows of ``C`` kept: indices into the flow coefficient vector at ``x_m``; default all.

        Returns
        -------
        control.StateSpace
            ``(A, Bz[:, inputs], C[outputs], Dz[outputs, inputs])``, continuous time in ``tau = t u_w / r``.
        """
        import control

        inputs = slice(None) if inputs is None else np.asarray(inputs)
        outputs = slice(None) if outputs is None else np.asarray(outputs)
        return control.ss(self.A, self.Bz[:, inputs], self.C[outputs], self.Dz[outputs][:, inputs])

    def least_stable(self, max_harmonic: int = 3) -> Mode:
        """The least-stable non-trivial mode: largest growth rate among modes whose dominant harmonic
        (plenum pressure counting as 0) is ``<= max_harmonic``.

        Parameters
        ----------
        max_harmonic : int
            Highest dominant harmonic of a mode that counts.

        Returns
        -------
        Mode
            Its ``growth_rate`` (real part of the eigenvalue, ``omega_r``) decides stability.

        Raises
        ------
        ValueError
            If no mode has its dominant harmonic ``<= max_harmonic``.
        """
        modes = [m for m in self.modes() if m.dominant_harmonic <= max_harmonic]
        if not modes:
            raise ValueError(f"no mode has its dominant harmonic <= {max_harmonic}")
        return max(modes, key=lambda m: m.growth_rate)


def _coefficient_indices(harmonics) -> list[int]:
    idx = []
    for h in harmonics:
        idx.extend([0] if h == 0 else [2 * h - 1, 2 * h])
    return idx


# ---------------------------------------------------------------------------- construction
@memo.memoise("linear")  # inside a fat job, the same steady state (object) is linearized once per option
def linearize(steady: SteadyState, n_perturbation: int = 16, *, keep_tau_perturbation: bool = False) -> LinearModel:
    """Linearized state space about a steady operating point (Eqs. 3.41–3.51, Table 3.1).

    Parameters
    ----------
    steady : SteadyState
        From :func:`analysis.model.solve_steady_state`; its model (basic/xhg) is used.
    n_perturbation : int
        Harmonics ``N`` of the perturbation states (``1 <= N <= steady.n_steady``).
    keep_tau_perturbation : bool
        Keep the perturbation of ``tau_r(phi)`` that Eq. 3.63 drops (XHG only).

    Returns
    -------
    LinearModel
    """
    N = int(n_perturbation)
    _check_perturbation_harmonics(N, steady.n_steady)
    comp = steady.compressor
    space = _PerturbationSpace(steady, N)
    m, hidx, D = space.m, space.hidx, space.D
    xhg = steady.model != "basic"
    slopes = _xhg_slopes(steady, space, keep_tau_perturbation) if xhg else [comp.dpsi_dphi(space.phi_g)]
    # every convolution matrix of the point formed together (one FFT, one stacked product)
    F_agv, F_flow, F_dgamma, *F_slopes = space.F_stack(
        [comp.mu_a * space.phi_g, space.phi_g, comp.dpsi_dgamma(space.phi_g), *slopes]
    )
    F_phi = space.I  # gamma_s = 0
    F_gamma = F_agv @ D  # Eq. 3.20
    P_gammadot = -0.5 * comp.mu_a**2 * F_flow @ D  # Eq. 3.22
    A21, Ainv = _inertia(comp, N)
    plenum, throttle_pole = _plenum_and_throttle(steady)

    B_phi = Ainv @ F_dgamma
    E_phi = Ainv @ (A21 @ F_gamma + P_gammadot)
    E_xm = np.diag(np.exp(hidx * comp.x_m))

    if xhg:
        A, labels = _xhg_dynamics(comp, space, Ainv, plenum, throttle_pole, F_flow, F_slopes)
    else:
        A, labels = _basic_dynamics(comp, space, Ainv, plenum, throttle_pole, F_slopes[0])
    n = A.shape[0]

    B = np.zeros((n, m))
    B[:m] = B_phi
    E = np.zeros((n, m))
    E[:m] = E_phi
    G = np.zeros((n, m + 1))
    G[:m, :m] = Ainv
    G[-1, m] = throttle_pole
    C = np.zeros((m, n))
    C[:, :m] = E_xm @ F_phi
    Dm = E_xm @ F_gamma
    return LinearModel(steady=steady, n_harmonics=N, A=A, B=B, E=E, C=C, D=Dm, G=G, state_labels=labels)


def _check_perturbation_harmonics(N: int, n_steady: int) -> None:
    """The perturbation harmonics ``N`` must satisfy ``1 <= N <= n_steady`` (the products of §3.3.3)."""
    if N < 1:
        raise ValueError(f"n_perturbation must be >= 1; got {N}")
    if N > n_steady:
        raise ValueError(
            f"n_perturbation = {N} exceeds the steady-flow harmonics n_steady = {n_steady}; "
            f"solve the steady state with n_steady >= {N} (the thesis uses about 2 n_perturbation)"
        )


class _PerturbationSpace:
    """The Fourier space of the perturbation states (``N`` harmonics, ``m = 2N + 1`` coefficients) about a steady flow.

    ``D`` is ``D_theta`` (Eq. 3.7), ``e0`` the mean-coefficient unit vector, ``phi_g`` the steady flow on a
    fine grid ``th``, and :meth:`F` the convolution matrix F(g) (Eq. 3.3) of a function of the steady flow:
    its coefficients up to ``2N`` are exact on that grid.
    """

    def __init__(self, steady: SteadyState, N: int):
        self.N = N
        self.m = fourier.n_coefficients(N)
        M, self.hidx, self.D, self.I, self.e0, self.th = _space_operators(N, steady.n_steady)
        self.phi_g = steady.flow_on_grid(M)  # = steady.flow_at(self.th)

    def F(self, values) -> np.ndarray:
        """Convolution matrix (``N`` harmonics out and in) of ``values`` sampled on the grid ``th``."""
        return fourier.convolution_matrix(fourier.analyze(values, 2 * self.N), n_out=self.N, n_in=self.N)

    def F_stack(self, values) -> np.ndarray:
        """The convolution matrices :meth:`F` of several functions sampled on the grid ``th``, formed together.

        Parameters
        ----------
        values : sequence of ndarray, each shape (M,)
            The functions of the steady flow on the grid ``th``.

        Returns
        -------
        ndarray, shape (len(values), 2N+1, 2N+1)
            ``F(values[i])`` for each ``i``, bit for bit (one FFT of the stack, one stacked product).
        """
        return fourier.convolution_matrices(fourier.analyze(np.stack(values), 2 * self.N), self.N, self.N)


@functools.lru_cache(maxsize=32)
def _space_operators(N: int, n_steady: int) -> tuple:
    """The operators of a perturbation space that depend on the harmonic counts only, read-only, built once per process.

    Returns ``(M, hidx, D_theta, I, e0, th)``: the grid size ``M`` (alias-free for products of ``2N`` harmonics of
    the steady flow), the harmonic index of each coefficient, ``D_theta`` (Eq. 3.7), the identity, the unit vector of
    the mean coefficient and the grid angles (rad).
    """
    m = fourier.n_coefficients(N)
    M = fourier._fft_size(8 * max(n_steady, N) + 8)
    e0 = np.zeros(m)
    e0[0] = 1.0
    ops = (fourier.harmonic_index(N), fourier.d_theta(N), np.eye(m), e0, fourier.grid(M))
    for a in ops:
        a.flags.writeable = False
    return (M, *ops)


@functools.lru_cache(maxsize=32)
def _inertia(comp, N: int) -> tuple[np.ndarray, np.ndarray]:
    """``A21`` (inlet-duct inertia, errata 1) and the inverse inertia of Eq. 3.43 / 3.69 of ``N`` harmonics: they
    depend on the compressor and ``N`` only, so every operating point shares them (read-only, built once per
    process)."""
    _, hidx, _, I, _, _ = _space_operators(N, N)
    A21 = _duct_inertia(hidx, comp.l1)
    Ainv = _inverse_inertia(comp, A21, _duct_inertia(hidx, comp.l4), I)
    for a in (A21, Ainv):
        a.flags.writeable = False
    return A21, Ainv


def _duct_inertia(hidx: np.ndarray, mean_length: float) -> np.ndarray:
    """Inertia of a duct's potential flow per harmonic: ``-mean_length`` for the mean, ``-1/n`` for harmonic ``n``
    (``A21`` with the inlet length ``l1``, errata 1; ``A54`` with the exit length ``l4``)."""
    inv_n = np.where(hidx == 0, 0.0, 1.0 / np.maximum(hidx, 1))
    return -np.diag(np.where(hidx == 0, mean_length, inv_n))


def _inverse_inertia(comp, A21: np.ndarray, A54: np.ndarray, I: np.ndarray) -> np.ndarray:
    """Inverse of the inertia matrix multiplying ``d phi / d tau`` (Eq. 3.43 / 3.69), gamma_s = 0 (``F_phi = I``)."""
    F_phi = I
    P_phidot = -comp.mu_a * I  # Eq. 3.21, gamma_s = 0
    A_phidot = comp.mu_c * I - A21 @ F_phi - P_phidot - A54  # Eq. 3.43 / 3.69
    return np.linalg.inv(A_phidot)


def _plenum_and_throttle(steady: SteadyState) -> tuple[float, float]:
    """Plenum coefficient ``1/(4 B^2 l_t)`` and the throttle pole ``plenum / (k_t Phi)`` (Eq. 3.34)."""
    comp = steady.compressor
    k_t = steady.throttle_constant
    if not k_t > 0:
        raise ValueError(
            f"operating point has non-positive throttle constant k_t = {k_t:.4g} (plenum below atmosphere)"
        )
    plenum = 1.0 / (4.0 * comp.b_G**2 * comp.l_t)
    return plenum, plenum / (k_t * steady.mean_flow)


def _basic_dynamics(comp, space: _PerturbationSpace, Ainv, plenum, throttle_pole, F_slope):
    """System matrix of the basic model (Eq. 3.52 linearized): flow harmonics and plenum pressure.

    ``F_slope`` is the convolution matrix of ``d psi / d phi`` at the steady flow.
    """
    m, D = space.m, space.D
    n = m + 1
    A = np.zeros((n, n))
    A[:m, :m] = Ainv @ (F_slope - comp.mu_r * D)
    A[:m, m] = -Ainv @ space.e0  # errata 2
    A[m, 0] = plenum
    A[m, m] = -throttle_pole
    return A, _labels(space.N, ("phi",)) + ["p5"]


def _xhg_slopes(steady: SteadyState, space: _PerturbationSpace, keep_tau_perturbation) -> list:
    """The functions of the steady flow on the grid whose convolution matrices the rows of Table 3.1 hold.

    Returns ``[d psi_i / d phi, rotor-loss coupling, stator-loss coupling]`` (each shape (M,)): the momentum row's
    slope (errata 4), ``phi l_rs'`` (less ``l_r - l_rs`` when the ``tau_r`` perturbation is kept) and ``phi l_ss'``.
    """
    comp = steady.compressor
    phi_g = space.phi_g
    r = comp.reaction
    rise_slope, loss_slope = comp.rise_and_loss_slopes(phi_g)
    lrs_slope = r * loss_slope
    lss_slope = (1.0 - r) * loss_slope
    coupling_r = phi_g * lrs_slope
    if keep_tau_perturbation:
        lr_g = fourier.synthesize(steady.loss_rotor, space.th)
        coupling_r = coupling_r - (lr_g - r * comp.loss(phi_g))
    return [rise_slope, coupling_r, phi_g * lss_slope]


def _xhg_dynamics(comp, space: _PerturbationSpace, Ainv, plenum, throttle_pole, F_flow, F_slopes):
    """System matrix of the extended model (Table 3.1): flow, rotor-loss and stator-loss harmonics, plenum pressure.

    ``F_flow`` is the convolution matrix of the steady flow, ``F_slopes`` those of :func:`_xhg_slopes`.
    """
    m, D = space.m, space.D
    n = 3 * m + 1
    A = np.zeros((n, n))
    r_, s_, p_ = slice(m, 2 * m), slice(2 * m, 3 * m), 3 * m
    tb_r = comp.tau_f * comp.b_r
    tb_s = comp.tau_f * comp.b_s
    F_rise, F_rotor, F_stator = F_slopes
    A[:m, :m] = Ainv @ (F_rise - comp.mu_r * D)  # errata 4
    A[:m, r_] = -Ainv
    A[:m, s_] = -Ainv
    A[:m, p_] = -Ainv @ space.e0
    A[r_, :m] = F_rotor / tb_r  # errata 5
    A[r_, r_] = -(F_flow / tb_r + D)
    A[s_, :m] = F_stator / tb_s
    A[s_, s_] = -F_flow / tb_s
    A[p_, 0] = plenum
    A[p_, p_] = -throttle_pole
    return A, _labels(space.N, ("phi", "l_r", "l_s")) + ["p5"]


def _labels(N, groups):
    return list(_label_names(N, groups))


@functools.lru_cache(maxsize=32)
def _label_names(N, groups) -> tuple:
    names = []
    for g in groups:
        names.append(f"{g}_0")
        for k in range(1, N + 1):
            names += [f"{g}_c{k}", f"{g}_s{k}"]
    return tuple(names)
