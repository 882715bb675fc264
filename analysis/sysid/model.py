"""Rational models in pole-residue (partial-fraction) form.

A :class:`RationalModel` represents the common-denominator MIMO transfer function of thesis Eq. D.9,

    G(s) = g_k(s) * ( D + sum_j R_j / (s - p_j) ),

with poles ``p_j`` (complex, not necessarily in conjugate pairs: the complex-harmonic transfer functions
of thesis Eq. 3.75 / C.4 have no conjugate symmetry), residue matrices ``R_j`` of shape ``(n_out, n_in)``,
feedthrough ``D`` and optional known dynamics ``g_k(s)`` (Eq. D.5). The model is never expanded into
numerator/denominator polynomials: evaluation, zeros and realizations all work from this form.

Frequency variable: ``s = i*omega`` with ``omega`` in rotor frequencies (nondimensional time
``tau = t u_w / r``), so a pole ``p`` has growth rate ``Re p`` and frequency ``Im p`` in rotor frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg


@dataclass
class RationalModel:
    """Common-denominator rational model in pole-residue form (thesis Eq. D.9).

    Attributes
    ----------
    poles : ndarray, shape (n,), complex
        Poles ``p_j`` in the s-plane (rotor frequencies).
    residues : ndarray, shape (n, n_out, n_in), complex
        Residue matrices ``R_j``.
    feedthrough : ndarray, shape (n_out, n_in), complex
        Direct term ``D`` (zero for a strictly proper model).
    known_dynamics : callable or None
        ``g_k(s)`` of Eq. D.5, called with a complex array of shape (n_freq,) and returning shape
        (n_freq,) or (n_out, n_in, n_freq); multiplies the rational part.
    """

    poles: np.ndarray
    residues: np.ndarray
    feedthrough: np.ndarray
    known_dynamics: Callable | None = field(default=None, repr=False)

    def __post_init__(self):
        self.poles = np.asarray(self.poles, dtype=complex).reshape(-1)
        self.residues = np.asarray(self.residues, dtype=complex)
        if self.residues.ndim == 1:
            self.residues = self.residues[:, None, None]
        if self.residues.shape[0] != self.poles.size:
            raise ValueError(
                f"residues: expected first axis of length n_poles = {self.poles.size}, got shape {self.residues.shape}"
            )
        self.feedthrough = np.broadcast_to(np.asarray(self.feedthrough, dtype=complex), self.residues.shape[1:]).copy()

    # ------------------------------------------------------------------ basic properties
    @property
    def order(self) -> int:
        """Number of poles (McMillan degree of the modal realization with rank-one residues)."""
        return int(self.poles.size)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_out, n_in)``."""
        return tuple(self.residues.shape[1:])

    def is_conjugate_symmetric(self, rtol: float = 1e-8) -> bool:
        """True if ``G(conj s) = conj G(s)`` (an ordinary real system): poles and residues in conjugate pairs.

        Parameters
        ----------
        rtol : float
            Relative tolerance on the pairing of poles (of ``max |p|``), residues (of ``max |R|``) and on the
            imaginary part of the feedthrough.

        Returns
        -------
        bool
            Real feedthrough and every pole paired with a conjugate whose residue is the conjugate one.
        """
        p, R = self.poles, self.residues
        if not np.allclose(self.feedthrough.imag, 0, atol=rtol * max(1.0, np.abs(self.feedthrough).max(initial=0))):
            return False
        used = np.zeros(p.size, bool)
        scale = max(np.abs(p).max(initial=0.0), 1e-300)
        for j in range(p.size):
            if used[j]:
                continue
            d = np.abs(p - np.conj(p[j]))
            d[used] = np.inf
            k = int(np.argmin(d))
            if d[k] > rtol * scale:
                return False
            if not np.allclose(R[k], np.conj(R[j]), atol=rtol * max(np.abs(R).max(), 1e-300)):
                return False
            used[j] = used[k] = True
        return True

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, s) -> np.ndarray:
        """Evaluate ``G(s)``.

        Parameters
        ----------
        s : array_like, shape (n_freq,), complex
            Laplace variable in rotor frequencies.

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        C = 1.0 / (s[:, None] - self.poles[None, :])  # (n_freq, n)
        G = np.einsum("kj,joi->oik", C, self.residues) + self.feedthrough[:, :, None]
        if self.known_dynamics is not None:
            G = G * np.broadcast_to(np.asarray(self.known_dynamics(s)), G.shape)
        return G

    def frequency_response(self, omega) -> np.ndarray:
        """``G(i*omega)``, shape (n_out, n_in, n_freq); ``omega`` in rotor frequencies (may be negative).

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Frequencies, rotor frequencies; negative ones for counter-rotating waves of a complex harmonic.

        Returns
        -------
        ndarray, shape (n_out, n_in, n_freq), complex
            The model's frequency response (with the known dynamics).
        """
        return self.evaluate(1j * np.asarray(omega, dtype=float))

    # ------------------------------------------------------------------ modal data
    def modal_realization(self, rtol: float = 1e-12):
        """Diagonal (modal) realization ``(A, B, C, D)`` from the residues, rank-revealing per pole.

        Each residue matrix is factored ``R_j = C_j B_j`` by SVD, keeping singular values above
        ``rtol * max|R|``; the state dimension is the sum of the residue ranks (the McMillan degree
        when the poles are distinct). Known dynamics are not included.

        Parameters
        ----------
        rtol : float
            Relative singular-value threshold of the residue ranks.

        Returns
        -------
        A : ndarray, shape (n_x, n_x), complex
            Diagonal, the poles repeated by their residue rank (``n_x`` the sum of the ranks).
        B : ndarray, shape (n_x, n_in), complex
        C : ndarray, shape (n_out, n_x), complex
        D : ndarray, shape (n_out, n_in), complex
            A copy of the feedthrough.
        """
        blocks_B, blocks_C, eig = [], [], []
        scale = max(np.abs(self.residues).max(initial=0.0), 1e-300)
        for pj, Rj in zip(self.poles, self.residues):
            U, S, Vh = np.linalg.svd(Rj)
            r = max(1, int(np.sum(S > rtol * scale)))
            sq = np.sqrt(S[:r])
            blocks_C.append(U[:, :r] * sq)
            blocks_B.append(sq[:, None] * Vh[:r])
            eig.extend([pj] * r)
        A = np.diag(np.asarray(eig, dtype=complex))
        B = np.vstack(blocks_B) if blocks_B else np.zeros((0, self.shape[1]), complex)
        C = np.hstack(blocks_C) if blocks_C else np.zeros((self.shape[0], 0), complex)
        return A, B, C, self.feedthrough.copy()

    def zeros(self, output: int | None = None, input: int | None = None) -> np.ndarray:
        """Zeros of channel ``(output, input)``, or the transmission zeros of a square model.

        Computed as the finite generalized eigenvalues of the system pencil of the modal realization,
        ``[[A - sI, B], [C, D]]`` (no polynomial is formed). For a SISO model the arguments may be omitted.

        Parameters
        ----------
        output, input : int or None
            Channel indices (0-based; harmonic positions of the FRD, not harmonic numbers); both None for the
            transmission zeros of a square model.

        Returns
        -------
        ndarray, shape (n_zeros,), complex
            Finite zeros (modulus below 1e8 times the largest pole modulus), rotor frequencies, sorted.

        Raises
        ------
        ValueError
            Only one index given, an index out of range, or no channel for a non-square model.
        """
        A, B, C, D = self.modal_realization()
        n_out, n_in = self.shape
        if output is None and input is None:
            if n_out != n_in:
                raise ValueError(
                    f"output/input: expected a channel for a non-square model of shape {self.shape}, got none"
                )
        else:
            if output is None or input is None:
                raise ValueError("output/input: expected both indices or neither, got one")
            if not (0 <= output < n_out and 0 <= input < n_in):
                raise ValueError(f"output/input: expected indices within {self.shape}, got ({output}, {input})")
            B, C, D = B[:, [input]], C[[output], :], D[[output]][:, [input]]
        n = A.shape[0]
        M = np.block([[A, B], [C, D]])
        N = np.zeros_like(M)
        N[:n, :n] = np.eye(n)
        with np.errstate(all="ignore"):
            w = scipy.linalg.eig(M, N, right=False)
        w = w[np.isfinite(w)]
        big = 1e8 * max(1.0, np.abs(np.diag(A)).max(initial=1.0))
        return np.sort_complex(w[np.abs(w) < big])

    def stable(self) -> bool:
        """True if every pole has a negative real part.

        Returns
        -------
        bool
            Every pole decays (``Re p < 0``).
        """
        return bool(np.all(self.poles.real < 0))

    def to_dict(self) -> dict:
        """JSON-friendly dictionary (complex numbers as ``[re, im]``).

        Returns
        -------
        dict
            ``poles`` (n, 2), ``residues`` (n, n_out, n_in, 2) and ``feedthrough`` (n_out, n_in, 2) as nested lists.
        """

        def c(a):
            a = np.asarray(a)
            return np.stack([a.real, a.imag], axis=-1).tolist()

        return {"poles": c(self.poles), "residues": c(self.residues), "feedthrough": c(self.feedthrough)}
