"""Time-domain dynamics for the rig simulator: exact discretization of the extended model.

* :class:`ModalPlant` — the z-form state space (Eqs. 3.50–3.51) discretized exactly for piecewise-constant
  inputs (zero-order hold) in modal coordinates: each mode is a first-order complex recursion run with
  :func:`scipy.signal.lfilter`, so a whole run is a handful of vectorised filter calls (no Euler steps,
  no Python loop over samples).
* :func:`lifted` — exact sampled-data map of a continuous linear system over one hold interval
  (augmented matrix exponential), for the step-by-step closed-loop and nonlinear recursions.
* :class:`StalledCharacteristic` — the quasi-steady total-to-static characteristic extended below the
  measured range by a stalled branch (a valley and a reverse-flow rise), used by the nonlinear
  stall-inception model in :mod:`analysis.rig.simulator`.

Time is nondimensional (``tau = t u_w / r``) inside this module; the step ``h`` is in tau.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

__all__ = ["ModalPlant", "lifted", "StalledCharacteristic"]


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
            raise ValueError(f"modal discretization needs a well-conditioned eigenvector matrix; cond_1(V) = {cond:.3g}")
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
        self.gain = np.where(small, h * (1 + lh / 2), (self.pole - 1.0) / safe)                    # g0
        g1 = np.where(small, h * (0.5 + lh / 6), (self.pole - 1.0 - lh) / (safe**2 * h))
        self.gain1 = g1 if hold == "foh" else np.zeros_like(g1)                                     # g1
        self.hold = hold
        self.Bm = Vinv[keep] @ B                   # (k, m)
        self.Cm = (C @ V[:, keep]) * weight        # (p, k)
        self.D = np.asarray(D, float)
        self.Vinv_keep = Vinv[keep]
        self.n_inputs = B.shape[1]

    def simulate(self, U, z0=None, chunk: int = 32768) -> np.ndarray:
        """Outputs for held inputs ``U`` (n_samples, m); returns ``Y`` (n_samples, p).

        ``Y[j] = C z[j] + D U[j]``, ``z[j+1] = Ad z[j] + Bd U[j]``, ``z[0] = z0`` (default 0).
        ``U`` may also be a list of column blocks ``[U1, U2, ...]`` (concatenated along axis 1), which
        avoids building the stacked array.
        """
        blocks = [np.asarray(b, float) for b in (U if isinstance(U, (list, tuple)) else [U])]
        widths = np.cumsum([0] + [b.shape[1] for b in blocks])
        Bs = [(self.Bm.real[:, a:b], self.Bm.imag[:, a:b], self.D[:, a:b]) for a, b in zip(widths[:-1], widths[1:])]
        nonzero = [bool(np.any(b)) for b in blocks]             # skip all-zero input blocks (e.g. no AGV input)
        blocks = [b for b, nz in zip(blocks, nonzero) if nz] or blocks[:1]
        Bs = [x for x, nz in zip(Bs, nonzero) if nz] or Bs[:1]
        Cr, Ci = self.Cm.real, self.Cm.imag
        n = blocks[0].shape[0]
        Y = np.empty((n, self.Cm.shape[0]))
        w = np.zeros(self.lam.size, complex) if z0 is None else self.Vinv_keep @ z0
        b0, b1 = self.gain1, self.gain - self.gain1
        state = None                                  # lfilter (transposed direct form II) state per mode
        for start in range(0, n, chunk):
            sl = slice(start, start + chunk)
            # modal forcing, modes on rows (contiguous along time for lfilter)
            Q = np.empty((self.lam.size, min(chunk, n - start)), complex)
            Q.real = sum(br @ b[sl].T for b, (br, _, _) in zip(blocks, Bs))
            Q.imag = sum(bi @ b[sl].T for b, (_, bi, _) in zip(blocks, Bs))
            Wc = np.empty_like(Q)
            if state is None:                         # w[0] = w0: y[0] = b0 q[0] + zi
                state = w - b0 * Q[:, 0]
            for k in range(self.lam.size):
                # w[j] = p w[j-1] + g1 q[j] + (g0 - g1) q[j-1]:  b = [g1, g0 - g1], a = [1, -p]
                Wc[k], zf = scipy.signal.lfilter([b0[k], b1[k]], [1.0, -self.pole[k]], Q[k], zi=[state[k]])
                state[k] = zf[0]
            Y[sl] = (Cr @ Wc.real - Ci @ Wc.imag).T + sum(b[sl] @ d.T for b, (_, _, d) in zip(blocks, Bs))
        return Y

    def transfer_function(self, omega, outputs=None, inputs=None) -> np.ndarray:
        """Real-coefficient frequency response ``C (i w - A)^-1 B + D`` from the modal form, (p, m, n_freq).

        Conjugate modes are restored explicitly, so any sign of ``omega`` is valid. ``outputs`` and
        ``inputs`` select rows of C and columns of B (default all).
        """
        omega = np.atleast_1d(np.asarray(omega, float))
        outputs = slice(None) if outputs is None else np.asarray(outputs)
        inputs = slice(None) if inputs is None else np.asarray(inputs)
        lam = self.lam
        weight = np.where(lam.imag > 0, 2.0, 1.0)
        Cm = (self.Cm / weight)[outputs]            # undo the doubling
        Bm = self.Bm[:, inputs]
        cplx = lam.imag > 0
        lam_all = np.concatenate([lam, np.conj(lam[cplx])])
        C_all = np.hstack([Cm, np.conj(Cm[:, cplx])])
        B_all = np.vstack([Bm, np.conj(Bm[cplx])])
        R = 1.0 / (1j * omega[None, :] - lam_all[:, None])       # (k, f)
        return np.einsum("pk,kf,km->pmf", C_all, R, B_all, optimize=True) + self.D[outputs][:, inputs][:, :, None]


def lifted(A, B, T: float):
    """Exact sampled-data map over a hold of length ``T``: ``(Phi, Gamma)`` with
    ``x[k+1] = Phi x[k] + Gamma u[k]`` for ``x' = A x + B u`` and ``u`` constant over the interval."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = scipy.linalg.expm(M * T)
    return E[:n, :n], E[:n, n:]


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
        out = np.polyval(self._p, phi)
        mid = (phi < self.phi_branch) & (phi >= self.phi_valley)
        if mid.any():
            out = np.where(mid, np.polyval(self._herm, phi), out)
        low = phi < self.phi_valley
        if low.any():
            out = np.where(low, self.psi_valley + self.reverse_curvature * (phi - self.phi_valley) ** 2, out)
        return out


def _hermite(x0, x1, y0, y1, m0, m1):
    """Cubic polynomial (numpy.polyval order) with given end values and slopes."""
    A = np.array([[x0**3, x0**2, x0, 1.0], [x1**3, x1**2, x1, 1.0], [3 * x0**2, 2 * x0, 1.0, 0.0], [3 * x1**2, 2 * x1, 1.0, 0.0]])
    return np.linalg.solve(A, np.array([y0, y1, m0, m1]))
