"""Closed-loop stall point: the highest mean flow at which the least-stable closed-loop mode is neutral.

The same search as the open-loop :func:`analysis.model.stall.stall_point` (step down from the top of the flow
range until the growth rate is positive, then Brent), on the growth rate of the exact sampled-data loop
(:func:`analysis.control.loop.discrete_loop`). With zero gain the closed loop is the open loop plus the stable
servo, filter and delay states, so the search returns the open-loop stall point (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from analysis.control.loop import ClosedLoop, LoopStructure, discrete_loop, rotate_plant
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel
from analysis.model.steady import SteadyStateError
from analysis.model.sweeps import ModelSettings

__all__ = ["ClosedLoopStall", "closed_loop_stall_point", "ClosedLoopSolver", "warm_bracket"]


@dataclass
class ClosedLoopStall:
    """Result of :func:`closed_loop_stall_point`.

    Attributes
    ----------
    mean_flow : float, ``phi_stall`` with control
    eigenvalue : complex, the neutral closed-loop eigenvalue (rotor frequencies)
    loop : ClosedLoop at ``mean_flow``
    linear_model : LinearModel at ``mean_flow``
    evaluations : int, closed loops evaluated
    """

    mean_flow: float
    eigenvalue: complex
    loop: ClosedLoop
    linear_model: LinearModel
    evaluations: int


class ClosedLoopSolver:
    """Closed-loop growth rate along the mean flow (warm-started steady solves, fixed loop structure).

    Parameters
    ----------
    settings : ModelSettings
    compressor, distortion : the plant
    structure : LoopStructure
    controller : Controller, DiscreteController, None, or a callable ``lin -> DiscreteController`` (a design
        that depends on the operating point)
    gain : float
    theta_o_deg : float, sensors and actuators turned by this angle (Eq. 5.7), default 0
    solver : OperatingPointSolver or None
        The warm-starting steady solver to continue (e.g. the one of the previous search of a sweep); None = a new
        one (the search then depends on nothing but its arguments)
    """

    def __init__(
        self,
        settings: ModelSettings,
        compressor: Compressor,
        distortion: Distortion,
        structure: LoopStructure,
        controller,
        *,
        gain: float = 1.0,
        theta_o_deg: float = 0.0,
        solver=None,
    ):
        self.solver = settings.solver(compressor, distortion) if solver is None else solver
        self.structure, self.controller, self.gain, self.theta_o = structure, controller, gain, float(theta_o_deg)
        self.evaluations = 0
        self._cache: dict[float, tuple] = {}

    def plant(self, phi: float) -> LinearModel:
        """The plant at mean flow ``phi`` (warm-started steady solve), rotated by theta_o if that is not 0.

        Parameters
        ----------
        phi : float
            Mean flow coefficient.

        Returns
        -------
        LinearModel
            The linearized plant; with sensors and actuators turned by ``theta_o_deg`` (:func:`rotate_plant`).
        """
        lin = self.solver.linear(phi)
        return rotate_plant(lin, self.theta_o) if self.theta_o % 360.0 else lin

    def loop(self, phi: float) -> tuple[ClosedLoop, LinearModel]:
        """Closed loop and plant at ``phi`` (cached: Brent's last point is not solved twice).

        Parameters
        ----------
        phi : float
            Mean flow coefficient (the cache's key).

        Returns
        -------
        (ClosedLoop, LinearModel)
            The exact sampled-data loop (:func:`discrete_loop`) and the plant it closes.
        """
        key = float(phi)
        if key not in self._cache:
            lin = self.plant(key)
            self.evaluations += 1
            ctrl = self.controller(lin) if callable(self.controller) else self.controller
            self._cache[key] = (discrete_loop(lin, self.structure, ctrl, gain=self.gain), lin)
        return self._cache[key]

    def growth_rate(self, phi: float) -> float:
        """Largest real part of the closed-loop eigenvalues (rotor frequencies; > 0 = unstable) at the mean flow
        coefficient ``phi`` (float): the function whose root the stall search finds.

        Parameters
        ----------
        phi : float
            See :meth:`loop`.

        Returns
        -------
        float
        """
        return self.loop(phi)[0].growth_rate


# shape: twelve parameters - the plant and loop (settings, compressor, distortion, structure, controller), then the
# keyword-only numerics of one search (gain, offset, flow range, step, tolerance) and a sweep's warm start (guess,
# solver); ControlSetup.stall passes them from the config.
def closed_loop_stall_point(
    settings: ModelSettings,
    compressor: Compressor,
    distortion: Distortion,
    structure: LoopStructure,
    controller,
    *,
    gain: float = 1.0,
    theta_o_deg: float = 0.0,
    flow_range: tuple[float, float] = (0.40, 0.52),
    step: float = 0.01,
    xtol: float = 1e-5,
    guess: float | None = None,
    solver=None,
) -> ClosedLoopStall:
    """Closed-loop stall point (same search as :func:`analysis.model.stall.stall_point`).

    With a ``guess`` (a sweep's prediction from its neighbouring points) the search first brackets the crossing
    near it (:func:`warm_bracket`, ``guess ± 10 xtol`` moved out up to 160 xtol) and finds the root in it (Brent,
    ``xtol``), continuing the steady solves of ``solver``; where that bracket does not hold (or a steady solve
    fails) it falls back to the search from the top of the flow range (a new solver: the same numbers as without
    a guess). Both return the crossing to ``xtol``; the warm start assumes the crossing it brackets is the highest
    (as the neighbouring point's was).

    Parameters
    ----------
    settings, compressor, distortion : the XHG (or basic) plant
    structure : LoopStructure (layout, servos, filters, sample period, delay)
    controller : Controller, DiscreteController or None
    gain : float, multiplies a constant-gain controller
    theta_o_deg : float, sensor/actuator offset (Eq. 5.7)
    flow_range : (low, high), searched downwards from ``high`` in ``step``
    step : float, first step of the downward search (flow coefficient); later steps follow the secant of the
        growth rate, at most ``2 step``
    xtol : float, Brent tolerance on the mean flow
    guess : float or None
        Predicted stall point (flow coefficient) for the warm start; None = the search from the top.
    solver : OperatingPointSolver or None
        The steady solver the warm start continues (None = a new one); the search from the top always uses a
        new one.

    Returns
    -------
    ClosedLoopStall
        The stall point (flow coefficient), its neutral eigenvalue (rotor frequencies), the loop and plant
        there, and the number of closed loops evaluated.

    Raises
    ------
    ValueError
        If the closed loop is unstable at the top of the range or stable over all of it.
    """
    lo, hi = float(flow_range[0]), float(flow_range[1])
    if not 0 < lo < hi:
        raise ValueError(f"flow_range must satisfy 0 < low < high; got {flow_range}")
    plant = dict(gain=gain, theta_o_deg=theta_o_deg)
    if guess is not None:
        cls = ClosedLoopSolver(settings, compressor, distortion, structure, controller, **plant, solver=solver)
        bracket = warm_bracket(cls, float(guess), 10 * xtol, (lo, hi))
        if bracket is not None:
            return _neutral_point(cls, bracket, xtol)
    cls = ClosedLoopSolver(settings, compressor, distortion, structure, controller, **plant)
    g_hi = cls.growth_rate(hi)
    name = getattr(controller, "name", "none")
    if g_hi > 0:
        raise ValueError(
            f"controller '{name}': the closed loop is unstable at the top of flow_range (phi = {hi}, "
            f"growth rate {g_hi:.4g}); raise flow_range[1]"
        )
    # step down, each step predicted by the secant through the last two growth rates (overshooting the
    # predicted crossing by `overshoot`, never more than 2 steps), until the growth rate is positive
    overshoot = max(20 * xtol, 1e-3)
    pts = [(hi, g_hi)]
    phi, bracket = hi, None
    while phi > lo + 1e-12:
        nxt = phi - step
        if len(pts) >= 2:
            (p0, g0), (p1, g1) = pts[-2], pts[-1]
            slope = (g1 - g0) / (p1 - p0)
            if slope < 0:
                nxt = min(max(p1 - g1 / slope - overshoot, p1 - 2 * step), p1 - overshoot)
        phi = max(nxt, lo)
        try:
            val = cls.growth_rate(phi)
        except SteadyStateError as exc:
            raise ValueError(f"controller '{name}': stall search stopped at phi = {phi:.4f}: {exc}") from None
        if val > 0:
            bracket = (phi, pts[-1][0])
            break
        pts.append((phi, val))
    if bracket is None:
        raise ValueError(
            f"controller '{name}': the closed loop is stable down to phi = {lo:.4f} (growth rate {pts[-1][1]:.4g}): "
            "no stall point in flow_range; lower flow_range[0]"
        )
    return _neutral_point(cls, bracket, xtol)


def warm_bracket(cls: ClosedLoopSolver, guess: float, width: float, flow_range: tuple[float, float]):
    """A bracket of the stall point near ``guess``: ``guess ± width``, moved up to ``guess + 4 width``, then
    ``guess + 16 width`` while the loop is unstable at its top (down likewise while stable at its bottom), clipped
    to ``flow_range``; None if that fails or a steady solve fails.

    Parameters
    ----------
    cls : ClosedLoopSolver
        The closed loop along the mean flow (its cache keeps the growth rates for Brent).
    guess : float
        Predicted stall point (flow coefficient).
    width : float
        Half-width of the first bracket (flow coefficient).
    flow_range : (float, float)
        The search's flow range (flow coefficient).

    Returns
    -------
    (float, float) or None
        ``(low, high)`` with growth rate > 0 at ``low`` and <= 0 at ``high``.
    """
    lo, hi = flow_range
    low, high = max(guess - width, lo), min(guess + width, hi)
    try:
        for expand in (4, 16, None):
            if low >= high:
                return None
            if cls.growth_rate(high) > 0:  # unstable at the top: the crossing is higher
                if expand is None:
                    return None
                low, high = high, min(guess + expand * width, hi)
            elif cls.growth_rate(low) <= 0:  # stable at the bottom: the crossing is lower
                if expand is None:
                    return None
                low, high = max(guess - expand * width, lo), low
            else:
                return low, high
    except SteadyStateError:
        return None
    return None


def _neutral_point(cls: ClosedLoopSolver, bracket: tuple[float, float], xtol: float) -> ClosedLoopStall:
    """Brent on the growth rate in ``bracket`` (flow coefficient) to ``xtol``, and the closed loop at the root."""
    root = brentq(cls.growth_rate, bracket[0], bracket[1], xtol=xtol)
    # the closed loop at the root itself (cached if Brent evaluated it last)
    loop, lin = cls.loop(root)
    lam = loop.eigenvalues[np.argmax(loop.eigenvalues.real)]
    return ClosedLoopStall(float(root), complex(lam), loop, lin, cls.evaluations)
