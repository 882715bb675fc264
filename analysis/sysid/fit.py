"""Fitting common-denominator rational models to frequency-response data (thesis App. D): the façade.

:func:`fit_frd` runs the steps below in order; each step lives in its own module:
:mod:`~analysis.sysid.problem` (data, Eq. D.5, scaling), :mod:`~analysis.sysid.bases` (polynomial bases),
:mod:`~analysis.sysid.sk` (Levy start and SK iteration, Eqs. D.2-D.4, D.9), :mod:`~analysis.sysid.residues`
(residues for fixed poles), :mod:`~analysis.sysid.refine` (NLS refinement, Eqs. D.1/D.5/D.6),
:mod:`~analysis.sysid.kernels` (the LAPACK kernels); the options are one :class:`FitSettings`.

The fit proceeds as the thesis describes (App. D.1-D.3):

1. **Levy's linearised start** (Eq. D.2): minimise ``sum |w (b - a g)|^2`` with ``a_0 = 1``.
2. **Sanathanan-Koerner iteration** (Eqs. D.3-D.4): re-weight by ``1/|a_{k-1}(s)|`` and solve again.
   Frequencies are scaled to ``|omega| <= 1`` and the polynomials are expressed in a basis chosen by
   ``basis``: ``"orthonormal"`` (default) builds, at every iteration, the polynomials that are orthonormal
   for the *current* SK weights (weighted Arnoldi / Stieltjes process on the data points - the vector
   orthogonal polynomials that re-orthonormalise the Chebyshev basis of App. D.2 against the changing
   weights), ``"chebyshev"`` uses fixed Chebyshev polynomials ``T_j(omega/omega_max)`` and ``"monomial"``
   the standard powers of Fig. D.1 (both kept for comparison; their condition numbers are reported).
   The numerator blocks are eliminated by orthogonal projection and the common denominator (Eq. D.9)
   is the smallest right singular vector of the stacked MIMO system, so no normalisation of ``a`` is
   imposed. Poles are the eigenvalues of the comrade (confederate) matrix of the basis, never the roots of
   an expanded polynomial. For real systems (orthonormal basis) the same iteration runs in real arithmetic
   on the non-negative half of the data (:func:`arnoldi_real`: real recurrence, exactly conjugate poles).
   When the refinement follows, SK hands over as soon as it has settled (relative cost and pole changes
   below 1 %, or cost change below 1e-4) or its residual is already within ~1e-10 relative RMS of the data.
3. The residues for the current poles follow from linear least squares in the partial-fraction basis.
4. **Nonlinear least-squares refinement** of the true criterion (Eq. D.1/D.5, or the log criterion of
   Eq. D.6) over poles, residues and feedthrough, started from the best SK iterate
   (:func:`levenberg_marquardt`, analytic Jacobian; its factorisation and damped steps exploit the per-channel
   block structure of the residues), because SK does not converge to the least-squares optimum (Whitfield 1987).
5. Optional stability enforcement (poles reflected into the left half plane, residues refitted); every
   change is reported.

Complex-harmonic transfer functions (thesis Eq. 3.75/C.4) have no conjugate symmetry; by default the
fitter uses complex coefficients and accepts negative frequencies. ``real=True`` fits an ordinary real
system (conjugate-symmetric poles and residues, data mirrored to negative frequencies if only
non-negative ones are given).

Noise convention: ``std`` is the standard deviation of the complex estimate, ``E|g_meas - g|^2 = std^2``
(each quadrature then has ``std/sqrt(2)``), so ``chi2 = sum 2 |g_hat - g|^2 / std^2`` has
``2 * n_points - n_parameters`` degrees of freedom.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from analysis.sysid import _validate as V
from analysis.sysid.bases import arnoldi, arnoldi_real, comrade_roots  # noqa: F401  (public re-exports)
from analysis.sysid.model import RationalModel
from analysis.sysid.problem import FitProblem, apply_known_dynamics, build_problem
from analysis.sysid.refine import (
    PoleResidueParameters,
    jacobian,
    levenberg_marquardt,
    residual_and_jacobian,
    residual_terms,
    symmetrize,
)
from analysis.sysid.residues import conjugate_pairs_exact, model_values, residues_complex, residues_real
from analysis.sysid.settings import BASES, CRITERIA, FitSettings  # noqa: F401  (public re-exports)
from analysis.sysid.sk import SKResult, first_poles, sk_iterate

__all__ = ["FitResult", "FitSettings", "FitWarning", "fit_frd", "prepare_data", "n_parameters", "BASES", "CRITERIA"]


class FitWarning(UserWarning):
    """A fit step did not do what was asked (non-convergence, ill-conditioning, poor residual)."""


@dataclass
class FitResult:
    """Outcome of :func:`fit_frd`.

    Attributes
    ----------
    model : RationalModel
        Identified model (poles in rotor frequencies).
    order : int
        Number of poles.
    cost : float
        Final value of the criterion, ``sum |r|^2`` with the residual ``r`` of the chosen criterion and
        weights (for ``std`` given: ``r = sqrt(2) e / std``, so ``cost`` is chi^2).
    chi2, dof, chi2_per_dof : float or None
        chi^2 of the linear criterion against ``std`` and its degrees of freedom (``None`` without ``std``).
    rms_relative : float
        ``sqrt(sum |e|^2 / sum |g|^2)`` of the unweighted error ``e = g_hat - g``.
    sk_iterations : int
        SK iterations performed (the Levy step not counted).
    sk_converged : bool
    sk_history : list of dict
        Per iteration: ``cost`` (true criterion with the SK poles), ``pole_change``, ``condition``
        (condition number of the stacked denominator matrix).
    refined : bool
        Whether the nonlinear refinement improved the SK result and was kept.
    nls_message : str
    pole_std : ndarray, shape (n,), complex or None
        One-sigma uncertainty of each pole (real and imaginary parts separately), from the Jacobian.
    stability_changes : list of (complex, complex)
        ``(old_pole, new_pole)`` for every pole moved by stability enforcement.
    messages : list of str
        Every warning issued during the fit, in order.
    """

    model: RationalModel
    order: int
    cost: float
    chi2: float | None
    dof: int
    chi2_per_dof: float | None
    rms_relative: float
    sk_iterations: int
    sk_converged: bool
    sk_history: list = field(default_factory=list)
    refined: bool = False
    nls_message: str = ""
    pole_std: np.ndarray | None = None
    stability_changes: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    basis: str = "orthonormal"
    criterion: str = "linear"

    def summary(self) -> dict:
        """JSON-friendly summary: poles, residues, zeros per channel and fit diagnostics.

        Returns
        -------
        dict
            ``order``; ``poles``, ``pole_std``, ``residues``, ``feedthrough`` (complex numbers as ``[re, im]``,
            rotor frequencies); ``zeros`` per channel ``"output,input"``; the diagnostics ``cost``, ``chi2``,
            ``dof``, ``chi2_per_dof``, ``rms_relative``, ``sk_iterations``, ``sk_converged``, ``refined``,
            ``nls_message``, ``basis``, ``criterion``, ``stability_changes`` (pairs ``[old, new]``) and
            ``messages``.
        """
        m = self.model
        n_out, n_in = m.shape
        zeros = {f"{o},{i}": _c(m.zeros(o, i)) for o in range(n_out) for i in range(n_in)}
        return {
            "order": self.order,
            "poles": _c(m.poles),
            "pole_std": None if self.pole_std is None else _c(self.pole_std),
            "residues": _c(m.residues),
            "feedthrough": _c(m.feedthrough),
            "zeros": zeros,
            "cost": self.cost,
            "chi2": self.chi2,
            "dof": self.dof,
            "chi2_per_dof": self.chi2_per_dof,
            "rms_relative": self.rms_relative,
            "sk_iterations": self.sk_iterations,
            "sk_converged": self.sk_converged,
            "refined": self.refined,
            "nls_message": self.nls_message,
            "basis": self.basis,
            "criterion": self.criterion,
            "stability_changes": [[_c(a), _c(b)] for a, b in self.stability_changes],
            "messages": list(self.messages),
        }


def _c(a):
    a = np.asarray(a)
    return np.stack([a.real, a.imag], axis=-1).tolist()


def prepare_data(frequency, response, *, weights=None, std=None, real=False):
    """Validate frequency-response data; return ``(omega, g, W, siso, has_std)``.

    ``W`` is the per-point residual weight of shape (n_out, n_in, n_freq): ``sqrt(2)/std`` when ``std`` is
    given (so that the weighted linear residual is chi^2-normalised), else ``weights`` (default 1).

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies ``omega``, rotor frequencies, strictly increasing (non-negative if ``real``).
    response : array_like, shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq), complex
        Measured ``g(i omega)``.
    weights : array_like, optional, broadcastable to the response
        Positive per-point residual weights; exclusive with ``std``.
    std : array_like, optional, broadcastable to the response
        Standard deviation of the complex estimate (units of the response).
    real : bool
        The data are of a real system (only non-negative frequencies allowed; the negative half is mirrored).

    Returns
    -------
    omega : ndarray, shape (n_freq,)
        The frequencies, rotor frequencies.
    g : ndarray, shape (n_out, n_in, n_freq), complex
        The response.
    W : ndarray, shape (n_out, n_in, n_freq)
        Residual weights.
    siso : bool
        ``response`` was 1-D.
    has_std : bool
        ``std`` was given (chi^2 diagnostics apply).

    Raises
    ------
    ValueError
        Invalid data (see :mod:`analysis.sysid._validate`), both ``weights`` and ``std``, or negative
        frequencies with ``real``.
    """
    w = V.frequency_vector(frequency, "frequency")
    g, siso = V.response_array(response, w.size, "response")
    wt = V.positive_like(weights, g.shape, "weights")
    sd = V.positive_like(std, g.shape, "std")
    if wt is not None and sd is not None:
        raise ValueError("weights/std: expected at most one of them, got both")
    W = np.sqrt(2.0) / sd if sd is not None else (wt if wt is not None else np.ones(g.shape))
    if real and np.any(w < 0):
        raise ValueError(
            "frequency: expected non-negative frequencies with real=True (the negative half is mirrored), got negative values"
        )
    return w, g, W, siso, sd is not None


def n_parameters(order: int, n_out: int, n_in: int, *, proper: bool = True, real: bool = False) -> int:
    """Real parameters of a pole-residue model: poles, residues and (if ``proper``) feedthrough.

    Parameters
    ----------
    order : int
        Number of poles.
    n_out, n_in : int
        Outputs and inputs (``m = n_out * n_in`` channels of residues and feedthrough).
    proper : bool
        With a feedthrough term.
    real : bool
        Real (conjugate-symmetric) model: a conjugate pair of poles and its residues carry the real and
        imaginary parts of one of them, so ``k`` real parameters instead of ``2 k`` for complex coefficients.

    Returns
    -------
    int
        ``k = order (1 + m) + m`` (without the last ``m`` if not ``proper``); ``2 k`` unless ``real``.
    """
    m = n_out * n_in
    k = order * (1 + m) + (m if proper else 0)
    return k if real else 2 * k


def fit_frd(
    frequency,
    response,
    order: int,
    *,
    weights=None,
    std=None,
    known_dynamics: Callable | None = None,
    weighting: Callable | None = None,
    initial_poles=None,
    settings: FitSettings | None = None,
    **options,
) -> FitResult:
    """Fit ``G(s) = g_k(s) B(s)/a(s)`` (common denominator, Eq. D.9) to frequency-response data.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies ``omega`` in rotor frequencies, strictly increasing; may be negative (complex-harmonic
        transfer functions, Eq. 3.75). ``s = i*omega``.
    response : array_like, shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq), complex
        Measured ``g(i omega)``, indexed ``[output, input, frequency]``.
    order : int
        Number of poles (degree of ``a``).
    weights : array_like, optional, broadcastable to response
        Per-point weights multiplying the residual (e.g. ``1/std``). Exclusive with ``std``.
    std : array_like, optional, broadcastable to response
        Standard deviation of the complex estimate (``E|g_meas - g|^2 = std^2``); weights become
        ``sqrt(2)/std`` and chi^2 diagnostics are reported.
    known_dynamics : callable, optional
        ``g_k(s)`` of Eq. D.5 (sensors, actuators, delays, fixed poles/zeros), called with the complex
        array ``s`` and returning (n_freq,) or the response shape. The rational part is fitted to
        ``g/g_k`` with weights ``|g_k| w`` - identical to Eq. D.5.
    weighting : callable, optional
        Positive frequency weighting ``w(s)`` of Eq. D.5, multiplying the *squared* residual.
    initial_poles : array_like, optional
        Start SK from these poles (overrides ``settings.start``).
    settings : FitSettings, optional
        The fitter's options (default :class:`FitSettings()`).
    **options
        Fields of :class:`FitSettings` replacing those of ``settings``: ``proper``, ``basis``
        (``"orthonormal"``, ``"chebyshev"``, ``"monomial"``), ``criterion`` (``"linear"``, ``"log"``), ``real``,
        ``refine``, ``enforce_stability``, ``max_iter``, ``sk_tol``, ``start`` (``"poles"``, ``"levy"``),
        ``nls_method`` (``"lm"``, ``"trf"``, ``"dogbox"``), ``pole_std``. Notes on them:

        * ``criterion="log"``: the residual is ``log(g_hat/g)``, whose imaginary part is the phase
          difference taken on the principal branch of the *ratio*: it equals the unwrapped phase difference
          wherever the model is within pi of the data, so no separate phase unwrapping of ``g`` is needed
          (points beyond pi/2 are reported). With ``std`` the log weights are ``sqrt(2)|g|/std``.
        * ``enforce_stability``: the changes are listed in ``stability_changes`` and a :class:`FitWarning`
          says what was changed.
        * ``max_iter``, ``sk_tol``: with ``refine`` SK also stops (converged) once it has settled enough for
          the refinement: relative changes of the true cost and of the poles below 1 % (or of the cost below
          1e-4), or a cost within ~1e-10 relative RMS of the data.
        * ``start="levy"``: ``a_0 = 1``, i.e. Levy's linearised problem (Eq. D.2), as in the thesis.
          ``"poles"`` (default): ``a_0 = prod (s - q_j)`` with lightly damped starting poles ``q_j`` log-spaced
          over the measured band - the same iteration (Eq. D.4) from a better first weight; on wide-band data
          it needs 2-3 instead of 5-6 iterations.
        * ``nls_method="lm"``: :func:`analysis.sysid.refine.levenberg_marquardt` (LAPACK least squares per
          step, several times faster than MINPACK on these dense Jacobians); ``"trf"``/``"dogbox"``:
          ``scipy.optimize.least_squares`` with that method.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Bad shapes, non-increasing or duplicate frequencies, NaN/inf, non-positive weights, a choice outside
        its set, or an ``order`` whose parameter count the data cannot support.
    TypeError
        An option that is not a field of :class:`FitSettings`.

    Warns
    -----
    FitWarning
        SK did not converge, the refinement failed, the residual is inconsistent with ``std``, or
        stability enforcement moved poles.
    """
    cfg = FitSettings.from_options(settings, **options)
    order = V.positive_int(order, "order")
    w, g, W, _siso, has_std = prepare_data(frequency, response, weights=weights, std=std, real=cfg.real)
    n_par, n_data = _check_order(order, g.shape, cfg)
    s = 1j * w
    g_fit, W_fit = apply_known_dynamics(s, g, W, known_dynamics, weighting)  # Eq. D.5
    problem = build_problem(w, g_fit, W_fit, real=cfg.real, criterion=cfg.criterion, proper=cfg.proper, basis=cfg.basis)
    sk = sk_iterate(problem, order, cfg, first_poles(problem, order, cfg, initial_poles))  # Eqs. D.2-D.4
    messages = _sk_messages(sk, order, cfg)
    par, theta0 = _refinement_start(problem, sk, cfg)
    ref = _refine(problem, par, theta0, cfg)  # Eq. D.1/D.5 or D.6
    messages += ref.messages
    poles, R, D = par.unpack(ref.theta)
    if cfg.criterion == "log":
        messages += _log_phase_messages(problem, poles, R, D)
    poles, R, D, cost, changes, J, msgs = _enforce_stability(problem, poles, R, D, ref.cost, ref.J, cfg)
    messages += msgs
    model = _unscaled_model(problem, poles, R, D, g.shape, known_dynamics)
    diag = _diagnostics(model, w, g, W if has_std else None, s, weighting, n_data - n_par, order)
    messages += diag.pop("messages")
    pole_std = _pole_std(J, par, cost, n_data - n_par, has_std, order, problem.scale) if cfg.pole_std else None
    for msg in messages:
        warnings.warn(msg, FitWarning, stacklevel=2)
    return FitResult(
        model=model,
        order=order,
        cost=float(cost),
        dof=int(n_data - n_par),
        **diag,
        sk_iterations=max(sk.iterations, 0),
        sk_converged=sk.converged,
        sk_history=sk.history,
        refined=ref.refined,
        nls_message=ref.message,
        pole_std=pole_std,
        stability_changes=changes,
        messages=messages,
        basis=cfg.basis,
        criterion=cfg.criterion,
    )


# ---------------------------------------------------------------------- the steps of fit_frd
def _check_order(order: int, shape: tuple, cfg: FitSettings) -> tuple[int, int]:
    """``(n_parameters, n_real_data)``; ValueError if the data cannot support ``order``."""
    n_out, n_in, N = shape
    n_par = n_parameters(order, n_out, n_in, proper=cfg.proper, real=cfg.real)
    n_data = 2 * N * n_out * n_in
    if n_par >= n_data or order + 1 > (2 * N if cfg.real else N):
        raise ValueError(
            f"order: expected a model the data can support (fewer real parameters than the {n_data} real "
            f"data values, and order < n_freq = {N}), got order {order} with {n_par} parameters"
        )
    return n_par, n_data


def _sk_messages(sk: SKResult, order: int, cfg: FitSettings) -> list[str]:
    """ValueError if SK found no pole set; warnings on non-convergence and ill-conditioning."""
    if sk.poles is None:
        raise ValueError(f"order: SK iteration produced no finite set of {order} poles; try a lower order")
    out = []
    if not sk.converged:
        last = sk.history[-1]["pole_change"] if sk.history else np.nan
        out.append(
            f"SK iteration did not converge in {cfg.max_iter} iterations (last relative pole change "
            f"{last:.2e}); continuing from the iterate with the lowest true cost"
        )
    worst = max((h["condition"] for h in sk.history), default=0.0)
    if worst > 1e13 and cfg.basis != "orthonormal":
        out.append(f"SK matrix ill-conditioned with the {cfg.basis} basis (condition {worst:.1e})")
    return out


def _refinement_start(problem: FitProblem, sk: SKResult, cfg: FitSettings):
    """Parametrisation and starting ``theta`` of the refinement from the best SK iterate.

    Real systems: poles made exactly conjugate-symmetric and the residues solved in real arithmetic on
    the half data (those of the SK iterate itself when the poles did not move).
    """
    poles = sk.poles
    par = PoleResidueParameters(poles, problem.m, cfg.proper, cfg.real)
    pairs, unchanged = None, False
    if cfg.real:
        sym = symmetrize(poles, par.groups)
        unchanged = problem.half_sk and np.array_equal(sym, poles)
        poles = sym
        pairs = conjugate_pairs_exact(poles)
    if unchanged:
        R, D = sk.R, sk.D
    elif pairs is not None:
        R, D = residues_real(problem.zn, problem.Gn, problem.Wh, poles, cfg.proper, pairs)
    else:
        R, D = residues_complex(problem.z, problem.Gc, problem.Wc, poles, cfg.proper)
    if not cfg.proper:
        D = np.zeros(problem.m, complex)
    return par, par.theta_from(poles, R, D)


@dataclass
class _Refinement:
    theta: np.ndarray
    cost: float
    refined: bool
    message: str
    J: np.ndarray | None
    messages: list


def _refine(problem: FitProblem, par: PoleResidueParameters, theta0: np.ndarray, cfg: FitSettings) -> _Refinement:
    """NLS refinement of the true criterion from ``theta0`` (kept only if it lowers the cost), and the
    Jacobian at the result (for the pole uncertainties)."""
    zn, Gn, Wn, crit = problem.zn, problem.Gn, problem.Wn, problem.criterion
    r0, terms0 = residual_terms(zn, Gn, Wn, par, theta0, crit)
    cost0 = float(r0 @ r0)
    out = _Refinement(theta0, cost0, False, "not run", None, [])
    roundoff = problem.roundoff
    last_jac = [None, None]  # (theta, J) of the last Jacobian evaluation, reused if LM ends there
    # (theta, terms) of the last residual evaluation: LM asks for the Jacobian where its last trial was accepted
    last_res = [np.array(theta0, copy=True), r0, terms0]
    if cfg.refine and cost0 <= 1e-4 * roundoff:
        out.message = "skipped: the SK residual is already at round-off (relative RMS < 1e-15)"
    elif cfg.refine:

        def fj(t, want_jac=True):
            if want_jac and np.array_equal(last_res[0], t):  # the same numbers as evaluating anew
                r, terms = last_res[1], last_res[2]
            else:
                r, terms = residual_terms(zn, Gn, Wn, par, t, crit)
                last_res[:] = [np.array(t, copy=True), r, terms]
            if not want_jac:
                return r, None
            J = jacobian(par, terms, crit)
            last_jac[:] = [np.array(t, copy=True), J]
            return r, J

        try:
            if cfg.nls_method == "lm":
                x1, c1, ok, out.message = levenberg_marquardt(
                    fj, theta0, cost_floor=1e-4 * roundoff, blocks=par.channel_blocks(zn.size), admissible=par.bounded
                )
            else:
                import scipy.optimize  # only for these methods: a 1.5 s import the LM path does not need

                sol = scipy.optimize.least_squares(
                    lambda t: fj(t, False)[0],
                    theta0,
                    jac=lambda t: fj(t)[1],
                    method=cfg.nls_method,
                    x_scale="jac",
                    xtol=1e-15,
                    ftol=1e-15,
                    gtol=1e-15,
                    max_nfev=100 * (par.nt + 1),
                )
                x1, c1, ok, out.message = sol.x, float(sol.fun @ sol.fun), sol.status > 0, str(sol.message)
            if not ok:
                out.messages.append(f"nonlinear refinement failed: {out.message}")
            if np.isfinite(c1) and c1 <= cost0:
                out.theta, out.cost, out.refined = x1, c1, True
            else:
                out.messages.append(
                    f"nonlinear refinement did not lower the cost ({c1:.3e} vs SK {cost0:.3e}); SK result kept"
                )
        except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - defensive
            out.messages.append(f"nonlinear refinement failed: {exc}")
    if not cfg.pole_std:
        out.J = None  # only the pole uncertainties use it
    elif cfg.refine and last_jac[0] is not None and np.array_equal(last_jac[0], out.theta):
        out.J = last_jac[1]
    elif np.array_equal(last_res[0], out.theta):
        out.J = jacobian(par, last_res[2], crit)
    else:
        out.J = residual_and_jacobian(zn, Gn, Wn, par, out.theta, crit)[1]
    return out


def _log_phase_messages(problem: FitProblem, poles, R, D) -> list[str]:
    """Log criterion: a warning if the model's phase is beyond pi/2 of the data anywhere (wrapped branch)."""
    Hm = model_values(problem.z, poles, R, D)
    dphi = np.abs(np.angle(Hm / problem.Gc))
    if np.any(dphi > np.pi / 2):
        return [
            f"log criterion: model phase differs from the data by more than pi/2 at {int(np.sum(dphi > np.pi / 2))} "
            "points; the phase difference there is ambiguous (wrapped)"
        ]
    return []


def _enforce_stability(problem: FitProblem, poles, R, D, cost, J, cfg: FitSettings):
    """Reflect right-half-plane poles ``p -> -conj(p)`` and refit the residues (if asked and needed).

    Returns ``(poles, R, D, cost, changes, J, messages)``; ``changes`` are ``(old, new)`` poles in rotor
    frequencies, ``J`` is None once the poles were moved (no uncertainty for the reflected model).
    """
    if not (cfg.enforce_stability and np.any(poles.real > 0)):
        return poles, R, D, cost, [], J, []
    scale, m = problem.scale, problem.m
    bad = poles.real > 0
    new = poles.copy()
    new[bad] = -np.conj(poles[bad])
    changes = [(complex(a * scale), complex(b * scale)) for a, b in zip(poles[bad], new[bad])]
    R, D = residues_complex(problem.z, problem.Gc, problem.Wc, new, cfg.proper)
    if not cfg.proper:
        D = np.zeros(m, complex)
    if cfg.real:
        parr = PoleResidueParameters(new, m, cfg.proper, True)
        R = parr.unpack(parr.theta_from(new, R, D))[1]
    cost_new = problem.cost(new, R, D)
    msg = (
        f"stability enforcement reflected {len(changes)} right-half-plane pole(s) "
        + ", ".join(f"{a:.6g} -> {b:.6g}" for a, b in changes)
        + f"; residues refitted, cost rose from {cost:.4e} to {cost_new:.4e}"
    )
    return new, R, D, cost_new, changes, None, [msg]


def _unscaled_model(problem: FitProblem, poles, R, D, shape: tuple, known_dynamics) -> RationalModel:
    """Back to unscaled ``s``: ``G(s) = D + sum R/(s/scale - p) = D + sum (scale R)/(s - scale p)``."""
    n_out, n_in, _ = shape
    scale = problem.scale
    return RationalModel(
        poles * scale,
        (R * scale).reshape(poles.size, n_out, n_in),
        D.reshape(n_out, n_in),
        known_dynamics=known_dynamics,
    )


def _diagnostics(model: RationalModel, w, g, W_std, s, weighting, dof: int, order: int) -> dict:
    """``rms_relative`` and, with ``std`` (``W_std = sqrt(2)/std``), chi^2 on the original (unmirrored) data."""
    e = model.frequency_response(w) - g
    rms_rel = float(np.sqrt(np.sum(np.abs(e) ** 2) / max(np.sum(np.abs(g) ** 2), 1e-300)))
    out = {"rms_relative": rms_rel, "chi2": None, "chi2_per_dof": None, "messages": []}
    if W_std is not None:
        Wlin = W_std
        if weighting is not None:
            Wlin = Wlin * np.sqrt(np.broadcast_to(np.asarray(weighting(s), float), g.shape))
        chi2 = float(np.sum(np.abs(Wlin * e) ** 2))
        chi2_nu = chi2 / dof
        out.update(chi2=chi2, chi2_per_dof=chi2_nu)
        if chi2_nu > 1 + 5 * np.sqrt(2.0 / dof):
            out["messages"].append(
                f"weighted residual inconsistent with the data's std: chi2/dof = {chi2_nu:.3g} "
                f"(dof {dof}); the order {order} may be too low or the std too small"
            )
    return out


def _pole_std(J, par: PoleResidueParameters, cost: float, dof: int, has_std: bool, order: int, scale: float):
    """One-sigma pole uncertainties (real and imaginary parts), rotor frequencies, from the Jacobian.

    Covariance ``(J^T J)^+`` (pseudo-inverse, relative cutoff 1e-13 on the eigenvalues), scaled by the
    residual variance when no ``std`` was given; only the diagonal of ``M cov M^T`` is formed:
    ``sum_k (M U)_ik^2 / lambda_k``.
    """
    if J is None:
        return None
    try:
        lam, U = np.linalg.eigh(J.T @ J)
    except np.linalg.LinAlgError:  # pragma: no cover
        return None
    alam = np.abs(lam)
    keep = alam > 1e-13 * alam.max()
    inv = np.zeros_like(lam)
    inv[keep] = 1.0 / lam[keep]
    MU = par.M @ U if par.M is not None else U
    var = (MU * MU) @ inv
    if not has_std:
        var = var * (2 * cost / max(dof, 1))
    v_std = np.sqrt(np.abs(var))
    return (v_std[:order] + 1j * v_std[order : 2 * order]) * scale
