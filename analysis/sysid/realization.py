"""State-space realization of identified models (thesis App. D.2, Chen 1984).

``realize(model, method="balanced")`` follows the thesis: Markov parameters -> block Hankel matrix ->
SVD -> minimal balanced realization (Ho-Kalman / Kung). Continuous-time Markov parameters of a model
whose poles span decades grow like ``p^k`` and are useless numerically, so the model is first mapped by
the bilinear transform ``z = (w0 + s)/(w0 - s)`` to discrete time, where the Markov parameters of the
stable part decay; the balanced discrete realization is mapped back exactly (the bilinear transform
preserves the Gramians, hence balancing and Hankel singular values). The Hankel matrix has at most
~400 rows; if the slowest discrete mode has not decayed within that horizon the realization is still
exact and minimal but balanced only with respect to the finite-horizon Gramians.

Unstable models (the compressor is open-loop unstable below stall): the Markov parameters of the
antistable part diverge - the numerical problem the thesis mentions. Here the model is split in
partial-fraction form into a stable part ``G_s`` and an antistable part ``G_u``; ``G_u(-s)`` is stable, is
realized the same way and is flipped back (``A -> -A, C -> -C``). The result is block diagonal
``diag(A_s, A_u)`` with each block balanced; poles stay where they are.

``method="modal"`` returns the diagonal realization straight from the residues.

The result is a :class:`StateSpaceModel` (complex matrices are allowed: complex-harmonic transfer
functions, Eq. 3.75); ``.to_control()`` returns a ``control.StateSpace`` for a real system (python-control
silently drops imaginary parts, so complex systems are refused).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.sysid import _validate as V
from analysis.sysid.model import RationalModel


@dataclass
class StateSpaceModel:
    """Continuous-time state space ``dx/dtau = A x + B u, y = C x + D u`` (tau in rotor revolutions/2pi).

    Attributes
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, n_in)
    C : ndarray, shape (n_out, n)
    D : ndarray, shape (n_out, n_in)
    hankel_singular_values : ndarray or None
        Hankel singular values of the balanced blocks (stable block first, then antistable).
    n_stable : int
        Dimension of the stable block (the first ``n_stable`` states).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    hankel_singular_values: np.ndarray | None = None
    n_stable: int = 0

    @property
    def is_real(self) -> bool:
        return all(
            np.allclose(np.asarray(M).imag, 0, atol=1e-10 * max(1.0, np.abs(M).max(initial=0)))
            for M in (self.A, self.B, self.C, self.D)
        )

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` (rotor frequencies).

        Returns
        -------
        ndarray, shape (n,), complex
            The poles of the realization.
        """
        return np.linalg.eigvals(self.A)

    def frequency_response(self, omega) -> np.ndarray:
        """``C (i omega I - A)^{-1} B + D``, shape (n_out, n_in, n_freq).

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Frequencies, rotor frequencies (may be negative).

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex
            The frequency response (through the eigendecomposition of ``A``).
        """
        omega = np.atleast_1d(np.asarray(omega, float))
        w, V_ = np.linalg.eig(self.A)
        Bm = np.linalg.solve(V_, self.B)
        Cm = self.C @ V_
        out = np.empty((self.C.shape[0], self.B.shape[1], omega.size), complex)
        for k, om in enumerate(omega):
            out[:, :, k] = (Cm / (1j * om - w)) @ Bm + self.D
        return out

    def to_control(self):
        """``control.StateSpace`` of a real system; ``ValueError`` for complex matrices.

        Returns
        -------
        control.StateSpace
            The continuous-time system with the real parts of ``A, B, C, D``.

        Raises
        ------
        ValueError
            A complex matrix (a complex-harmonic transfer function).
        """
        if not self.is_real:
            raise ValueError(
                "to_control: expected real state-space matrices (an ordinary real system), got complex "
                "ones (a complex-harmonic transfer function); python-control would drop the imaginary parts"
            )
        import control

        return control.ss(np.real(self.A), np.real(self.B), np.real(self.C), np.real(self.D))


def markov_parameters_discrete(model: RationalModel, w0: float, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Markov parameters of the bilinear-transformed model ``G(s)``, ``s = w0 (z - 1)/(z + 1)``.

    ``R/(s - p)`` becomes ``R/(w0 - p) + R (1 + z_p)/(w0 - p) / (z - z_p)`` with ``z_p = (w0 + p)/(w0 - p)``,
    so ``h_0 = D + sum R/(w0 - p)`` and ``h_k = sum R (1 + z_p)/(w0 - p) z_p^(k-1)``.

    Parameters
    ----------
    model : RationalModel
        The model (known dynamics ignored).
    w0 : float
        Bilinear-transform frequency, rotor frequencies.
    k : int
        Number of Markov parameters after ``h_0``.

    Returns
    -------
    h0 : ndarray, shape (n_out, n_in)
    h : ndarray, shape (k, n_out, n_in)
        ``h_1 .. h_k``.
    """
    p = model.poles
    zp = (w0 + p) / (w0 - p)
    Rt = model.residues * ((1 + zp) / (w0 - p))[:, None, None]
    h0 = model.feedthrough + np.sum(model.residues / (w0 - p)[:, None, None], axis=0)
    powers = zp[None, :] ** np.arange(k)[:, None]  # (k, n)
    h = np.einsum("kj,joi->koi", powers, Rt)
    return h0, h


def _ho_kalman(model: RationalModel, w0: float, tol: float):
    """Balanced discrete realization from the Hankel matrix, mapped back to continuous time."""
    n = model.order
    n_out, n_in = model.shape
    if n == 0:
        return (np.zeros((0, 0)), np.zeros((0, n_in)), np.zeros((n_out, 0)), model.feedthrough.copy(), np.zeros(0))
    # McMillan degree of the modal form: sum of the residue ranks
    n_mc = model.modal_realization()[0].shape[0]
    zp = (w0 + model.poles) / (w0 - model.poles)
    # enough block rows that the slowest mode has decayed (then the realization is balanced with the
    # infinite Gramians), at least enough for the rank, at most ~1500 Hankel rows (cost)
    rmax = float(np.max(np.abs(zp)))
    decay = int(np.ceil(np.log(1e-17) / np.log(rmax))) if rmax < 1 else 4 * n_mc
    r_min = int(np.ceil(n_mc / min(n_out, n_in))) + 2
    r = int(max(r_min, min(decay // 2 + 1, 400 // max(n_out, n_in))))
    h0, h = markov_parameters_discrete(model, w0, 2 * r)
    idx = np.arange(r)[:, None] + np.arange(r)[None, :]  # block (i, j) holds h_{i+j+1}
    H = h[idx].transpose(0, 2, 1, 3).reshape(r * n_out, r * n_in)
    Hs = h[idx + 1].transpose(0, 2, 1, 3).reshape(r * n_out, r * n_in)
    if model.is_conjugate_symmetric():
        H, Hs, h0 = H.real, Hs.real, h0.real
    U, S, Vh = np.linalg.svd(H)
    nr = int(np.sum(S > tol * S[0])) if S[0] > 0 else 0
    nr = min(nr, n_mc)
    U, S, Vh = U[:, :nr], S[:nr], Vh[:nr]
    sq = np.sqrt(S)
    Ad = (U.conj().T @ Hs @ Vh.conj().T) / sq[:, None] / sq[None, :]
    Bd = (sq[:, None] * Vh)[:, :n_in]
    Cd = (U * sq[None, :])[:n_out, :]
    Dd = h0
    # inverse bilinear transform (Gramian preserving)
    I = np.eye(nr)
    M = np.linalg.inv(Ad + I)
    A = w0 * M @ (Ad - I)
    B = np.sqrt(2 * w0) * M @ Bd
    C = np.sqrt(2 * w0) * Cd @ M
    D = Dd - Cd @ M @ Bd
    return A, B, C, D, S


def realize(
    model: RationalModel, method: str = "balanced", *, w0: float | None = None, tol: float = 1e-12
) -> StateSpaceModel:
    """State-space realization of a pole-residue model.

    Parameters
    ----------
    model : RationalModel
        Identified model; known dynamics are not realized (realize them separately).
    method : {"balanced", "modal"}
        ``"balanced"``: Hankel-SVD minimal balanced realization (App. D.2), stable and antistable parts
        separately (see module docstring). ``"modal"``: diagonal realization from the residues.
    w0 : float, optional
        Bilinear-transform frequency (rotor frequencies); default the geometric mean of the pole moduli.
    tol : float
        Relative Hankel singular-value threshold for the minimal order.

    Returns
    -------
    StateSpaceModel
    """
    V.choice(method, "method", ("balanced", "modal"))
    if not isinstance(model, RationalModel):
        raise ValueError(f"model: expected a RationalModel, got {type(model).__name__}")
    if method == "modal":
        A, B, C, D = model.modal_realization()
        n_st = int(np.sum(np.diag(A).real < 0))
        return StateSpaceModel(A, B, C, D, None, n_st)
    p = model.poles
    if np.any(p.real == 0):
        raise ValueError(
            "model: expected no poles on the imaginary axis for the balanced realization, got some; use method='modal'"
        )
    if w0 is None:
        w0 = float(np.exp(np.mean(np.log(np.abs(p))))) if p.size else 1.0
    st = p.real < 0
    Gs = RationalModel(p[st], model.residues[st], model.feedthrough)
    Gu_m = RationalModel(-p[~st], -model.residues[~st], np.zeros_like(model.feedthrough))  # G_u(-s)
    As, Bs, Cs, Ds, Ss = _ho_kalman(Gs, w0, tol)
    Au, Bu, Cu, Du, Su = _ho_kalman(Gu_m, w0, tol)
    Au, Cu = -Au, -Cu
    D = Ds + Du
    ns, nu = As.shape[0], Au.shape[0]
    A = np.zeros((ns + nu, ns + nu), dtype=np.result_type(As, Au))
    A[:ns, :ns], A[ns:, ns:] = As, Au
    B = np.vstack([Bs, Bu])
    C = np.hstack([Cs, Cu])
    return StateSpaceModel(A, B, C, D, np.concatenate([Ss, Su]), ns)
