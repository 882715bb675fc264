"""What the runs of one simulator share (:class:`RigSetup`) and what one run carries (:class:`RunContext`)."""

from __future__ import annotations

import copy
import zlib
from dataclasses import dataclass
from datetime import datetime

import numpy as np
import scipy.signal

from analysis.model.distortion import Distortion
from analysis.model.settings import ModelSettings, OperatingPoint, operating_point
from analysis.model.steady import SteadyState
from analysis.rig.dynamics import PsiResidual, StalledCharacteristic
from analysis.rig.instruments import KingsLaw, bessel_sos
from analysis.rig.variants import NOMINAL, rig_compressor
from analysis.rigdata.description import RigConfig

__all__ = ["RigSetup", "RunContext", "rig_model_settings", "run_seed"]


def rig_model_settings(simulation: dict) -> ModelSettings:
    """The numerics of the simulated rig's model: the harmonic counts of the ``simulation:`` section, the rest
    :class:`analysis.model.settings.ModelSettings`' defaults (extended model, steady tolerance 1e-11, dynamic heads
    at the operating flow, lagged steady losses, Eq. 3.63's tau_r perturbation dropped).

    Not the ``model:`` section: the rig's physics (and so its raw files and truth) must not move when the
    analysis's numerics are edited, and the workflow hands the simulator only the ``simulation:`` section and the
    compressor file. The simulator, the campaign planner and the campaign truth all use these settings.

    Parameters
    ----------
    simulation : dict
        The validated ``simulation:`` config section (:func:`analysis.config.validate_config`; its schema
        defaults filled in): reads ``n_steady`` and ``n_perturbation``, the harmonic counts.

    Returns
    -------
    ModelSettings
    """
    return ModelSettings().with_harmonics(int(simulation["n_steady"]), int(simulation["n_perturbation"]))


def run_seed(run_id: str, seed: int) -> np.random.Generator:
    """Generator for one run: the run sheet's seed and a hash of the run id.

    Parameters
    ----------
    run_id : str
        The run's id.
    seed : int
        The run sheet's ``seed`` of the run.

    Returns
    -------
    numpy.random.Generator
        Seeded with ``[seed, crc32(run_id)]``.
    """
    return np.random.default_rng([int(seed), zlib.crc32(run_id.encode())])


@dataclass
class RunContext:
    """One run being simulated.

    Attributes
    ----------
    row : dict
        The run-sheet row.
    rng : numpy.random.Generator
        The run's generator (:func:`run_seed`); every random draw of the run, in a fixed order.
    start_time : datetime
        Session start of the run (campaign start + 20 min per run index).
    ambient_pressure_Pa, ambient_temperature_K : float
        The run's ambient conditions, Pa and K.
    """

    row: dict
    rng: np.random.Generator
    start_time: datetime
    ambient_pressure_Pa: float
    ambient_temperature_K: float


class RigSetup:
    """What every run of one simulator shares: the rig, its settings, the compressor and the model's numerics.

    Parameters
    ----------
    rig : RigConfig
    settings : dict
        The validated ``simulation:`` config section (:func:`analysis.config.validate_config`: the schema's
        defaults filled in, ``workflow/schemas/simulation.schema.yaml``); copied.
    compressor : analysis.model.Compressor
        The design compressor (a run's rig variant is derived from it, :meth:`compressor_for`).
    campaign : str

    Attributes
    ----------
    s : dict
        The merged settings.
    model : ModelSettings
        The model's numerics (:func:`rig_model_settings`); ``N`` its perturbation harmonics.
    fs, daq_rate : float
        Simulation and DAQ (= control) rates, Hz; ``decim = fs / daq_rate`` (an integer).
    ts, h : float
        Seconds per unit of nondimensional time ``tau``; the simulation step in ``tau``.
    theta_s, theta_a : ndarray, shape (16,), (12,)
        Hot-wire and vane angles, rad.
    kings : KingsLaw
        The campaign's hot-wire coefficients (seeded by ``campaign_seed``).
    sos : ndarray
        The anti-alias Bessel filter at ``fs`` (second-order sections).
    sos_zi : ndarray, shape (n_sections, 2)
        Its steady-state initial conditions per unit input (``scipy.signal.sosfilt_zi``: each record's filters
        start settled at its first sample).
    lqg_designs : dict
        LQG designs per distortion (controller ``LQG``, :func:`analysis.rig.runs.loop.controller`).
    memo_size : int
        Operating points (and what the runs derive from them, :meth:`memo`) kept at once: the runs of a batch
        share one operating-point set, so a run at the point of an earlier one reuses its model (the model is a
        pure function of the point: the same numbers, not recomputed).
    """

    memo_size = 16

    def __init__(self, rig: RigConfig, settings: dict, compressor, campaign: str):
        self.rig = rig
        self.s = copy.deepcopy(settings)  # the simulator's own: later edits of the caller's config do not reach it
        self.comp = compressor
        self.campaign = campaign
        self.fs = float(self.s["sim_rate_hz"])
        self.daq_rate = float(rig["hotwires"]["sample_rate_hz"])
        self.decim = int(round(self.fs / self.daq_rate))
        if abs(self.decim * self.daq_rate - self.fs) > 1e-9:
            raise ValueError(f"sim_rate_hz = {self.fs} must be an integer multiple of the DAQ rate {self.daq_rate} Hz")
        self.ts = rig.time_scale_s  # s per unit tau
        self.h = 1.0 / self.fs / self.ts  # tau per simulation step
        self.theta_s = np.deg2rad(rig.hotwire_angles_deg)
        self.theta_a = np.deg2rad(rig.vane_angles_deg)
        self.model = rig_model_settings(self.s)  # the model's numerics (rig_model_settings)
        self.N = self.model.n_perturbation
        self.kings = KingsLaw.draw(np.random.default_rng([int(self.s["campaign_seed"]), 1]), rig)
        self.sos = bessel_sos(
            self.fs, rig["hotwires"]["anti_alias"]["order"], rig["hotwires"]["anti_alias"]["cutoff_hz"]
        )
        self.sos_zi = scipy.signal.sosfilt_zi(self.sos)
        self.lqg_designs: dict = {}
        self._memo: dict = {}

    def memo(self, key, build):
        """``build()``, computed once per ``key`` while it is among the last :attr:`memo_size` keys.

        Parameters
        ----------
        key : hashable
            What the result depends on (e.g. :meth:`point_key` and a tag).
        build : callable
            ``build() -> value``, a pure function of ``key`` (callers must not modify the value).

        Returns
        -------
        object
            The value built for ``key``.
        """
        if key not in self._memo:
            if len(self._memo) >= self.memo_size:
                self._memo.pop(next(iter(self._memo)))  # the oldest
            self._memo[key] = build()
        return self._memo[key]

    def point_key(self, row, mean_flow: float | None = None) -> tuple:
        """What the model at a run's operating point depends on: rig variant, distortion (:meth:`distortion`, the
        screen angle included) and mean flow.

        Parameters
        ----------
        row : dict
            The run-sheet row.
        mean_flow : float, optional
            Mean flow coefficient instead of the row's.

        Returns
        -------
        tuple
            ``(variant, distortion, mean_flow)``, hashable.
        """
        phi = float(row["mean_flow"] if mean_flow is None else mean_flow)
        return (str(row.get("rig_variant", NOMINAL) or NOMINAL), self.distortion(row), phi)

    # ------------------------------------------------------------------ the model at a run's point
    def distortion(self, row, screen_angle_deg: float | None = None) -> Distortion:
        """The distortion of a run: :meth:`analysis.model.Distortion.from_run_row` (the one centre rule).

        The screen at angle ``s`` blocks the sector centred on ``180 + s`` degrees. The run sheet's
        ``screen_angle_deg`` is used unless ``screen_angle_deg`` is given: calibration and profile-map runs solve
        the steady flow once at the row's (base) angle and rotate the solved fields to each acquisition's angle
        (:func:`analysis.rig.runs.records.steady_fields`; exact, the model is rotationally symmetric); the LQG
        controller is designed at screen angle 0 (a turned screen is the offset of Fig. 5.2).

        Parameters
        ----------
        row : dict
            The run-sheet row (``distortion_magnitude`` in inlet dynamic heads, ``distortion_extent_deg``,
            ``screen_angle_deg``).
        screen_angle_deg : float, optional
            Screen angle, degrees, instead of the row's.

        Returns
        -------
        Distortion
        """
        return Distortion.from_run_row(row, screen_angle_deg=screen_angle_deg)

    def compressor_for(self, row):
        """The compressor a run is simulated on: the design one, or the run's rig variant (analysis.rig.variants).

        Parameters
        ----------
        row : dict
            The run-sheet row (``rig_variant``, empty or absent = nominal; ``kind``, ``run_id``).

        Returns
        -------
        analysis.model.Compressor
            The design compressor, or the variant's.

        Raises
        ------
        ValueError
            A rig variant on a run that is not forced or noise, or not under ``simulation.rig_variants``.
        """
        name = str(row.get("rig_variant", NOMINAL) or NOMINAL)
        if name != NOMINAL and row["kind"] not in ("forced", "noise"):
            raise ValueError(
                f"run {row['run_id']}: rig variants are simulated for forced and noise runs only, not {row['kind']!r}"
            )
        try:
            return rig_compressor(self.comp, self.s["rig_variants"], name)
        except ValueError as exc:
            raise ValueError(f"run {row['run_id']}: {exc}") from None

    def operating_point(self, row, mean_flow: float | None = None) -> OperatingPoint:
        """The model at a run's operating point: :func:`analysis.model.settings.operating_point` with the run's
        compressor (:meth:`compressor_for`), distortion (:meth:`distortion`) and the rig's model numerics
        (:func:`rig_model_settings`); solved once per point (:meth:`memo`; callers do not modify it).

        Parameters
        ----------
        row : dict
            The run-sheet row (``mean_flow`` φ, distortion, screen angle, rig variant).
        mean_flow : float, optional
            Mean flow coefficient instead of the row's.

        Returns
        -------
        OperatingPoint
            ``(steady, linear)``.
        """
        comp, key = self.compressor_for(row), self.point_key(row, mean_flow)
        return self.memo(("operating_point", *key), lambda: operating_point(comp, key[1], key[2], self.model))

    def steady_state(self, row) -> SteadyState:
        """The steady flow of a run at its own mean flow and screen angle (:meth:`operating_point` without the
        state space).

        Parameters
        ----------
        row : dict
            The run-sheet row.

        Returns
        -------
        SteadyState
        """
        return self.model.steady(self.compressor_for(row), self.distortion(row), float(row["mean_flow"]))

    def psi_residual(self, compressor, *, taylor: bool = True) -> PsiResidual:
        """Eq. 5.10's residual pressure rise (:class:`analysis.rig.dynamics.PsiResidual`) of ``compressor`` with the
        stalled characteristic of ``simulation.stall_model``, on 64 angles.

        Parameters
        ----------
        compressor : analysis.model.Compressor
            The run's compressor (:meth:`compressor_for`).
        taylor : bool
            As in :class:`analysis.rig.dynamics.PsiResidual` (True: the forced runs; False: the stall runs).

        Returns
        -------
        PsiResidual
        """
        sc = self.s["stall_model"]
        char = StalledCharacteristic(
            tuple(compressor.psi_coeffs), sc["phi_branch"], sc["phi_valley"], sc["psi_valley"], sc["reverse_curvature"]
        )
        return PsiResidual(compressor, char, self.N, taylor=taylor)
