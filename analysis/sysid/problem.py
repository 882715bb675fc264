"""The fitting problem in the fitter's coordinates (thesis Eq. D.5; scaling of App. D.2).

:func:`apply_known_dynamics` divides the data by the known dynamics ``g_k(s)`` and folds ``|g_k|`` and the
frequency weighting ``w(s)`` into the residual weights (Eq. D.5). :func:`build_problem` turns the data
into the arrays every later step uses: the channels as columns, for real systems the data mirrored to
negative frequencies, the Laplace variable scaled to ``|z| <= 1``, the weights of the chosen criterion
and, for real systems, the non-negative half of the data on which the real-arithmetic steps run.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from analysis.sysid.refine import PoleResidueParameters, residual_and_jacobian
from analysis.sysid.residues import model_values

__all__ = ["FitProblem", "apply_known_dynamics", "build_problem"]


def apply_known_dynamics(
    s: np.ndarray, g: np.ndarray, W: np.ndarray, known_dynamics: Callable | None, weighting: Callable | None
) -> tuple[np.ndarray, np.ndarray]:
    """Data and weights of the rational part (Eq. D.5).

    Parameters
    ----------
    s : ndarray, shape (n_freq,), complex
        Laplace variable ``i omega`` of the data (rotor frequencies).
    g, W : ndarray, shape (n_out, n_in, n_freq)
        Measured response and residual weights.
    known_dynamics : callable or None
        ``g_k(s)``, (n_freq,) or the response shape; the rational part is fitted to ``g / g_k`` with the
        weights ``|g_k| W`` - the same residual as Eq. D.5.
    weighting : callable or None
        Positive ``w(s)`` multiplying the *squared* residual (the weights are multiplied by ``sqrt(w)``).

    Returns
    -------
    g_fit, W_fit : ndarray, shape (n_out, n_in, n_freq)

    Raises
    ------
    ValueError
        ``g_k`` zero or not finite, or ``w`` not positive and finite, at a data frequency.
    """
    g_fit = g
    if known_dynamics is not None:
        gk = np.broadcast_to(np.asarray(known_dynamics(s), dtype=complex), g.shape)
        if not np.all(np.isfinite(gk)) or np.any(gk == 0):
            raise ValueError(
                "known_dynamics: expected finite non-zero values at every data frequency, got zeros or NaN"
            )
        g_fit = g / gk
        W = W * np.abs(gk)
    if weighting is not None:
        ww = np.broadcast_to(np.asarray(weighting(s), dtype=float), g.shape)
        if not np.all(np.isfinite(ww)) or np.any(ww <= 0):
            raise ValueError("weighting: expected positive finite values of w(s) at every data frequency, got others")
        W = W * np.sqrt(ww)
    return g_fit, W


@dataclass
class FitProblem:
    """Data of one fit in scaled coordinates (channels ``m = n_out * n_in`` as columns).

    Attributes
    ----------
    wz : ndarray, shape (N,)
        Frequencies of the fitted points, rotor frequencies (mirrored to negative ones for real systems).
    scale : float
        ``max |wz|``; the fitter works in ``z = i wz / scale``.
    z : ndarray, shape (N,), complex
    Gc, Wc : ndarray, shape (N, m)
        Data and residual weights (linear criterion) at ``z``; a mirrored pair shares the weight of its point.
    W_crit : ndarray, shape (N, m)
        Weights of the chosen criterion (``Wc``, or ``Wc |Gc|`` for the log criterion).
    zn, Gn, Wn : ndarray
        Points of the refinement: for real systems the non-negative half with each point's full weight
        (the mirrored half of the residual is its exact conjugate), else ``z, Gc, W_crit``.
    Wh : ndarray or None
        Linear-criterion weights of the non-negative half (real systems), for the real residue solve.
    half_sk : bool
        The SK iteration runs in real arithmetic on the non-negative half (real system, orthonormal basis).
    criterion : str
    proper : bool
    real : bool
    """

    wz: np.ndarray
    scale: float
    z: np.ndarray
    Gc: np.ndarray
    Wc: np.ndarray
    W_crit: np.ndarray
    zn: np.ndarray
    Gn: np.ndarray
    Wn: np.ndarray
    Wh: np.ndarray | None
    half_sk: bool
    criterion: str
    proper: bool
    real: bool

    @property
    def m(self) -> int:
        """Number of channels."""
        return self.Gc.shape[1]

    @property
    def roundoff(self) -> float:
        """Cost of a model exact to round-off (relative 1e-13) in every data value."""
        return float(np.sum(np.abs(self.W_crit * (self.Gc if self.criterion == "linear" else 1.0)) ** 2)) * 1e-26

    def cost(self, poles, R, D) -> float:
        """True criterion ``sum |r|^2`` on all (mirrored) points (Eq. D.5, or Eq. D.6 for the log criterion).

        Parameters
        ----------
        poles, R, D : ndarray, complex
            Poles ``(n,)`` (scaled), residues ``(n, m)`` and feedthrough ``(m,)`` of the model.

        Returns
        -------
        float
            The criterion (chi^2 when the weights come from ``std``).
        """
        par = PoleResidueParameters(poles, self.m, self.proper, False)
        r, _ = residual_and_jacobian(
            self.z, self.Gc, self.W_crit, par, par.theta_from(poles, R, D), self.criterion, want_jac=False
        )
        return float(r @ r)

    def half_cost(self, poles, R, D) -> float:
        """True criterion on the non-negative half (real systems; equals :meth:`cost` for symmetric models).

        Parameters
        ----------
        poles, R, D : ndarray, complex
            As in :meth:`cost`.

        Returns
        -------
        float
            ``sum |r|^2`` over :attr:`zn` with each point's full weight (a non-finite log residual counts 1e300).
        """
        Hm = model_values(self.zn, poles, R, D)
        if self.criterion == "linear":
            e = self.Wn * (Hm - self.Gn)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                e = self.Wn * np.log(Hm / self.Gn)
            e = np.where(np.isfinite(e), e, 1e150)
        return float(np.sum(e.real**2 + e.imag**2))

    def sk_cost(self, poles, R, D) -> float:
        """The criterion in the coordinates of the SK iteration (half data if :attr:`half_sk`).

        Parameters
        ----------
        poles, R, D : ndarray, complex
            As in :meth:`cost` (the residues of the half-data solve if :attr:`half_sk`).

        Returns
        -------
        float
            :meth:`half_cost` or :meth:`cost`.
        """
        return self.half_cost(poles, R, D) if self.half_sk else self.cost(poles, R, D)


def build_problem(
    w: np.ndarray, g_fit: np.ndarray, W: np.ndarray, *, real: bool, criterion: str, proper: bool, basis: str
) -> FitProblem:
    """Channels as columns, mirrored (``real``) and scaled data of one fit.

    Parameters
    ----------
    w : ndarray, shape (n_freq,)
        Frequencies, rotor frequencies (non-negative if ``real``).
    g_fit, W : ndarray, shape (n_out, n_in, n_freq)
        Data and weights of the rational part (:func:`apply_known_dynamics`).
    real, criterion, proper, basis
        As in :class:`analysis.sysid.settings.FitSettings`.

    Returns
    -------
    FitProblem

    Raises
    ------
    ValueError
        All frequencies zero.
    """
    n_out, n_in, N = g_fit.shape
    m = n_out * n_in
    Gc = g_fit.reshape(m, N).T.copy()
    Wc = W.reshape(m, N).T.copy()
    wz = w.copy()
    if real:
        pos = w > 0
        wz = np.concatenate([-w[pos][::-1], w])
        Gc = np.vstack([np.conj(Gc[pos][::-1]), Gc])
        # each mirrored pair represents one measured point: weight 1/sqrt(2) on both halves
        Wc = np.vstack([Wc[pos][::-1], Wc])
        Wc[np.abs(wz) > 0] /= np.sqrt(2.0)
    scale = float(np.max(np.abs(wz)))
    if scale == 0:
        raise ValueError("frequency: expected at least one non-zero frequency, got all zeros")
    z = 1j * wz / scale
    W_crit = Wc if criterion == "linear" else Wc * np.abs(Gc)
    Wh = None
    if real:
        keep = wz >= 0
        restore = np.where(wz[keep] > 0, np.sqrt(2.0), 1.0)[:, None]
        zn, Gn, Wn, Wh = z[keep], Gc[keep], W_crit[keep] * restore, Wc[keep] * restore
    else:
        zn, Gn, Wn = z, Gc, W_crit
    return FitProblem(
        wz,
        scale,
        z,
        Gc,
        Wc,
        W_crit,
        zn,
        Gn,
        Wn,
        Wh,
        bool(real and basis == "orthonormal"),
        criterion,
        bool(proper),
        bool(real),
    )
