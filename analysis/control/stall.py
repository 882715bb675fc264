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

__all__ = ["ClosedLoopStall", "closed_loop_stall_point", "ClosedLoopSolver"]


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
    ):
        self.solver = settings.solver(compressor, distortion)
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
) -> ClosedLoopStall:
    """Closed-loop stall point (same search as :func:`analysis.model.stall.stall_point`).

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
    cls = ClosedLoopSolver(settings, compressor, distortion, structure, controller, gain=gain, theta_o_deg=theta_o_deg)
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
    root = brentq(cls.growth_rate, bracket[0], bracket[1], xtol=xtol)
    # the closed loop at the root itself (cached if Brent evaluated it last)
    loop, lin = cls.loop(root)
    lam = loop.eigenvalues[np.argmax(loop.eigenvalues.real)]
    return ClosedLoopStall(float(root), complex(lam), loop, lin, cls.evaluations)
