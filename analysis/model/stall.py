"""Stall point: the mean flow at which the least-stable non-trivial mode crosses the imaginary axis."""

from __future__ import annotations

from dataclasses import dataclass

from analysis.model import memo
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel, Mode, linearize
from analysis.model.steady import SteadyState, SteadyStateError, solve_steady_state

__all__ = ["StallPoint", "OperatingPointSolver", "stall_point", "growth_rate"]


@dataclass
class StallPoint:
    """Neutral-stability point of a compressor with a given distortion.

    Attributes
    ----------
    mean_flow : float, ``phi_stall``
    eigenvalue : complex, the neutral mode's eigenvalue (real part ~ 0)
    mode : Mode
    steady : SteadyState
    linear_model : LinearModel
    evaluations : int, operating points solved during the search
    """

    mean_flow: float
    eigenvalue: complex
    mode: Mode
    steady: SteadyState
    linear_model: LinearModel
    evaluations: int


class OperatingPointSolver:
    """Solve steady state + linearization along a sweep, warm-starting each point from the last."""

    def __init__(
        self,
        compressor: Compressor,
        distortion: Distortion,
        *,
        model: str = "xhg",
        n_steady: int = 32,
        n_perturbation: int = 16,
        dynamic_head_reference="operating",
        keep_tau_perturbation: bool = False,
        tol: float = 1e-11,
        steady_losses: str = "lagged",
    ):
        self.compressor, self.distortion, self.model = compressor, distortion, model
        self.n_steady, self.n_perturbation = int(n_steady), int(n_perturbation)
        self.dynamic_head_reference = dynamic_head_reference
        self.keep_tau_perturbation = keep_tau_perturbation
        self.tol = tol
        self.steady_losses = steady_losses
        self._last: SteadyState | None = None
        self.evaluations = 0

    def steady(self, mean_flow: float) -> SteadyState:
        """The steady state at ``mean_flow`` (:func:`solve_steady_state`), warm-started from the last one solved.

        Parameters
        ----------
        mean_flow : float
            Mean flow coefficient ``Phi``.

        Returns
        -------
        SteadyState
            Also kept as the warm start of the next call; :attr:`evaluations` counts the calls.

        Raises
        ------
        SteadyStateError
            If the steady equations do not converge at ``mean_flow``.
        """
        op = solve_steady_state(
            self.compressor,
            self.distortion,
            mean_flow,
            model=self.model,
            n_steady=self.n_steady,
            tol=self.tol,
            dynamic_head_reference=self.dynamic_head_reference,
            initial=self._last,
            steady_losses=self.steady_losses,
        )
        self._last = op
        self.evaluations += 1
        return op

    def linear(self, mean_flow: float) -> LinearModel:
        """The state space at ``mean_flow``: :meth:`steady`, then :func:`linearize` with ``n_perturbation`` harmonics.

        Parameters
        ----------
        mean_flow : float
            Mean flow coefficient ``Phi`` of the operating point.

        Returns
        -------
        LinearModel
            Perturbation state space about the warm-started steady state (Eqs. 3.41–3.51).
        """
        return linearize(self.steady(mean_flow), self.n_perturbation, keep_tau_perturbation=self.keep_tau_perturbation)


def growth_rate(lin: LinearModel, max_harmonic: int = 3) -> float:
    """Growth rate of the least-stable non-trivial mode (see :meth:`LinearModel.least_stable`).

    Parameters
    ----------
    lin : LinearModel
        The state space at an operating point.
    max_harmonic : int
        Modes whose dominant harmonic exceeds this are trivial (not counted).

    Returns
    -------
    float
        Real part of that mode's eigenvalue, in rotor frequencies ``omega_r``; > 0 = unstable.
    """
    return lin.least_stable(max_harmonic).growth_rate


# shape: twelve parameters - the compressor and distortion, then the keyword-only numerics of one search (the
# fields of ModelSettings plus the flow range, step and tolerance); ModelSettings.stall_point passes them from the config.
@memo.memoise("stall")  # inside a fat job, a search with the same arguments is made once
def stall_point(
    compressor: Compressor,
    distortion: Distortion,
    *,
    model: str = "xhg",
    n_steady: int = 32,
    n_perturbation: int = 16,
    flow_range: tuple[float, float] = (0.36, 0.60),
    step: float = 0.02,
    xtol: float = 1e-6,
    max_harmonic: int = 3,
    dynamic_head_reference="operating",
    keep_tau_perturbation: bool = False,
    steady_losses: str = "lagged",
) -> StallPoint:
    """Find the stall point: the highest mean flow at which a non-trivial mode is neutrally stable.

    Steps down from the top of ``flow_range`` in ``step`` until the least-stable mode (dominant
    harmonic ``<= max_harmonic``) has a positive growth rate, then refines with Brent's method.

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    model : {"xhg", "basic"}
        Extended (Table 3.1) or basic Hynes–Greitzer model.
    n_steady, n_perturbation : int
        Harmonics of the steady flow and of the perturbation states (§3.3.3).
    flow_range : (float, float)
        Mean flow coefficients ``(low, high)`` searched, ``0 < low < high``; the system must be stable at ``high``.
    step : float
        Decrement of the mean flow coefficient while bracketing.
    xtol : float
        Absolute tolerance of Brent's method on the stall flow coefficient.
    max_harmonic : int
        A mode counts for stability if its dominant harmonic is ``<= max_harmonic``.
    dynamic_head_reference : "operating" or float
        Flow coefficient converting dynamic heads to ``rho u_w^2`` units (Eq. 2.2).
    keep_tau_perturbation : bool
        Keep the perturbation of ``tau_r(phi)`` that Eq. 3.63 drops.
    steady_losses : {"lagged", "quasi-steady"}
        How the steady rotor loss is solved (:func:`solve_steady_state`).

    Returns
    -------
    StallPoint
        The stall flow ``phi_stall``, the neutral mode and its eigenvalue (real part ~ 0, imaginary part the
        travelling frequency in ``omega_r``), the steady state and state space there, the points solved.

    Raises
    ------
    ValueError
        If the system is unstable at the top of the range, or stable over the whole range, or the
        harmonic counts are inconsistent (``n_perturbation > n_steady`` or ``< max_harmonic``).
    """
    lo, hi = float(flow_range[0]), float(flow_range[1])
    if not (0 < lo < hi):
        raise ValueError(f"flow_range must satisfy 0 < low < high; got {flow_range}")
    if n_perturbation < max_harmonic:
        raise ValueError(
            f"n_perturbation = {n_perturbation} is too few harmonics to resolve modes up to harmonic {max_harmonic}"
        )
    solver = OperatingPointSolver(
        compressor,
        distortion,
        model=model,
        n_steady=n_steady,
        n_perturbation=n_perturbation,
        dynamic_head_reference=dynamic_head_reference,
        keep_tau_perturbation=keep_tau_perturbation,
        steady_losses=steady_losses,
    )

    def g(phi):
        return growth_rate(solver.linear(phi), max_harmonic)

    phi_prev, g_prev = hi, g(hi)
    if g_prev > 0:
        raise ValueError(f"the system is already unstable at the top of flow_range (phi = {hi}); raise flow_range[1]")
    bracket = None
    phi = hi
    while phi - step >= lo - 1e-12:
        phi = phi - step
        try:
            val = g(phi)
        except SteadyStateError as exc:
            raise ValueError(f"stall search stopped at phi = {phi:.4f} before instability was found: {exc}") from None
        if val > 0:
            bracket = (phi, phi_prev)
            break
        phi_prev, g_prev = phi, val
    if bracket is None:
        raise ValueError(f"no stall point in flow_range {flow_range}: the least-stable mode stays stable")
    # refine from the stable side for warm starts (scipy.optimize imported here: ~0.5 s that every job importing
    # analysis.model paid, most of them for the linear model alone)
    from scipy.optimize import brentq

    root = brentq(g, bracket[0], bracket[1], xtol=xtol)
    lin = solver.linear(root)
    mode = lin.least_stable(max_harmonic)
    return StallPoint(
        mean_flow=float(root),
        eigenvalue=mode.eigenvalue,
        mode=mode,
        steady=lin.steady,
        linear_model=lin,
        evaluations=solver.evaluations,
    )
