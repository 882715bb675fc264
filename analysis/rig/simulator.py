"""The rig simulator: one run of the campaign → the raw logs the rig's instruments would write + truth.

Signal chain (see ``docs/raw-formats.md`` for the files and ``docs/ARCHITECTURE.md`` for the summary):

1. **Dynamics** — the extended Hynes–Greitzer model (:mod:`analysis.model`) linearized at the run's
   operating point, z-form (Eqs. 3.50–3.51), discretized exactly at ``sim_rate_hz`` (ZOH, modal
   recursion, :class:`analysis.rig.dynamics.ModalPlant`). Inputs: AGV deflection coefficients of the 12
   discrete vanes (:func:`analysis.rigdata.description.vane_coefficient_matrix`) and the process noise
   ``[dp_t1 (2N+1), dp_s6]`` with a ``1/f`` spectrum (§4.3).
2. **Disturbances at the measurement plane** — a once-per-revolution pattern (``+1 omega_r`` in
   harmonics 0..3, stronger with distortion, §4.2.2) and a rotor-locked modulation
   ``dphi (1 + eps cos(theta - tau))`` of the flow perturbation, which puts sidebands at ``omega_r ± omega_1``.
3. **Sensors** — 16 hot-wires at the sensor angles (upstream decay ``e^{n x_m}`` is in the model's C),
   measurement noise (white + ``1/f``), King's law per wire with the ambient temperature and its drift,
   4th-order Bessel anti-alias filters (200 Hz), 500 Hz sampling, 16-bit ADC; the 60-tooth pick-up; the
   throttle position.
4. **Actuators** — commands at the 500 Hz control rate (excitation and/or a controller with one sample of
   computational delay: the constant-gain ``K' = F_na^-1 K F_ns`` of Eq. 5.6, or the dynamic LQG controller
   of §5.2.1 as a discrete state space at the control rate, both from :mod:`analysis.control`), ±15° limit,
   2nd-order servos (~2 omega_r), 4096-count encoders logged at 2 kHz on the controllers' drifting clock.
5. **Stall inception** — a nonlinear harmonic model (the linear XHG model scheduled along a slowly
   closing throttle plus the full nonlinearity of a stalled characteristic, whose second-order term is
   Eq. 5.10) integrated with an exponential integrator (exact for the linear part); in closed loop the
   same with the servos, filters and controller of item 4 (:func:`analysis.rig.runs.stall.ramp_closed_loop`).

The run kinds live in :mod:`analysis.rig.runs` (calibration, steady, dynamic = noise and forced, stall; the
instruments' files in ``records``, the driving signals in ``signals``, the controllers and the sampled loop in
``loop``), sharing a :class:`~analysis.rig.runs.context.RigSetup`; :class:`Simulator` is that setup plus the
dispatch by run kind, the truth and the manifest.

Everything random comes from ``numpy.random.default_rng`` seeded by the run sheet's ``seed`` (and the
campaign seed for the hot-wire coefficients): the same seed gives byte-identical files.
"""

from __future__ import annotations

from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

from analysis.control.controllers import controller_matrices
from analysis.rig.runs import calibration, dynamic, loop, stall, steady
from analysis.rig.runs.context import RigSetup, RunContext, rig_model_settings, run_seed
from analysis.rigdata import formats
from analysis.rigdata.truth import write_truth

# controller_matrices (Table 5.1's K and K' = F_na^-1 K F_ns, Eq. 5.6, in analysis.control.controllers) is
# re-exported for the simulator's callers
__all__ = ["Simulator", "controller_matrices", "RunContext", "rig_model_settings", "run_seed"]

#: The simulation of each run kind: ``simulate(sim, ctx, run_dir) -> (files, truth, extra)``.
RUN_KINDS = {
    "calibration": calibration.simulate,
    "steady": steady.simulate,
    "noise": dynamic.simulate,
    "forced": dynamic.simulate,
    "stall": stall.simulate,
}


class Simulator(RigSetup):
    """Simulate runs of a campaign: a :class:`~analysis.rig.runs.context.RigSetup` that dispatches by run kind.

    Parameters
    ----------
    rig : RigConfig
    settings : dict
        The validated ``simulation:`` config section (:func:`analysis.config.validate_config`: the schema's
        defaults filled in).
    compressor : analysis.model.Compressor
    campaign : str

    Notes
    -----
    The model at a run's point is :meth:`operating_point` (:func:`analysis.model.settings.operating_point` with
    :func:`rig_model_settings`), the run's distortion :meth:`distortion` (``Distortion.from_run_row``).
    """

    def run(self, row: dict, raw_dir, truth_dir, run_index: int = 0) -> dict:
        """Simulate one run-sheet row; write ``raw_dir/<run_id>/`` and ``truth_dir/<run_id>/``.

        Parameters
        ----------
        row : dict
            The run-sheet row (:data:`analysis.rigdata.formats.RUN_SHEET_COLUMNS`).
        raw_dir, truth_dir : path
            Roots of the raw files and of the ground truth.
        run_index : int
            The run's index in the sheet: its start time (20 minutes a run) and ambient temperature.

        Returns
        -------
        dict
            The manifest.
        """
        row = dict(row)
        kind = row["kind"]
        if kind not in RUN_KINDS:
            raise ValueError(f"run {row['run_id']}: unknown kind {kind!r}; expected one of {formats.RUN_KINDS}")
        rng = run_seed(row["run_id"], row["seed"])
        t0 = datetime.fromisoformat(self.s["campaign_start"]) + timedelta(minutes=20 * run_index)
        tcfg = self.s["temperature"]
        ctx = RunContext(
            row=row,
            rng=rng,
            start_time=t0,
            ambient_pressure_Pa=float(self.rig["nominal"]["ambient_pressure_Pa"] + rng.normal(0, 150.0)),
            ambient_temperature_K=float(
                tcfg["mean_K"] + tcfg["spread_K"] * np.sin(0.37 * run_index) + rng.normal(0, 0.2)
            ),
        )
        run_dir = Path(raw_dir) / row["run_id"]
        truth_run = Path(truth_dir) / row["run_id"]
        run_dir.mkdir(parents=True, exist_ok=True)
        files, truth, extra = RUN_KINDS[kind](self, ctx, run_dir)
        truth["kings_law"] = {
            "A": (self.kings.A, "V^2"),
            "B": (self.kings.B, "V^2 (m/s)^-n"),
            "n": (self.kings.n, "1"),
            "wire_temperature": (self.kings.wire_temperature_K, "K"),
            "reference_temperature": (self.kings.reference_temperature_K, "K"),
        }
        truth["conditions"] = {
            "ambient_pressure": (ctx.ambient_pressure_Pa, "Pa"),
            "ambient_temperature": (ctx.ambient_temperature_K, "K"),
        }
        summary = {"run_id": row["run_id"], "kind": kind, **extra}
        write_truth(truth_run / "truth.h5", truth, summary)
        manifest = {
            "format": "stallscope-run-manifest",
            "format_version": formats.FORMAT_VERSION,
            "run_id": row["run_id"],
            "kind": kind,
            "campaign": self.campaign,
            "rig": f"config/rigs/{self.rig.path.name}" if self.rig.path else None,
            "run": {k: row[k] for k in formats.RUN_SHEET_COLUMNS},
            "conditions": {
                "start_time": t0.isoformat(),
                "ambient_pressure_Pa": round(ctx.ambient_pressure_Pa, 1),
                "ambient_temperature_K": round(ctx.ambient_temperature_K, 2),
            },
            "files": files,
        }
        formats.write_manifest(run_dir, manifest)
        return manifest

    def controller(self, name: str, row: dict | None = None):
        """The controller ``name`` between the 16 hot-wires and the 12 vanes (:func:`analysis.rig.runs.loop.controller`).

        Parameters
        ----------
        name : str
            ``HF``, ``HFC``, ``DF`` (Table 5.1), ``HF-8``, ``DF-8`` or ``LQG`` (§5.2.1).
        row : dict, optional
            The run-sheet row; needed for ``LQG``, designed for the run's distortion at screen angle 0.

        Returns
        -------
        ctrl : analysis.control.loop.DiscreteController
            The controller at the control rate on the sensors (hot-wire flow coefficients in, vane deflections
            in rad out).
        truth : dict
            Its truth group (matrices, design summary).
        """
        return loop.controller(self, name, row)
