"""The model at an operating point, built once (thesis Chapter 3): :class:`ModelSettings` and :func:`operating_point`.

Every consumer of "the XHG model at (compressor, distortion, mean flow)" - the Chapter 3 figures and
sweeps, the model drawn beside the measurements (:mod:`analysis.processing.model_overlay`), the sysid
comparisons, the rig simulator and the campaign planner - builds it here, with the numerics of the
``model:`` config section (harmonic counts, steady tolerance, dynamic-head reference, loss options), so
the model beside the data is the model of Chapter 3.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel, linearize
from analysis.model.stall import OperatingPointSolver, StallPoint, stall_point
from analysis.model.steady import SteadyState, solve_steady_state

__all__ = ["ModelSettings", "OperatingPoint", "operating_point"]


class OperatingPoint(NamedTuple):
    """Steady state and state space at one operating point (unpacks as ``steady, linear``)."""

    steady: SteadyState
    linear: LinearModel


@dataclass(frozen=True)
class ModelSettings:
    """Numerical settings shared by every sweep (the ``model:`` section of ``config/config.yaml``).

    Attributes
    ----------
    model : {"xhg", "basic"}
        Extended (Table 3.1) or basic Hynes–Greitzer model.
    n_steady, n_perturbation : int
        Harmonics of the steady flow and of the perturbation states (§3.3.3).
    tol : float
        Steady-state residual tolerance (max-norm, nondimensional pressure).
    dynamic_head_reference : "operating" or float
        Flow coefficient converting dynamic heads to ``rho u_w^2`` units (Eq. 2.2).
    keep_tau_perturbation : bool
        Keep the perturbation of ``tau_r(phi)`` that Eq. 3.63 drops.
    max_harmonic : int
        A mode is non-trivial (counts for stability) if its dominant harmonic is ``<= max_harmonic``.
    zero_band : (float, float)
        Frequency band, rotor frequencies, in which the dominant zero of ``g_11`` is seeded.
    steady_losses : {"lagged", "quasi-steady"}
        How the steady rotor loss is solved (:func:`solve_steady_state`).
    """

    model: str = "xhg"
    n_steady: int = 32
    n_perturbation: int = 16
    tol: float = 1e-11
    dynamic_head_reference: str | float = "operating"
    keep_tau_perturbation: bool = False
    max_harmonic: int = 3
    zero_band: tuple = (0.5, 1.5)
    steady_losses: str = "lagged"

    @classmethod
    def from_config(cls, cfg: dict) -> "ModelSettings":
        """The settings of the ``model:`` config section.

        ``cfg`` is the section as the workflow and :func:`analysis.config.validate_config` leave it: the optional
        keys carry their defaults from ``workflow/schemas/model.schema.yaml``, so every key below is read, none
        defaulted here. The schema has no key for :attr:`model` and :attr:`steady_losses` (they are varied only by
        :mod:`analysis.model.choices`, through :func:`stall_point`): they keep the class defaults.

        Parameters
        ----------
        cfg : dict
            The ``model:`` config section; keys read: ``n_steady``, ``n_perturbation`` (harmonic counts,
            §3.3.3), ``steady_tolerance`` (max-norm residual, nondimensional pressure), ``dynamic_head_reference``
            (``"operating"`` or a flow coefficient, Eq. 2.2), ``keep_tau_perturbation`` (bool, Eq. 3.63),
            ``stall_mode_max_harmonic`` (int) and ``dominant_zero_band`` (``[low, high]``, rotor frequencies).

        Returns
        -------
        ModelSettings

        Raises
        ------
        ValueError
            If ``dominant_zero_band`` is not ``[low, high]`` with ``0 <= low < high``.
        KeyError
            If ``cfg`` lacks one of the keys (a config that was not validated).
        """
        band = tuple(float(v) for v in cfg["dominant_zero_band"])
        if len(band) != 2 or not 0 <= band[0] < band[1]:
            raise ValueError(
                f"dominant_zero_band must be [low, high] with 0 <= low < high rotor frequencies; got {band}"
            )
        return cls(
            n_steady=int(cfg["n_steady"]),
            n_perturbation=int(cfg["n_perturbation"]),
            tol=float(cfg["steady_tolerance"]),
            dynamic_head_reference=cfg["dynamic_head_reference"],
            keep_tau_perturbation=bool(cfg["keep_tau_perturbation"]),
            max_harmonic=int(cfg["stall_mode_max_harmonic"]),
            zero_band=band,
        )

    def with_harmonics(self, n_steady: int, n_perturbation: int) -> "ModelSettings":
        """A copy with other harmonic counts.

        Parameters
        ----------
        n_steady, n_perturbation : int
            Harmonics of the steady flow and of the perturbation states (§3.3.3).

        Returns
        -------
        ModelSettings
        """
        return replace(self, n_steady=int(n_steady), n_perturbation=int(n_perturbation))

    def solver(self, compressor: Compressor, distortion: Distortion) -> OperatingPointSolver:
        """A warm-starting :class:`OperatingPointSolver` with these settings.

        Parameters
        ----------
        compressor : Compressor
        distortion : Distortion

        Returns
        -------
        OperatingPointSolver
            For sweeps along the mean flow at fixed compressor and distortion.
        """
        return OperatingPointSolver(
            compressor,
            distortion,
            model=self.model,
            n_steady=self.n_steady,
            n_perturbation=self.n_perturbation,
            dynamic_head_reference=self.dynamic_head_reference,
            keep_tau_perturbation=self.keep_tau_perturbation,
            tol=self.tol,
            steady_losses=self.steady_losses,
        )

    def steady(
        self, compressor: Compressor, distortion: Distortion, mean_flow: float, initial: SteadyState | None = None
    ) -> SteadyState:
        """One steady operating point (:func:`solve_steady_state`) with these settings.

        Parameters
        ----------
        compressor : Compressor
        distortion : Distortion
        mean_flow : float
            Mean flow coefficient ``Phi`` (the distortion's dynamic heads are converted at it when
            :attr:`dynamic_head_reference` is ``"operating"``, Eq. 2.2).
        initial : SteadyState, optional
            Warm start (a neighbouring point); cold start if None.

        Returns
        -------
        SteadyState
        """
        return solve_steady_state(
            compressor,
            distortion,
            mean_flow,
            model=self.model,
            n_steady=self.n_steady,
            tol=self.tol,
            dynamic_head_reference=self.dynamic_head_reference,
            initial=initial,
            steady_losses=self.steady_losses,
        )

    def linearize(self, steady: SteadyState) -> LinearModel:
        """The state space about ``steady`` (:func:`linearize`) with these settings.

        Parameters
        ----------
        steady : SteadyState
            A converged steady operating point (normally from :meth:`steady`).

        Returns
        -------
        LinearModel
            With :attr:`n_perturbation` harmonics, Eq. 3.63 as :attr:`keep_tau_perturbation` says.
        """
        return linearize(steady, self.n_perturbation, keep_tau_perturbation=self.keep_tau_perturbation)

    def linear(self, compressor: Compressor, distortion: Distortion, mean_flow: float) -> LinearModel:
        """State space at one mean flow (cold start); :meth:`operating_point` without the steady state.

        Parameters
        ----------
        compressor : Compressor
            Geometry, losses and characteristics (Table 3.2).
        distortion : Distortion
            Inlet total-pressure distortion (uniform, square or a profile).
        mean_flow : float
            Mean flow coefficient ``Phi`` at which the model is linearized.

        Returns
        -------
        LinearModel
        """
        return self.operating_point(compressor, distortion, mean_flow).linear

    def operating_point(self, compressor: Compressor, distortion: Distortion, mean_flow: float) -> OperatingPoint:
        """Steady state and state space at one mean flow (cold start) with these settings.

        Parameters
        ----------
        compressor : Compressor
        distortion : Distortion
        mean_flow : float
            Mean flow coefficient ``Phi`` (nondimensional).

        Returns
        -------
        OperatingPoint
            ``(steady, linear)``.
        """
        steady = self.steady(compressor, distortion, mean_flow)
        return OperatingPoint(steady, self.linearize(steady))

    def stall_point(self, compressor: Compressor, distortion: Distortion, **kwargs) -> StallPoint:
        """The stall point (:func:`stall_point`) with these settings; ``kwargs`` go to ``stall_point``.

        Parameters
        ----------
        compressor : Compressor
        distortion : Distortion
            The distortion whose stall flow is sought.
        **kwargs
            The search controls of :func:`stall_point`: ``flow_range``, ``step``, ``xtol``.

        Returns
        -------
        StallPoint
        """
        return stall_point(
            compressor,
            distortion,
            model=self.model,
            n_steady=self.n_steady,
            n_perturbation=self.n_perturbation,
            max_harmonic=self.max_harmonic,
            dynamic_head_reference=self.dynamic_head_reference,
            keep_tau_perturbation=self.keep_tau_perturbation,
            steady_losses=self.steady_losses,
            **kwargs,
        )


def operating_point(
    compressor: Compressor, distortion: Distortion, mean_flow: float, settings: ModelSettings | None = None
) -> OperatingPoint:
    """The model at one operating point: :meth:`ModelSettings.operating_point` (default settings if None).

    Parameters
    ----------
    compressor : Compressor
    distortion : Distortion
    mean_flow : float
        Mean flow coefficient ``Phi``.
    settings : ModelSettings, optional
        Numerics, normally ``ModelSettings.from_config(config["model"])``.

    Returns
    -------
    OperatingPoint
    """
    return (settings or ModelSettings()).operating_point(compressor, distortion, float(mean_flow))
