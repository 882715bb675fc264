"""Options of the rational fitter :func:`analysis.sysid.fit.fit_frd`, grouped once."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from analysis.sysid import _validate as V
from analysis.sysid.bases import BASES

__all__ = ["FitSettings", "BASES", "CRITERIA", "STARTS", "NLS_METHODS"]

CRITERIA = ("linear", "log")
STARTS = ("poles", "levy")
NLS_METHODS = ("lm", "trf", "dogbox")


@dataclass(frozen=True)
class FitSettings:
    """How :func:`~analysis.sysid.fit.fit_frd` fits (everything but the data, the order and the data's
    weights / known dynamics).

    Attributes
    ----------
    proper : bool
        Numerator degree equal to the order (feedthrough ``D``) if True, ``order - 1`` if False.
    basis : {"orthonormal", "chebyshev", "monomial"}
        Polynomial basis of the SK iteration (:mod:`analysis.sysid.bases`).
    criterion : {"linear", "log"}
        True criterion refined by NLS: Eq. D.1/D.5 (linear) or the log criterion Eq. D.6.
    real : bool
        Fit an ordinary real (conjugate-symmetric) system; frequencies must be non-negative and are mirrored.
    refine : bool
        Run the nonlinear least-squares refinement (:mod:`analysis.sysid.refine`).
    enforce_stability : bool
        Reflect right-half-plane poles ``p -> -conj(p)`` and refit the residues.
    max_iter : int
        SK iteration limit (the Levy / first step not counted).
    sk_tol : float
        Relative pole-change tolerance of the SK iteration.
    start : {"poles", "levy"}
        First SK denominator: ``prod (s - q_j)`` over log-spaced starting poles, or ``a_0 = 1`` (Eq. D.2).
    nls_method : {"lm", "trf", "dogbox"}
        Refinement by :func:`analysis.sysid.refine.levenberg_marquardt` or ``scipy.optimize.least_squares``.
    pole_std : bool
        Compute the one-sigma pole uncertainties (``FitResult.pole_std``) from the Jacobian at the optimum. False
        (``pole_std`` None) skips the eigen-decomposition of the (n_par, n_par) matrix ``J^T J``: order-selection
        candidates (:func:`analysis.sysid.select.select_order`), whose uncertainties are never reported, do.

    Raises
    ------
    ValueError
        A choice outside its set (the message names the option and the expected values).
    """

    proper: bool = True
    basis: str = "orthonormal"
    criterion: str = "linear"
    real: bool = False
    refine: bool = True
    enforce_stability: bool = False
    max_iter: int = 40
    sk_tol: float = 1e-8
    start: str = "poles"
    nls_method: str = "lm"
    pole_std: bool = True

    def __post_init__(self):
        V.choice(self.basis, "basis", BASES)
        V.choice(self.criterion, "criterion", CRITERIA)
        V.choice(self.start, "start", STARTS)
        V.choice(self.nls_method, "nls_method", NLS_METHODS)

    @classmethod
    def from_options(cls, settings: "FitSettings | None" = None, **options) -> "FitSettings":
        """``settings`` (default: the defaults) with the keyword ``options`` replacing its fields.

        Parameters
        ----------
        settings : FitSettings or None
            The settings to start from; None for ``FitSettings()``.
        **options
            Field values replacing those of ``settings`` (``proper``, ``basis``, ``criterion``, ``real``, ...).

        Returns
        -------
        FitSettings
            ``settings`` itself without options, else a new instance (the choices validated again).

        Raises
        ------
        TypeError
            An option that is not a field of :class:`FitSettings`.
        """
        base = cls() if settings is None else settings
        if not options:
            return base
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(options) - names)
        if unknown:
            raise TypeError(
                f"fit_frd: unknown option(s) {', '.join(unknown)}; expected data arguments (weights, std, "
                f"known_dynamics, weighting, initial_poles, settings) or one of {', '.join(sorted(names))}"
            )
        return replace(base, **options)
