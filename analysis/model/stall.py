"""Stall point: the mean flow at which the least-stable non-trivial mode crosses the imaginary axis."""

from __future__ import annotations

from dataclasses import dataclass

from scipy.optimize import brentq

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
        return linearize(self.steady(mean_flow), self.n_perturbation, keep_tau_perturbation=self.keep_tau_perturbation)


def growth_rate(lin: LinearModel, max_harmonic: int = 3) -> float:
    """Growth rate of the least-stable non-trivial mode (see :meth:`LinearModel.least_stable`)."""
    return lin.least_stable(max_harmonic).growth_rate


# shape: twelve parameters - the compressor and distortion, then the keyword-only numerics of one search (the
# fields of ModelSettings plus the flow range, step and tolerance); ModelSettings.stall_point passes them from the config.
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
    # refine from the stable side for warm starts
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
