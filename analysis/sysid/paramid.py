"""Parameter identification of the extended Hynes-Greitzer model from transfer functions (thesis App. E).

In uniform steady flow the XHG model (thesis §3.3-3.4, Table 3.1 with the errata in
``shared/docs/thesis-errata.md``) decouples per spatial harmonic, and the complex-harmonic transfer
function from the AGV harmonic ``delta gamma_n`` (radians) to the flow harmonic ``delta phi_n`` at the
sensor station ``x_m`` has a closed form. With ``s = i omega`` (rotor frequencies), ``mu = mu_r + mu_s +
mu_i + mu_a``, loss slope ``l' = dpsi_i/dphi - dpsi/dphi`` split by the reaction ``r`` (Eqs. 3.56-3.57),
lags ``tau_r = tau_f b_r / phi``, ``tau_s = tau_f b_s / phi`` (Eqs. 3.61-3.62):

harmonic n >= 1 (``D_theta = -i n``; Eqs. 3.9-3.22, 3.28, 3.43, 3.47, 3.63-3.64)::

    den_n = (mu + 2/n) s - dpsi_i/dphi - i n mu_r + r l' / (1 + tau_r (s - i n)) + (1 - r) l' / (1 + tau_s s)
    g_nn  = exp(n x_m) * [ (dpsi/dgamma + i mu_a phi (1 + n mu_a / 2) s) / den_n  -  i n mu_a phi ]

The ``s``-term of the numerator is the AGV rate input ``A_phidot^-1 (A21 F_gamma + P_gamma)``, the last
term the direct AGV flow ``E^(x_m) F_gamma`` of Eq. 3.47; the rotor lag is seen in the rotor frame
(frequency ``omega - n``).

harmonic 0 (surge; erratum 1: ``A_phidot = l_t``, erratum 2: plenum coupling with a minus sign)::

    den_0 = l_t s - dpsi_i/dphi + r l'/(1 + tau_r s) + (1 - r) l'/(1 + tau_s s) + k_t phi / (1 + 4 b_G^2 l_t k_t phi s)
    g_00  = dpsi/dgamma / den_0,     l_t = l1 + l4 + mu_a + mu_c

The identified vector (Eq. E.1) is ``xi = [mu_r, mu_s, mu_a, x_m, r, tau_f, dpsi/dphi, dpsi/dgamma, k_t]``;
``dpsi_i/dphi`` at the operating point, ``mu_i``, ``b_r``, ``b_s``, ``l1``, ``l4``, ``b_G`` and ``phi`` are fixed.
The fit minimises Eq. E.2 over all harmonics at once, weighted by the data's STD, with
``scipy.optimize.least_squares``; confidence intervals come from the Jacobian at the optimum.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
import scipy.special

from analysis.sysid import _validate as V
from analysis.model.parameters import UniformFlowPoint, nominal_parameters  # noqa: F401  (re-exported: App. E's API)
from analysis.sysid.fit import FitWarning

PARAMETERS = ("mu_r", "mu_s", "mu_a", "x_m", "r", "tau_f", "dpsi_dphi", "dpsi_dgamma", "k_t")
LABELS = {
    "mu_r": "μ_r",
    "mu_s": "μ_s",
    "mu_a": "μ_a",
    "x_m": "x_m",
    "r": "r",
    "tau_f": "τ_f",
    "dpsi_dphi": "∂ψ/∂φ",
    "dpsi_dgamma": "∂ψ/∂γ",
    "k_t": "k_t",
}


def uniform_flow_transfer_function(omega, harmonics, xi: dict, fixed: UniformFlowPoint) -> np.ndarray:
    """Closed-form uniform-flow diagonal transfer functions ``g_nn(i omega; xi)`` (see module docstring).

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Rotor frequencies (may be negative).
    harmonics : sequence of int
        Harmonic numbers ``n >= 0``.
    xi : dict
        Parameters named as in :data:`PARAMETERS`.
    fixed : UniformFlowPoint

    Returns
    -------
    ndarray, shape (n_harmonics, n_freq), complex
        ``delta phi_n(x_m) / delta gamma_n`` per radian of AGV deflection.
    """
    s = 1j * np.asarray(omega, float)
    f = fixed
    phi = f.phi
    mu_c = xi["mu_r"] + xi["mu_s"] + f.mu_i
    mu = mu_c + xi["mu_a"]
    lp = f.dpsi_i_dphi - xi["dpsi_dphi"]
    r = xi["r"]
    tau_r = xi["tau_f"] * f.b_r / phi
    tau_s = xi["tau_f"] * f.b_s / phi
    out = []
    for n in harmonics:
        n = int(n)
        if n < 0:
            raise ValueError(f"harmonics: expected harmonic numbers >= 0, got {n}")
        if n == 0:
            l_t = f.l1 + f.l4 + xi["mu_a"] + mu_c
            kt = xi["k_t"]
            den = (
                l_t * s
                - f.dpsi_i_dphi
                + r * lp / (1 + tau_r * s)
                + (1 - r) * lp / (1 + tau_s * s)
                + kt * phi / (1 + 4 * f.b_G**2 * l_t * kt * phi * s)
            )
            out.append(xi["dpsi_dgamma"] / den)
        else:
            den = (
                (mu + 2.0 / n) * s
                - f.dpsi_i_dphi
                - 1j * n * xi["mu_r"]
                + r * lp / (1 + tau_r * (s - 1j * n))
                + (1 - r) * lp / (1 + tau_s * s)
            )
            num = xi["dpsi_dgamma"] + 1j * xi["mu_a"] * phi * (1 + n * xi["mu_a"] / 2) * s
            out.append(np.exp(n * xi["x_m"]) * (num / den - 1j * n * xi["mu_a"] * phi))
    return np.array(out)


@dataclass
class ParameterEstimate:
    """Result of :func:`identify_parameters` (thesis App. E table).

    Attributes
    ----------
    names : tuple of str
    xi0, xi : ndarray, shape (n_par,)
        Initial (nominal) and identified parameters.
    std : ndarray, shape (n_par,)
        One-sigma standard errors from ``(J^T J)^-1`` (scaled by chi^2/dof when no STD was given).
    confidence : float
        Confidence level of ``ci``.
    ci : ndarray, shape (n_par, 2)
        Confidence intervals ``xi -/+ z std``.
    chi2, dof : float, int
    correlation : ndarray, shape (n_par, n_par)
    success : bool
    message : str
    """

    names: tuple
    xi0: np.ndarray
    xi: np.ndarray
    std: np.ndarray
    confidence: float
    ci: np.ndarray
    chi2: float
    dof: int
    correlation: np.ndarray
    success: bool
    message: str
    fixed: UniformFlowPoint | None = None
    free: tuple = field(default_factory=tuple)

    def as_dict(self, which: str = "xi") -> dict:
        """The parameters as ``{name: value}``.

        Parameters
        ----------
        which : {"xi", "xi0", "std"}
            The attribute to read: the identified parameters, the nominal ones or their standard errors.

        Returns
        -------
        dict
            ``{name: float}`` in the order of :attr:`names` (nondimensional, table E.1's parameters).
        """
        return dict(zip(self.names, getattr(self, which)))

    def table(self, truth: dict | None = None):
        """``pandas.DataFrame`` with rows xi_0, xi, std, CI low/high (and truth if given), one column per parameter.

        Parameters
        ----------
        truth : dict or None
            ``{name: value}`` of the parameters of the compressor actually simulated; a first row ``truth``.

        Returns
        -------
        pandas.DataFrame
            Column ``row`` (``truth``, ``xi_0``, ``xi``, ``std``, ``ci_low``, ``ci_high``), then one column per
            parameter, labelled as in table E.1 (:data:`LABELS`).
        """
        import pandas as pd

        rows = {"xi_0": self.xi0, "xi": self.xi, "std": self.std, "ci_low": self.ci[:, 0], "ci_high": self.ci[:, 1]}
        if truth is not None:
            rows = {"truth": np.array([truth[k] for k in self.names]), **rows}
        df = pd.DataFrame(
            {"row": list(rows)} | {LABELS.get(k, k): [rows[r][i] for r in rows] for i, k in enumerate(self.names)}
        )
        return df


def identify_parameters(
    omega,
    harmonics,
    response,
    xi0: dict,
    fixed: UniformFlowPoint,
    *,
    std=None,
    free=PARAMETERS,
    confidence: float = 0.95,
    missing: str = "raise",
) -> ParameterEstimate:
    """Fit ``xi`` to uniform-flow diagonal transfer functions with the cost of Eq. E.2 (all harmonics at once).

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Rotor frequencies of the measurements (strictly increasing, may be negative).
    harmonics : sequence of int, length n_h
        Harmonic number of each row of ``response``.
    response : array_like, shape (n_h, n_freq), complex
        Measured ``g_nn(i omega)`` per radian of AGV deflection.
    xi0 : dict
        Initial estimate (nominal values), all of :data:`PARAMETERS`.
    fixed : UniformFlowPoint
    std : array_like, optional, broadcastable to response
        STD of the complex estimates (``E|g_meas - g|^2 = std^2``); residuals are ``sqrt(2)(g_hat - g)/std``.
    free : sequence of str
        Parameters to estimate; the others stay at ``xi0``.
    confidence : float
        Level of the reported intervals (normal quantile).
    missing : {"raise", "omit"}
        What a non-finite ``response`` entry means: an error (default), or a frequency at which that
        harmonic was not measured (measured FRDs on a common frequency grid); omitted points do not count
        in the degrees of freedom. Every harmonic needs at least one measured point.

    Returns
    -------
    ParameterEstimate
    """
    w = V.frequency_vector(omega, "omega")
    harmonics = [int(n) for n in harmonics]
    g, measured = _measured_response(response, harmonics, w.size, missing)
    free = _check_parameter_names(xi0, free)
    sd, W = _residual_weights(std, measured, g.shape, missing)
    g_meas = g[measured]
    base = {k: float(v) for k, v in xi0.items()}
    x0 = np.array([base[k] for k in free])
    typical = np.maximum(np.abs(x0), 1e-2)

    def unpack(x):
        d = dict(base)
        d.update(zip(free, x * typical))
        return d

    def resid(x):
        e = W * (uniform_flow_transfer_function(w, harmonics, unpack(x), fixed)[measured] - g_meas)
        return np.concatenate([e.real, e.imag])

    sol = scipy.optimize.least_squares(
        resid, x0 / typical, method="trf", x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000
    )
    x = sol.x * typical
    chi2 = float(sol.fun @ sol.fun)
    dof = int(sol.fun.size - x.size)
    std_x, ci, corr = _confidence_intervals(sol.jac / typical[None, :], x, chi2, dof, sd is None, confidence)
    if not sol.success:
        warnings.warn(f"parameter identification did not converge: {sol.message}", FitWarning, stacklevel=2)
    if sd is not None and chi2 / max(dof, 1) > 1 + 5 * np.sqrt(2.0 / max(dof, 1)):
        warnings.warn(
            f"parameter identification residual inconsistent with the std: chi2/dof = {chi2 / dof:.3g}; "
            "the intervals assume the model is right",
            FitWarning,
            stacklevel=2,
        )
    return ParameterEstimate(
        names=free,
        xi0=x0,
        xi=x,
        std=std_x,
        confidence=confidence,
        ci=ci,
        chi2=chi2,
        dof=dof,
        correlation=corr,
        success=bool(sol.success),
        message=str(sol.message),
        fixed=fixed,
        free=free,
    )


def _measured_response(response, harmonics: list, n_freq: int, missing: str):
    """The measured ``g_nn`` as complex ``(n_h, n_freq)`` and the mask of its measured points (``missing`` rule)."""
    g = np.asarray(response)
    if g.shape != (len(harmonics), n_freq):
        raise ValueError(f"response: expected shape (n_harmonics, n_freq) = {(len(harmonics), n_freq)}, got {g.shape}")
    g = g.astype(complex)
    if missing not in ("raise", "omit"):
        raise ValueError(f"missing: expected 'raise' or 'omit', got {missing!r}")
    measured = np.isfinite(g)
    if missing == "raise" and not measured.all():
        raise ValueError("response: expected finite values, got NaN/inf (missing='omit' treats them as unmeasured)")
    empty = [n for n, row in zip(harmonics, measured) if not row.any()]
    if empty:
        raise ValueError(f"response: harmonic(s) {empty} have no measured point")
    return g, measured


def _check_parameter_names(xi0: dict, free) -> tuple:
    """``xi0`` names every parameter of Eq. E.1 and ``free`` only those; returns ``free`` as a tuple."""
    absent = [k for k in PARAMETERS if k not in xi0]
    if absent:
        raise ValueError(f"xi0: expected values for all of {PARAMETERS}, missing {absent}")
    free = tuple(free)
    bad = [k for k in free if k not in PARAMETERS]
    if bad:
        raise ValueError(f"free: expected names from {PARAMETERS}, got {bad}")
    return free


def _residual_weights(std, measured: np.ndarray, shape: tuple, missing: str):
    """The data's STD (None if not given) and the weights ``sqrt(2)/std`` of Eq. E.2 at the measured points."""
    if std is not None and missing == "omit":
        std = np.where(measured, np.broadcast_to(np.asarray(std, float), shape), 1.0)
    sd = V.positive_like(std, shape, "std")
    W = np.sqrt(2.0) / sd if sd is not None else np.ones(shape)
    return sd, W[measured]


def _confidence_intervals(J: np.ndarray, x: np.ndarray, chi2: float, dof: int, scale_by_chi2: bool, confidence: float):
    """Standard errors from ``(J^T J)^-1`` (scaled by chi^2/dof without a given STD), intervals ``x -/+ z std``
    at the normal quantile of ``confidence``, and the correlation matrix."""
    cov = np.linalg.pinv(J.T @ J)
    if scale_by_chi2:
        cov = cov * chi2 / max(dof, 1)
    std_x = np.sqrt(np.abs(np.diag(cov)))
    zq = float(scipy.special.ndtri(0.5 + confidence / 2))  # the normal quantile (scipy.stats.norm.ppf)
    ci = np.stack([x - zq * std_x, x + zq * std_x], axis=1)
    corr = cov / np.outer(std_x, std_x)
    return std_x, ci, corr
