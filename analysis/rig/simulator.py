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
   same with the servos, filters and controller of item 4 (:meth:`Simulator._stall_closed_loop`).

Everything random comes from ``numpy.random.default_rng`` seeded by the run sheet's ``seed`` (and the
campaign seed for the hot-wire coefficients): the same seed gives byte-identical files.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np
import scipy.signal

from analysis import fourier
from analysis.control.controllers import controller_matrices
from analysis.model.distortion import Distortion
from analysis.model.settings import ModelSettings, OperatingPoint, operating_point
from analysis.rigdata import formats
from analysis.rig.dynamics import ModalPlant, PsiResidual, StalledCharacteristic, lifted, residual_correction
from analysis.rigdata.description import RigConfig, bessel_analog, scanivalve_ports, vane_coefficient_matrix
from analysis.rig.instruments import KingsLaw, Servo, adc_counts, bessel_sos, one_over_f_noise
from analysis.rigdata.truth import write_truth

__all__ = ["Simulator", "controller_matrices", "DEFAULT_SETTINGS"]

#: Defaults of the ``simulation:`` config section that shape the signals (see config/config.yaml).
DEFAULT_SETTINGS = {
    "sim_rate_hz": 1000.0,
    "preroll_s": 2.0,
    "campaign_seed": 1996,
    "campaign_start": "1996-03-04T09:00:00",
    "n_steady": 32,
    "n_perturbation": 16,
    "process_noise": {"p_t1_rms": 0.004, "harmonic_decay": 0.5, "p_s6_rms": 0.004, "f_min_rotor": 0.01},
    "measurement_noise": {"white_rms": 0.003, "one_over_f_rms": 0.003, "f_min_rotor": 0.01, "electronic_V": 0.0003},
    "once_per_rev": {"uniform": [0.0003, 0.0015, 0.0001, 0.0001], "per_dynamic_head": [0.001, 0.001, 0.002, 0.0008]},
    "modulation": {"epsilon": 0.5},
    "temperature": {"mean_K": 295.15, "spread_K": 2.0, "drift_K_per_hour": 0.5},
    "calibration": {"speeds_rpm": [600.0, 1500.0, 2400.0], "flows": [0.50, 0.60, 0.78], "record_s": 2.0,
                    "turbulence_rms": 0.004},
    "stall_model": {"phi_branch": 0.30, "phi_valley": 0.10, "psi_valley": 0.35, "reverse_curvature": 5.0,
                    "grid_step": 0.0005, "detect_drop": 0.08, "post_stall_s": 2.0},
    "rig_variants": {},
    # campaigns whose open-loop forced runs carry Eq. 5.10's second-order term of psi (Simulator._forced_open_loop)
    "forced_second_order": [],
}


def _merge(base: dict, over: dict | None) -> dict:
    out = dict(base)
    for k, v in (over or {}).items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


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
        The ``simulation:`` config section (``n_steady``, ``n_perturbation``; missing keys take
        :data:`DEFAULT_SETTINGS`).

    Returns
    -------
    ModelSettings
    """
    n_steady = simulation.get("n_steady", DEFAULT_SETTINGS["n_steady"])
    n_perturbation = simulation.get("n_perturbation", DEFAULT_SETTINGS["n_perturbation"])
    return ModelSettings().with_harmonics(int(n_steady), int(n_perturbation))


def run_seed(run_id: str, seed: int) -> np.random.Generator:
    """Generator for one run: the run sheet's seed and a hash of the run id."""
    return np.random.default_rng([int(seed), zlib.crc32(run_id.encode())])


# ================================================================================================ controllers
# The Table 5.1 controllers (K and K' = F_na^-1 K F_ns, Eq. 5.6, and the sign convention) live in
# analysis.control.controllers; controller_matrices is re-exported here for the simulator's callers.


# ================================================================================================ simulator
@dataclass
class RunContext:
    row: dict
    rng: np.random.Generator
    start_time: datetime
    ambient_pressure_Pa: float
    ambient_temperature_K: float


class Simulator:
    """Simulate runs of a campaign.

    Parameters
    ----------
    rig : RigConfig
    settings : dict
        The ``simulation:`` config section (missing keys take :data:`DEFAULT_SETTINGS`).
    compressor : analysis.model.Compressor
    campaign : str
    """

    def __init__(self, rig: RigConfig, settings: dict, compressor, campaign: str):
        self.rig = rig
        self.s = _merge(DEFAULT_SETTINGS, {k: v for k, v in (settings or {}).items() if k in DEFAULT_SETTINGS})
        self.comp = compressor
        self.campaign = campaign
        self.fs = float(self.s["sim_rate_hz"])
        self.daq_rate = float(rig["hotwires"]["sample_rate_hz"])
        self.decim = int(round(self.fs / self.daq_rate))
        if abs(self.decim * self.daq_rate - self.fs) > 1e-9:
            raise ValueError(f"sim_rate_hz = {self.fs} must be an integer multiple of the DAQ rate {self.daq_rate} Hz")
        self.ts = rig.time_scale_s                       # s per unit tau
        self.h = 1.0 / self.fs / self.ts                 # tau per simulation step
        self.theta_s = np.deg2rad(rig.hotwire_angles_deg)
        self.theta_a = np.deg2rad(rig.vane_angles_deg)
        self.model = rig_model_settings(self.s)          # the model's numerics (rig_model_settings)
        self.N = self.model.n_perturbation
        self.kings = KingsLaw.draw(np.random.default_rng([int(self.s["campaign_seed"]), 1]), rig)
        self.sos = bessel_sos(self.fs, rig["hotwires"]["anti_alias"]["order"], rig["hotwires"]["anti_alias"]["cutoff_hz"])
        self._lqg: dict = {}                             # LQG designs per distortion (controller "LQG")

    # ------------------------------------------------------------------ model helpers
    def distortion(self, row, screen_angle_deg: float | None = None) -> Distortion:
        """The distortion of a run: :meth:`analysis.model.Distortion.from_run_row` (the one centre rule).

        The screen at angle ``s`` blocks the sector centred on ``180 + s`` degrees. The run sheet's
        ``screen_angle_deg`` is used unless ``screen_angle_deg`` is given: calibration and profile-map runs solve
        the steady flow once at the row's (base) angle and rotate the solved fields to each acquisition's angle
        (:meth:`_steady_fields`; exact, the model is rotationally symmetric); the LQG controller is designed at
        screen angle 0 (a turned screen is the offset of Fig. 5.2).
        """
        return Distortion.from_run_row(row, screen_angle_deg=screen_angle_deg)

    def compressor_for(self, row):
        """The compressor a run is simulated on: the design one, or the run's rig variant (analysis.rig.variants)."""
        from analysis.rig.variants import NOMINAL, rig_compressor

        name = str(row.get("rig_variant", NOMINAL) or NOMINAL)
        if name != NOMINAL and row["kind"] not in ("forced", "noise"):
            raise ValueError(f"run {row['run_id']}: rig variants are simulated for forced and noise runs only, not {row['kind']!r}")
        try:
            return rig_compressor(self.comp, self.s.get("rig_variants"), name)
        except ValueError as exc:
            raise ValueError(f"run {row['run_id']}: {exc}") from None

    def operating_point(self, row, mean_flow: float | None = None) -> OperatingPoint:
        """The model at a run's operating point: :func:`analysis.model.settings.operating_point` with the run's
        compressor (:meth:`compressor_for`), distortion (:meth:`distortion`) and the rig's model numerics
        (:func:`rig_model_settings`); ``mean_flow`` overrides the row's (flow coefficient).

        Returns
        -------
        OperatingPoint
            ``(steady, linear)``.
        """
        phi = float(row["mean_flow"] if mean_flow is None else mean_flow)
        return operating_point(self.compressor_for(row), self.distortion(row), phi, self.model)

    def steady_state(self, row):
        """The steady flow of a run at its own mean flow and screen angle (:meth:`operating_point` without the
        state space), :class:`analysis.model.SteadyState`."""
        return self.model.steady(self.compressor_for(row), self.distortion(row), float(row["mean_flow"]))

    # ------------------------------------------------------------------ entry point
    def run(self, row: dict, raw_dir, truth_dir, run_index: int = 0) -> dict:
        """Simulate one run-sheet row; write ``raw_dir/<run_id>/`` and ``truth_dir/<run_id>/``.

        Returns the manifest dict.
        """
        row = dict(row)
        rng = run_seed(row["run_id"], row["seed"])
        t0 = datetime.fromisoformat(self.s["campaign_start"]) + timedelta(minutes=20 * run_index)
        tcfg = self.s["temperature"]
        ctx = RunContext(row=row, rng=rng, start_time=t0,
                         ambient_pressure_Pa=float(self.rig["nominal"]["ambient_pressure_Pa"] + rng.normal(0, 150.0)),
                         ambient_temperature_K=float(tcfg["mean_K"] + tcfg["spread_K"] * np.sin(0.37 * run_index) + rng.normal(0, 0.2)))
        run_dir = Path(raw_dir) / row["run_id"]
        truth_run = Path(truth_dir) / row["run_id"]
        run_dir.mkdir(parents=True, exist_ok=True)
        kind = row["kind"]
        if kind == "calibration":
            files, truth, extra = self._calibration(ctx, run_dir)
        elif kind == "steady":
            files, truth, extra = self._steady(ctx, run_dir)
        elif kind in ("noise", "forced"):
            files, truth, extra = self._dynamic(ctx, run_dir)
        elif kind == "stall":
            files, truth, extra = self._stall(ctx, run_dir)
        else:
            raise ValueError(f"run {row['run_id']}: unknown kind {kind!r}; expected one of {formats.RUN_KINDS}")
        truth["kings_law"] = {"A": (self.kings.A, "V^2"), "B": (self.kings.B, "V^2 (m/s)^-n"), "n": (self.kings.n, "1"),
                              "wire_temperature": (self.kings.wire_temperature_K, "K"),
                              "reference_temperature": (self.kings.reference_temperature_K, "K")}
        truth["conditions"] = {"ambient_pressure": (ctx.ambient_pressure_Pa, "Pa"), "ambient_temperature": (ctx.ambient_temperature_K, "K")}
        summary = {"run_id": row["run_id"], "kind": kind, **extra}
        write_truth(truth_run / "truth.h5", truth, summary)
        manifest = {
            "format": "stallscope-run-manifest", "format_version": formats.FORMAT_VERSION, "run_id": row["run_id"],
            "kind": kind, "campaign": self.campaign, "rig": f"config/rigs/{self.rig.path.name}" if self.rig.path else None,
            "run": {k: row[k] for k in formats.RUN_SHEET_COLUMNS},
            "conditions": {"start_time": t0.isoformat(), "ambient_pressure_Pa": round(ctx.ambient_pressure_Pa, 1),
                           "ambient_temperature_K": round(ctx.ambient_temperature_K, 2)},
            "files": files,
        }
        formats.write_manifest(run_dir, manifest)
        return manifest

    # ------------------------------------------------------------------ steady flow fields
    def _steady_fields(self, op, screen_angle_deg, base_screen_deg=0.0):
        """Steady flow at x_m at the sensors and pressure fields for a screen rotated from the solved one."""
        rot = np.deg2rad(screen_angle_deg - base_screen_deg)
        x_m = self.rig.axial_station
        return {
            "flow": lambda th: op.flow_at(np.asarray(th) - rot, x_m),
            "pt1": lambda th: op.inlet_total_pressure_at(np.asarray(th) - rot),
            "ps": lambda th: op.static_pressure_at(np.asarray(th) - rot, x_m),
            "plenum": op.plenum_pressure,
            "mean_flow": op.mean_flow,
            "ps_far": float(op.inlet_total_pressure[0] - 0.5 * op.mean_flow**2),
        }

    def _scan(self, ctx, fields, screen_angle_deg, wheel_speed, path):
        """Write one Scanivalve scan of the steady fields (gauge pressures, configured unit)."""
        rho = ctx.ambient_pressure_Pa / (self.rig["nominal"]["gas_constant_J_kgK"] * ctx.ambient_temperature_K)
        q = rho * wheel_speed**2
        noise = self.rig["scanivalve"]["transducer_noise_Pa"]
        rows = []
        for port, name, quantity, ang in scanivalve_ports(self.rig):
            th = np.deg2rad(ang) if np.isfinite(ang) else 0.0
            if quantity == "upstream_static":
                p = fields["ps"](th)
            elif quantity == "downstream_static":
                p = fields["plenum"]
            elif quantity == "pitot_total":
                p = fields["pt1"](th)
            elif quantity == "pitot_static":
                p = fields["pt1"](th) - 0.5 * fields["flow"](th) ** 2
            elif quantity == "screen_total":
                p = fields["pt1"](th)
            elif quantity == "screen_static":
                p = fields["ps_far"]
            else:  # orifice: dp = 1/2 rho (u_w phi_0 / C_o)^2, C_o = orifice discharge constant
                c_o = float(self.rig["orifice"]["discharge_constant"])
                p = 0.5 * (fields["mean_flow"] / c_o) ** 2 * (1 + ctx.rng.normal(0, self.rig["orifice"]["baratron_noise_fraction"]))
            rows.append((port, name, float(p) * q + ctx.rng.normal(0, noise)))
        formats.write_scanivalve(path, ports=[r[0] for r in rows], channels=[r[1] for r in rows], pressures_Pa=[r[2] for r in rows],
                                 unit=self.rig["scanivalve"]["unit"], screen_angle_deg=screen_angle_deg,
                                 ambient_pressure_Pa=ctx.ambient_pressure_Pa, ambient_temperature_K=ctx.ambient_temperature_K,
                                 run_id=ctx.row["run_id"], timestamp=ctx.start_time.isoformat(),
                                 samples_averaged=self.rig["scanivalve"]["samples_averaged"])

    # ------------------------------------------------------------------ hot-wire chain
    def _hotwire_record(self, ctx, path, phi_sensors, wheel_speed, record_start, n_record, *, throttle, screen_angle_deg,
                        daq_t0, trigger_id, temperature_offset_s=0.0):
        """Sensor chain from flow coefficients at the sensors (n_sim, 16) to a written hot-wire log.

        ``record_start`` and ``n_record`` are in DAQ samples; the simulation arrays are at ``fs``.
        """
        rng = ctx.rng
        n_sim = phi_sensors.shape[0]
        mcfg = self.s["measurement_noise"]
        f_r = self.rig.rotor_frequency_hz
        noise = mcfg["white_rms"] * rng.standard_normal(phi_sensors.shape)
        noise += mcfg["one_over_f_rms"] * one_over_f_noise(rng, n_sim, phi_sensors.shape[1], self.fs, mcfg["f_min_rotor"] * f_r)
        u = np.asarray(wheel_speed)[:, None] * (phi_sensors + noise)
        t = np.arange(n_sim) / self.fs
        T = ctx.ambient_temperature_K + self.s["temperature"]["drift_K_per_hour"] * (t + temperature_offset_s) / 3600.0
        volts = self.kings.voltage(u, T[:, None]) + mcfg["electronic_V"] * rng.standard_normal(u.shape)
        zi = scipy.signal.sosfilt_zi(self.sos)[:, :, None] * volts[0][None, None, :]   # (n_sections, 2, n_channels)
        filtered, _ = scipy.signal.sosfilt(self.sos, volts, axis=0, zi=zi)
        idx = (record_start + np.arange(n_record)) * self.decim
        adc = self.rig["hotwires"]["adc"]
        counts, conv, off = adc_counts(filtered[idx], adc["bits"], tuple(adc["range_V"]))
        pick = self.rig["rotor_pickup"]
        teeth = int(pick["teeth"])
        pickup = np.asarray(wheel_speed)[idx] / (2 * np.pi * self.rig["nominal"]["mean_radius_m"]) * teeth * pick["volts_per_hz"]
        starting_time = daq_t0 + record_start / self.daq_rate
        trig = starting_time + 0.0
        formats.write_hotwire_log(
            path, counts=counts, conversion=conv, offset=off, adc_bits=adc["bits"], starting_time=starting_time,
            sensor_angles_deg=self.rig.hotwire_angles_deg, probe_ids=[f"HW{k + 1:02d}" for k in range(16)],
            axial_station=self.rig.axial_station, session_start_time=ctx.start_time.isoformat(), trigger_time=trig,
            trigger_id=trigger_id, rotor_pickup=pickup, rotor_pickup_volts_per_hz=pick["volts_per_hz"], rotor_pickup_teeth=teeth,
            throttle=np.broadcast_to(np.asarray(throttle, float), (n_sim,))[idx] if np.ndim(throttle) else np.full(n_record, float(throttle)),
            screen_angle_deg=screen_angle_deg,
            attrs={"run_id": ctx.row["run_id"], "campaign": self.campaign, "ambient_temperature_K": round(ctx.ambient_temperature_K, 2),
                   "instrument": "16 Dantec 55-P11 hot-wires, 56C17 bridges; 4th-order Bessel 200 Hz; DAS-16 16-bit"})
        return {"file": path.name, "instrument": "hotwire", "screen_angle_deg": float(screen_angle_deg)}

    @staticmethod
    def _throttle_position(k_t):
        """Throttle position, fraction open: ``sqrt(2 / k_t)`` (k_t of Eq. 3.34), fully open if ``k_t <= 2``
        (including k_t <= 0: plenum below atmosphere, exhaust fan assisting)."""
        k_t = np.asarray(k_t, float)
        out = np.where(k_t > 2.0, np.sqrt(2.0 / np.where(k_t > 2.0, k_t, 1.0)), 1.0)
        return float(out) if out.ndim == 0 else out

    # ------------------------------------------------------------------ calibration (§2.4.1)
    def _calibration(self, ctx, run_dir):
        """One calibration flow: steps 1(a)-(d) at 4 screen positions 90° apart (thesis §2.4.1).

        Acquisitions in order: (a) Pitot scan at s, (b) hot-wires at s-5°, (c) Pitot at s-22.5°,
        (d) hot-wires at s-27.5°, for s = 0, 90, 180, 270 (+ the run's screen angle).
        """
        row = ctx.row
        ccfg = self.s["calibration"]
        speed_rpm = float(row["rotor_speed_rpm"])
        u_w = speed_rpm / 60.0 * 2 * np.pi * self.rig["nominal"]["mean_radius_m"]
        base = float(row["screen_angle_deg"])
        op = self.steady_state(row)                       # solved at the base angle, fields rotated from it
        n_rec = int(round(ccfg["record_s"] * self.daq_rate))
        files, sequence = [], []
        scan_k = hw_k = 0
        clock = 30.0
        for pos in range(4):
            s = base + 90.0 * pos
            for step, angle, instrument in (("a", s, "scanivalve"), ("b", s - 5.0, "hotwire"), ("c", s - 22.5, "scanivalve"), ("d", s - 27.5, "hotwire")):
                fields = self._steady_fields(op, angle, base)
                if instrument == "scanivalve":
                    name = f"scanivalve_{scan_k}.txt"
                    self._scan(ctx, fields, angle, u_w, run_dir / name)
                    files.append({"file": name, "instrument": "scanivalve", "screen_angle_deg": angle})
                    scan_k += 1
                else:
                    name = f"hotwire_{hw_k}.h5"
                    n_sim = n_rec * self.decim + 200 * self.decim
                    phi = np.broadcast_to(fields["flow"](self.theta_s), (n_sim, 16)).copy()
                    phi += ccfg["turbulence_rms"] * ctx.rng.standard_normal(phi.shape) * phi
                    speed = np.full(n_sim, u_w)
                    files.append(self._hotwire_record(ctx, run_dir / name, phi, speed, 200, n_rec, throttle=self._throttle_position(op.throttle_constant),
                                                      screen_angle_deg=angle, daq_t0=clock, trigger_id=hw_k + 1))
                    hw_k += 1
                    clock += n_sim / self.fs + 20.0
                sequence.append({"step": f"{pos + 1}{step}", "file": name, "screen_angle_deg": angle})
        for entry, seq in zip(files, sequence):
            entry["step"] = seq["step"]
        truth = {"pitot_velocity": {"description": "true velocity at each hot-wire during each hot-wire record, m/s"}}
        for entry in files:
            if entry["instrument"] == "hotwire":
                fields = self._steady_fields(op, entry["screen_angle_deg"], base)
                truth["pitot_velocity"][entry["file"].replace(".h5", "")] = (u_w * fields["flow"](self.theta_s), "m/s")
        extra = {"rotor_speed_rpm": speed_rpm, "mean_flow": float(row["mean_flow"]), "sequence": sequence}
        return files, truth, extra

    # ------------------------------------------------------------------ steady scans
    def _steady(self, ctx, run_dir):
        """Speed-line point (one scan + a short hot-wire record) or a profile map (scans at screen angles)."""
        row = ctx.row
        base = float(row["screen_angle_deg"])
        op = self.steady_state(row)
        u_w = float(self.rig["nominal"]["wheel_speed_m_s"])
        step = float(row["screen_step_deg"]) if np.isfinite(row["screen_step_deg"]) else 0.0
        files = []
        if step > 0:
            angles = base + step * np.arange(int(round(360.0 / step)))
            for k, a in enumerate(angles):
                self._scan(ctx, self._steady_fields(op, a, base), float(a), u_w, run_dir / f"scanivalve_{k}.txt")
                files.append({"file": f"scanivalve_{k}.txt", "instrument": "scanivalve", "screen_angle_deg": float(a)})
        else:
            self._scan(ctx, self._steady_fields(op, base, base), base, u_w, run_dir / "scanivalve.txt")
            files.append({"file": "scanivalve.txt", "instrument": "scanivalve", "screen_angle_deg": base})
            n_rec = int(round(float(row["duration_s"]) * self.daq_rate))
            n_sim = (n_rec + 200) * self.decim
            phi = np.broadcast_to(self._steady_fields(op, base, base)["flow"](self.theta_s), (n_sim, 16)).copy()
            phi += self.s["calibration"]["turbulence_rms"] * ctx.rng.standard_normal(phi.shape) * phi
            files.append(self._hotwire_record(ctx, run_dir / "hotwire.h5", phi, np.full(n_sim, u_w), 200, n_rec,
                                              throttle=self._throttle_position(op.throttle_constant), screen_angle_deg=base,
                                              daq_t0=30.0, trigger_id=1))
        truth = {"steady": {"mean_flow": (op.mean_flow, "1"), "phi_coefficients": (op.phi, "1"),
                            "plenum_pressure": (op.plenum_pressure, "rho u_w^2"), "throttle_constant": (op.throttle_constant, "1"),
                            "pressure_rise_area": (op.pressure_rise("area"), "rho u_w^2"),
                            "pressure_rise_mass": (op.pressure_rise("mass"), "rho u_w^2"),
                            "flow_at_hotwires": (self._steady_fields(op, base, base)["flow"](self.theta_s), "1")}}
        return files, truth, {"mean_flow": op.mean_flow, "pressure_rise_area": op.pressure_rise("area")}

    # ------------------------------------------------------------------ noise / forced / closed loop
    def _process_noise(self, rng, n_sim, m):
        pc = self.s["process_noise"]
        f_min = pc["f_min_rotor"] * self.rig.rotor_frequency_hz
        W = one_over_f_noise(rng, n_sim, m + 1, self.fs, f_min)
        hidx = fourier.harmonic_index(self.N)
        W[:, :m] *= pc["p_t1_rms"] * np.exp(-pc["harmonic_decay"] * hidx)[None, :]
        W[:, m] *= pc["p_s6_rms"]
        return W

    def _excitation(self, row, t):
        """Commanded excitation at the vanes (n, 12), degrees, at times ``t`` (s)."""
        if row["kind"] != "forced":
            return np.zeros((t.size, 12))
        q = int(row["excitation_harmonic"])
        f = float(row["excitation_frequency"]) * self.rig.rotor_frequency_hz
        amp = float(row["excitation_amplitude_deg"])
        sign = {"counter": 1.0, "co": -1.0, "none": -1.0}[row["excitation_direction"]]
        # counter-rotating: cos(q theta + w t) (complex harmonic ~ e^{-i w t}); co-rotating: cos(q theta - w t)
        return amp * np.cos(q * self.theta_a[None, :] + sign * 2 * np.pi * f * t[:, None])

    def _dynamic(self, ctx, run_dir):
        row, rng = ctx.row, ctx.rng
        op, lin = self.operating_point(row)
        N, m = self.N, fourier.n_coefficients(self.N)
        settle = float(row["settle_s"]) if np.isfinite(row["settle_s"]) else 0.0
        n_pre = int(round(self.s["preroll_s"] * self.daq_rate))
        n_rec = int(round(float(row["duration_s"]) * self.daq_rate))
        n_settle = int(round(settle * self.daq_rate))
        n_ctrl = n_pre + n_settle + n_rec + int(0.1 * self.daq_rate)
        n_sim = n_ctrl * self.decim
        t = np.arange(n_sim) / self.fs
        tau = t / self.ts
        servo = Servo.from_rig(self.rig, rng, self.fs)
        Mv = vane_coefficient_matrix(self.rig.vane_angles_deg, N, self.rig["agvs"]["spacing_deg"])
        W = self._process_noise(rng, n_sim, m)
        S = fourier.synthesis_matrix(N, self.theta_s)
        plant = ModalPlant(lin.A, np.hstack([lin.Bz, lin.G]), lin.C, np.hstack([lin.Dz, np.zeros((m, m + 1))]), self.h)
        # excitation / reference at the control rate (held between control samples)
        t_ctrl = np.arange(n_ctrl) / self.daq_rate
        t_exc = t_ctrl - (n_pre / self.daq_rate)
        reference = self._excitation(row, t_exc) * (t_exc >= 0)[:, None]
        controller = row["controller"]
        dist_1rev, modulation = self._disturbance_terms(row, rng, tau)
        meas_extra = None
        truth_ctrl = {}
        truth_nl = {}
        if controller == "none":
            commands = servo.saturate(reference)
            cmd_sim = np.repeat(commands, self.decim, axis=0)
            vanes = servo.run(cmd_sim)                   # degrees, (n_sim, 12)
            gamma = np.deg2rad(vanes) @ Mv.T             # (n_sim, m)
            if self.second_order(row):
                Y, truth_nl = self._forced_open_loop(row, op, lin, gamma, W, n_pre + n_settle)
            else:
                Y = plant.simulate([gamma, W])           # flow coefficients at x_m, (n_sim, m)
        else:
            commands, Y, vanes, truth_ctrl = self._closed_loop(lin, servo, Mv, S, W, reference, dist_1rev, controller, rng, row)
        dphi = Y @ S.T
        dphi = dphi * modulation + dist_1rev
        phi_s = self._steady_fields(op, float(row["screen_angle_deg"]), float(row["screen_angle_deg"]))["flow"](self.theta_s)
        f_r = self.rig.rotor_frequency_hz
        u_w0 = float(self.rig["nominal"]["wheel_speed_m_s"])
        jitter = self.rig["rotor_pickup"]["speed_jitter_fraction"] * one_over_f_noise(rng, n_sim, 1, self.fs, 0.01 * f_r)[:, 0]
        speed = u_w0 * (1 + jitter)
        daq_t0 = float(np.round(rng.uniform(10.0, 100.0) * self.daq_rate) / self.daq_rate)
        rec0 = n_pre + n_settle
        trigger_id = int(rng.integers(1, 10**6))
        files = [self._hotwire_record(ctx, run_dir / "hotwire.h5", phi_s[None, :] + dphi, speed, rec0, n_rec,
                                      throttle=self._throttle_position(op.throttle_constant), screen_angle_deg=float(row["screen_angle_deg"]),
                                      daq_t0=daq_t0, trigger_id=trigger_id)]
        clock = self._agv_log(ctx, run_dir / "agv.h5", vanes, commands, reference if controller != "none" else None,
                              rec0, n_rec, daq_t0, trigger_id)
        files.append({"file": "agv.h5", "instrument": "agv"})
        # ---- truth
        modes = lin.modes()
        first = next((md for md in modes if md.number == 1), lin.least_stable())
        omega_grid = np.linspace(-3.0, 3.0, 601)
        G = self._complex_tf(plant, omega_grid, m)
        truth = {
            "operating_point": {"mean_flow": (op.mean_flow, "1"), "throttle_constant": (op.throttle_constant, "1"),
                                "phi_coefficients": (op.phi, "1"), "flow_at_hotwires": (phi_s, "1")},
            "model": {"A": (lin.A, "1/tau"), "Bz": (lin.Bz, "1/(tau rad)"), "C": (lin.C, "1"), "Dz": (lin.Dz, "1/rad"),
                      "G": (lin.G, "1"), "eigenvalues": (lin.eigenvalues(), "omega_r"),
                      "first_mode_eigenvalue": (complex(first.eigenvalue), "omega_r"),
                      "first_mode_frequency": (float(first.frequency), "omega_r"),
                      "least_stable_eigenvalue": (complex(lin.least_stable().eigenvalue), "omega_r"),
                      "tf_frequencies": (omega_grid, "omega_r"), "tf_g_pq": (G, "1/rad"),
                      "mode_frequencies": (np.array([md.frequency for md in modes if 0 <= md.number <= 3]), "omega_r")},
            "instruments": {"servo_omega_n": (servo.omega_n, "rad/s"), "servo_damping": (servo.damping, "1"),
                            "bessel_analog_b": (bessel_analog()[0], "s-domain, rad/s"), "bessel_analog_a": (bessel_analog()[1], "s-domain, rad/s"),
                            "vane_coefficient_matrix": (Mv, "1"), "agv_clock_offset": (clock["offset"], "s"),
                            "agv_clock_drift": (clock["drift"], "1"),
                            "modulation_epsilon": (float(self.s["modulation"]["epsilon"]), "1"),
                            "once_per_rev_amplitudes": (self._once_per_rev_amplitudes(row), "1")},
            "record": {"daq_start": (daq_t0 + rec0 / self.daq_rate, "s"), "n_samples": (n_rec, "1")},
        }
        if truth_ctrl:
            truth["controller"] = truth_ctrl
        if truth_nl:
            truth["nonlinearity"] = truth_nl
        if float(row["distortion_magnitude"]) == 0:
            # the uniform-flow parameters of thesis Eq. E.1 of the compressor actually simulated (App. E truth)
            from analysis.model.parameters import nominal_parameters

            xi, _ = nominal_parameters(op.compressor, op.mean_flow)
            truth["uniform_flow_parameters"] = {k: (float(v), "1") for k, v in xi.items()}
        if row["kind"] == "forced":
            w = float(row["excitation_frequency"]) * (1.0 if row["excitation_direction"] == "co" else -1.0)
            truth["excitation"] = {"signed_frequency": (w, "omega_r"), "g_pq": (lin.transfer_function([w])[:, :, 0], "1/rad")}
        extra = {"mean_flow": op.mean_flow, "first_mode_frequency": float(first.frequency),
                 "least_stable_eigenvalue": [float(lin.least_stable().eigenvalue.real), float(lin.least_stable().eigenvalue.imag)],
                 "controller": controller, "rig_variant": str(row.get("rig_variant", "nominal"))}
        if "uniform_flow_parameters" in truth:
            extra["uniform_flow_parameters"] = {k: v[0] for k, v in truth["uniform_flow_parameters"].items()}
        return files, truth, extra

    def second_order(self, row) -> bool:
        """True if the run's dynamics carry Eq. 5.10's second-order term of psi: an open-loop forced run of a
        campaign listed in ``simulation.forced_second_order``."""
        return (row["kind"] == "forced" and row["controller"] == "none"
                and self.campaign in (self.s.get("forced_second_order") or []))

    def _forced_open_loop(self, row, op, lin, gamma, W, rec0):
        """An open-loop forced run with the second-order term of psi (thesis Eq. 5.10, §5.4).

        The linear z-form (exact for the held vane and noise inputs, :class:`ModalPlant`) gives the flow at x_m
        and the compressor-face flow ``dphi^(3) = z[:m] + E[:m] gamma``; the pressure rise beyond its
        linearization, ``1/2 psi'' dphi^2`` for the quadratic ``psi`` (the stall model's stalled characteristic,
        :class:`analysis.rig.dynamics.PsiResidual`, with the run's compressor), drives the correction state
        stepped on top (:func:`analysis.rig.dynamics.residual_correction`); the two add.

        A run whose face flow enters the stalled branch (``phi < stall_model.phi_branch`` anywhere on the
        annulus: the perturbation has left the basin of the operating point, the compressor stalls) is an
        error: a forced run is a transfer-function measurement about a stable point; lower its amplitude
        (the forced set's ``max_response``).

        Parameters
        ----------
        row : dict
            The run-sheet row (for messages).
        op, lin : the run's steady state and linear model
        gamma : ndarray, shape (n_sim, 2N+1)
            AGV deflection coefficients (rad) at the simulation rate.
        W : ndarray, shape (n_sim, 2N+2)
            Process noise (``dp_t1`` coefficients, ``dp_s6``).
        rec0 : int
            First DAQ sample of the record (for the truth's record statistics).

        Returns
        -------
        Y : ndarray, shape (n_sim, 2N+1)
            Flow coefficients at x_m.
        truth : dict
            Truth group ``nonlinearity``: the term's curvature ``psi''``, the record's peak face-flow
            perturbation ``max |dphi^(3)(theta, t)|`` and the mean-flow shift the term causes.
        """
        m = lin.C.shape[0]
        n = lin.A.shape[0]
        face_C = np.eye(m, n)
        face_D = np.hstack([lin.E[:m], np.zeros((m, m + 1))])
        plant = ModalPlant(lin.A, np.hstack([lin.Bz, lin.G]), np.vstack([lin.C, face_C]),
                           np.vstack([np.hstack([lin.Dz, np.zeros((m, m + 1))]), face_D]), self.h)
        out = plant.simulate([gamma, W])
        sc = self.s["stall_model"]
        comp = op.compressor
        residual = self.psi_residual(comp)
        base = residual.about(op.flow_at)
        hint = f"run {row['run_id']}: forced at phi = {op.mean_flow:.4f} with the second-order term of psi"
        try:
            Z = residual_correction(lin.A, lin.G[:, :m], out[:, m:], residual, base, self.h)
        except FloatingPointError as exc:
            raise FloatingPointError(f"{hint}: {exc} (stalled); lower its excitation amplitude (forced set max_response)") from None
        Y = out[:, :m] + Z @ lin.C.T
        face = out[:, m:] + Z[:, :m]
        flow = base[0][:, None] + residual.S @ face.T                  # face flow on the grid, (n_grid, n_sim)
        if flow.min() < sc["phi_branch"]:
            j = int(np.argmax(flow.min(axis=0) < sc["phi_branch"]))
            raise FloatingPointError(f"{hint}: the face flow fell to {flow.min():.3f} < phi_branch = {sc['phi_branch']} "
                                     f"(stalled) {(j - rec0 * self.decim) / self.fs:+.2f} s from the record start; "
                                     f"excitation {row['excitation_amplitude_deg']} deg: lower it (forced set max_response)")
        k0 = rec0 * self.decim
        peak = float(np.abs(flow[:, k0:] - base[0][:, None]).max())
        return Y, {"second_order_psi": (1, "1"),
                   "psi_curvature": (float(np.polyval(np.polyder(comp.psi_coeffs, 2), op.mean_flow)), "1"),
                   "face_peak_perturbation": (peak, "1"),
                   "mean_flow_shift": (float(Z[k0:, 0].mean()), "1")}

    def psi_residual(self, compressor, *, taylor: bool = True) -> PsiResidual:
        """Eq. 5.10's residual pressure rise (:class:`analysis.rig.dynamics.PsiResidual`) of ``compressor`` with the
        stalled characteristic of ``simulation.stall_model``, on 64 angles; ``taylor`` as in ``PsiResidual``."""
        sc = self.s["stall_model"]
        char = StalledCharacteristic(tuple(compressor.psi_coeffs), sc["phi_branch"], sc["phi_valley"], sc["psi_valley"],
                                     sc["reverse_curvature"])
        return PsiResidual(compressor, char, self.N, taylor=taylor)

    @staticmethod
    def _complex_tf(plant, omega, m, harmonics=(0, 1, 2, 3)):
        """Model complex-harmonic TFs g_pq (4, 4, n_freq) from the modal form (inputs = AGV coefficients)."""
        top = max(harmonics)
        idx = np.arange(fourier.n_coefficients(top))
        Greal = plant.transfer_function(omega, outputs=idx, inputs=idx)
        return fourier.complex_transfer_matrix(Greal, harmonics, harmonics)

    def _once_per_rev_amplitudes(self, row):
        c = self.s["once_per_rev"]
        return np.asarray(c["uniform"]) + float(row["distortion_magnitude"]) * np.asarray(c["per_dynamic_head"])

    def _disturbance_terms(self, row, rng, tau):
        """Once-per-revolution additive pattern and the rotor-locked modulation factor, each (n, 16)."""
        amp = self._once_per_rev_amplitudes(row)
        phase = rng.uniform(0, 2 * np.pi, 4)
        c, s = np.cos(tau), np.sin(tau)
        d = np.zeros((tau.size, 16))
        for n in range(4):
            # complex harmonic a e^{i(tau + phase)} -> f(theta) = Re(a e^{i(tau + phase)} e^{-i n theta})
            #   = a [cos(tau + phase) cos(n theta) + sin(tau + phase) sin(n theta)]
            cn, sn = np.cos(n * self.theta_s - phase[n]), np.sin(n * self.theta_s - phase[n])
            d += amp[n] * (np.outer(c, cn) + np.outer(s, sn))
        eps = float(self.s["modulation"]["epsilon"])
        phase_m = rng.uniform(0, 2 * np.pi)
        # 1 + eps cos(theta - tau - phase_m)
        modulation = 1.0 + eps * (np.outer(c, np.cos(self.theta_s - phase_m)) + np.outer(s, np.sin(self.theta_s - phase_m)))
        return d, modulation

    def controller(self, name: str, row: dict | None = None):
        """The controller ``name`` between the 16 hot-wires and the 12 vanes, from :mod:`analysis.control`.

        Table 5.1 names (the rig file's ``control.controllers``) give the constant gain ``K'`` (Eq. 5.6) as a
        controller without states (``HF-8``, ``DF-8``: the same on every other hot-wire, Table 5.2); ``LQG`` gives the rig's LQG design (§5.2.1, the rig file's ``control.lqg``)
        for the run's distortion at its nominal screen position (a turned screen is the offset of Fig. 5.2),
        discretized at the control rate, designed once per distortion and simulator.

        Returns
        -------
        ctrl : analysis.control.loop.DiscreteController on sensors: ``Ak`` (nk, nk), ``Bk`` (nk, 16),
            ``Ck`` (12, nk), ``Dk`` (12, 16); radians per flow coefficient, one step = one control period
        truth : dict, the controller's truth group (matrices, design summary)
        """
        from analysis.control.loop import DiscreteController

        if name == "LQG":
            if row is None:
                raise ValueError("controller 'LQG' is designed for a run's distortion: pass the run-sheet row")
            key = (str(row["distortion"]), float(row["distortion_magnitude"]), float(row["distortion_extent_deg"]))
            if key not in self._lqg:
                from analysis.control.lqg import design_rig_lqg

                try:
                    self._lqg[key] = design_rig_lqg(self.rig, self.model, self.comp, self.distortion(row, 0.0), key[0])
                except ValueError as exc:
                    raise ValueError(f"run {row['run_id']}: controller 'LQG': {exc}") from None
            des = self._lqg[key]
            ctrl = des.controller.on_sensors(self.rig.hotwire_angles_deg, self.rig.vane_angles_deg)
            summary = des.summary()
            truth = {"name": name, "Ak": (ctrl.Ak, "1"), "Bk": (ctrl.Bk, "rad per flow coefficient"),
                     "Ck": (ctrl.Ck, "1"), "Dk": (ctrl.Dk, "rad per flow coefficient"),
                     "controller_states": (ctrl.n_states, "1"),
                     "design_slope_factor": (summary["slope_factor"], "1"),
                     "design_flow": (summary["design_flow"], "1"),
                     "kalman_bandwidth": (summary["kalman_bandwidth_omega_r"], "omega_r")}
            return ctrl, truth
        base, wires = (name[:-2], 8) if name.endswith("-8") else (name, 16)
        K, Kp = controller_matrices(base, self.rig)
        if wires == 8:
            # HF-8 / DF-8 (Table 5.2): every other hot-wire at x_m (0, 45, ... deg), the others unused
            from analysis.control.controllers import k_prime

            used = np.arange(0, self.theta_s.size, 2)
            Kp = np.zeros_like(Kp)
            Kp[:, used] = k_prime(K, np.asarray(self.rig.hotwire_angles_deg)[used], self.rig.vane_angles_deg,
                                  name=f"{name} (every other hot-wire)")
        ns, nv = Kp.shape[1], Kp.shape[0]
        ctrl = DiscreteController(np.zeros((0, 0)), np.zeros((0, ns)), np.zeros((nv, 0)), Kp, name)
        return ctrl, {"name": name, "K": (K, "rad per flow coefficient"), "K_prime": (Kp, "rad per flow coefficient"),
                      "hotwires_used": (wires, "1")}

    def _loop_system(self, lin, servo, Mv, S):
        """The continuous augmented system servo -> 12 vanes -> AGV coefficients -> model -> 16 sensors -> Bessel
        filters, in nondimensional time.

        State ``[servos (2 n_v), plant z (n), filters (n_f n_s)]``; inputs ``[commands (n_v, deg), w (m + 1)]``
        (``w`` = the model's ``G`` inputs: inlet total pressure coefficients and plenum). Outputs: ``Cy`` the
        filtered sensors (n_s), ``Cout`` the flow coefficients at x_m (m), ``Cface`` the compressor-face flow
        ``dphi^(3) = z[:m] + E[:m] g`` (m), ``Cvane`` the vane deflections (n_v, deg).
        """
        nv = Mv.shape[1]
        As = np.zeros((2 * nv, 2 * nv))
        Bs = np.zeros((2 * nv, nv))
        Cs = np.zeros((nv, 2 * nv))
        for k in range(nv):
            w = servo.omega_n[k] * self.ts               # rad per unit tau
            As[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [[0, 1], [-w * w, -2 * servo.damping * w]]
            Bs[2 * k + 1, k] = w * w
            Cs[k, 2 * k] = 1.0                           # vane deflection, degrees
        b, a = bessel_analog()
        Af, Bf, Cf, _ = scipy.signal.tf2ss(b, a)
        Af, Bf = Af * self.ts, Bf * self.ts
        nf, ns, n, m = Af.shape[0], S.shape[0], lin.A.shape[0], lin.C.shape[0]
        Ain = Mv @ Cs * (np.pi / 180.0)                 # servo states -> AGV coefficients (rad)
        N_aug = 2 * nv + n + nf * ns
        i_s, i_p, i_f = slice(0, 2 * nv), slice(2 * nv, 2 * nv + n), slice(2 * nv + n, None)
        A = np.zeros((N_aug, N_aug))
        A[i_s, i_s] = As
        A[i_p, i_s] = lin.Bz @ Ain
        A[i_p, i_p] = lin.A
        A[i_f, i_s] = np.kron(S @ lin.Dz @ Ain, Bf)
        A[i_f, i_p] = np.kron(S @ lin.C, Bf)
        A[i_f, i_f] = np.kron(np.eye(ns), Af)
        B = np.zeros((N_aug, nv + lin.G.shape[1]))
        B[i_s, :nv] = Bs
        B[i_p, nv:] = lin.G
        Cy = np.zeros((ns, N_aug))
        Cy[:, i_f] = np.kron(np.eye(ns), Cf)
        Cout = np.zeros((m, N_aug))
        Cout[:, i_s] = lin.Dz @ Ain
        Cout[:, i_p] = lin.C
        Cface = np.zeros((m, N_aug))
        Cface[:, i_s] = lin.E[:m] @ Ain
        Cface[:, 2 * nv : 2 * nv + m] = np.eye(m)
        Cvane = np.zeros((nv, N_aug))
        Cvane[:, i_s] = Cs
        return {"A": A, "B": B, "Cy": Cy, "Cout": Cout, "Cface": Cface, "Cvane": Cvane, "nv": nv}

    def _sampled_loop_eigenvalues(self, Phi, Gc, ctrl, Cy):
        """Continuous-time equivalent eigenvalues (omega_r) of the sampled loop: hold over one control period
        (``decim`` simulation steps), one sample of computation delay, the controller's own states."""
        PhiT, GamT = Phi.copy(), Gc.copy()
        for _ in range(self.decim - 1):
            GamT = Phi @ GamT + Gc
            PhiT = Phi @ PhiT
        N, nv, nk = Phi.shape[0], Gc.shape[1], ctrl.n_states
        Z = np.zeros((N + nv + nk, N + nv + nk))
        Z[:N, :N] = PhiT
        Z[:N, N : N + nv] = GamT
        Z[N : N + nv, :N] = np.rad2deg(ctrl.Dk) @ Cy
        Z[N : N + nv, N + nv :] = np.rad2deg(ctrl.Ck)
        Z[N + nv :, :N] = ctrl.Bk @ Cy
        Z[N + nv :, N + nv :] = ctrl.Ak
        z = np.linalg.eigvals(Z)
        lam = np.log(z.astype(complex)) / (self.decim * self.h)
        return z, lam[np.argsort(-lam.real)]

    def _controller_view(self, dist_1rev, rng, n_ctrl):
        """Additive terms the control computer also sees (white measurement noise, once-per-rev), filtered by
        the anti-alias filters and sampled at the control rate; (n_ctrl, 16)."""
        extra = dist_1rev + self.s["measurement_noise"]["white_rms"] * rng.standard_normal(dist_1rev.shape)
        return scipy.signal.sosfilt(self.sos, extra, axis=0)[:: self.decim][:n_ctrl]

    def _closed_loop(self, lin, servo, Mv, S, W, reference, dist_1rev, controller, rng, row=None):
        """Closed loop with a controller of :meth:`controller`, one control sample of delay, ±15° limit.

        The augmented continuous system (:meth:`_loop_system`) is discretized exactly at the simulation step
        and stepped sample by sample (the open-loop plant may be unstable, so the loop cannot be superposed on
        a free response); the control computer samples the filtered sensors (plus the filtered measurement
        noise and the once-per-rev disturbance) at 500 Hz, steps its own states (LQG) and updates the vane
        commands one sample later.

        Returns
        -------
        commands (n_ctrl, 12) deg, Y (n_sim, 2N+1) flow coefficients at x_m, vanes (n_sim, 12) deg, truth dict
        """
        ctrl, truth = self.controller(controller, row)
        n_ctrl = reference.shape[0]
        n_sim = W.shape[0]
        L = self._loop_system(lin, servo, Mv, S)
        nv, Cy = L["nv"], L["Cy"]
        Phi, Gam = lifted(L["A"], L["B"], self.h)
        Gc, Gw = Gam[:, :nv], Gam[:, nv:]
        extra = self._controller_view(dist_1rev, rng, n_ctrl)
        Kp_deg = np.rad2deg(ctrl.Dk)
        KpCy = Kp_deg @ Cy
        Ak, Bk, Ck_deg = ctrl.Ak, ctrl.Bk, np.rad2deg(ctrl.Ck)
        dynamic = ctrl.n_states > 0
        xk = np.zeros(ctrl.n_states)
        GW = W @ Gw.T                                    # (n_sim, N_aug) process-noise forcing per step
        X = np.empty((n_sim, Phi.shape[0]))
        commands = np.zeros((n_ctrl, nv))
        lim = servo.limit_deg
        x = np.zeros(Phi.shape[0])
        c = np.clip(reference[0], -lim, lim)
        nxt = c
        for j in range(n_sim):
            X[j] = x
            if j % self.decim == 0:
                k = j // self.decim
                c = nxt
                commands[k] = c
                u = KpCy @ x + Kp_deg @ extra[k]         # computed from sample k, applied at k + 1
                if dynamic:
                    y = Cy @ x + extra[k]
                    u = u + Ck_deg @ xk
                    xk = Ak @ xk + Bk @ y
                nxt = np.clip(u + reference[min(k + 1, n_ctrl - 1)], -lim, lim)
            x = Phi @ x + Gc @ c + GW[j]
            if not np.isfinite(x[0]):
                raise FloatingPointError(f"closed loop diverged at step {j}")
        Y = X @ L["Cout"].T
        vanes = X @ L["Cvane"].T
        zcl, lam = self._sampled_loop_eigenvalues(Phi, Gc, ctrl, Cy)
        truth.update({"computational_delay_samples": (1, "1"), "control_rate": (self.daq_rate, "Hz"),
                      "closed_loop_max_abs_z": (float(np.abs(zcl).max()), "1"),
                      "closed_loop_eigenvalues": (lam[:20], "omega_r"),
                      "saturated_fraction": (float(np.mean(np.abs(commands) >= lim - 1e-9)), "1")})
        return commands, Y, vanes, truth

    def _agv_log(self, ctx, path, vanes, commands, reference, rec0, n_rec, daq_t0, trigger_id):
        """Write the AGV log: encoders sampled at 2 kHz on the controllers' clock, covering the record."""
        rng = ctx.rng
        a = self.rig["agvs"]
        offset = float(rng.uniform(a["clock_offset_s"]["low"], a["clock_offset_s"]["high"]))
        drift = float(rng.uniform(a["clock_drift_ppm"]["low"], a["clock_drift_ppm"]["high"]) * 1e-6)
        rate = float(a["controller_rate_hz"])
        # DAQ time of the record start; the controllers log from 50 ms before to 50 ms after
        t_rec = daq_t0 + rec0 / self.daq_rate
        t_end = t_rec + n_rec / self.daq_rate
        c_start = np.ceil(((t_rec - 0.05) * (1 + drift) + offset) * rate) / rate
        n = int(np.floor((((t_end + 0.05) * (1 + drift) + offset) - c_start) * rate))
        t_c = c_start + np.arange(n) / rate
        t_daq = (t_c - offset) / (1 + drift)
        t_sim = t_daq - daq_t0                           # seconds since simulation start
        ts = np.arange(vanes.shape[0]) / self.fs
        defl = np.stack([np.interp(t_sim, ts, vanes[:, k]) for k in range(vanes.shape[1])], axis=1)
        counts = np.round(defl * a["encoder_counts_per_rev"] / 360.0).astype(np.int32)
        tc = np.arange(commands.shape[0]) / self.daq_rate
        idx = np.clip(np.floor(t_sim * self.daq_rate + 1e-9).astype(int), 0, commands.shape[0] - 1)
        cmd = commands[idx]
        ref = None if reference is None else reference[idx]
        trig_c = np.ceil((t_rec * (1 + drift) + offset) * rate) / rate   # latched at the next controller tick
        formats.write_agv_log(path, encoder_counts=counts, commanded_deg=cmd, vane_angles_deg=self.rig.vane_angles_deg,
                              starting_time=float(c_start), trigger_time=float(trig_c), trigger_id=trigger_id,
                              session_start_time=ctx.start_time.isoformat(), reference_deg=ref,
                              attrs={"run_id": ctx.row["run_id"], "campaign": self.campaign,
                                     "instrument": "12 DMC 430 servo controllers, 4096-count encoders"})
        del tc
        return {"offset": offset, "drift": drift}

    # ------------------------------------------------------------------ stall inception
    def _stall(self, ctx, run_dir):
        """Throttle closing slowly through the stall point; nonlinear harmonic model (see module doc)."""
        row, rng = ctx.row, ctx.rng
        sc = self.s["stall_model"]
        N, m = self.N, fourier.n_coefficients(self.N)
        comp, dist = self.compressor_for(row), self.distortion(row)
        sp = self.model.stall_point(comp, dist)
        phi0, phi1 = float(row["mean_flow"]), float(row["end_flow"])
        settle = float(row["settle_s"]) if np.isfinite(row["settle_s"]) else 0.0
        ramp = float(row["duration_s"])
        grid = np.arange(phi0 + sc["grid_step"], phi1 - sc["grid_step"], -sc["grid_step"])
        solver = self.model.solver(comp, dist)
        residual = self.psi_residual(comp, taylor=False)
        n_pre = int(round(self.s["preroll_s"] * self.fs))
        n_max = n_pre + int(round((settle + ramp) * self.fs))
        n_post = int(round(sc["post_stall_s"] * self.fs))
        if row["controller"] != "none":
            W = self._process_noise(rng, n_max, m)
            cl = self._stall_closed_loop(row, rng, solver, grid, W, residual, (phi0, phi1, settle, ramp, n_pre, n_post))
            Y, target, j_of, stall_k, n_end, ops, (dist_1rev, modulation), truth_ctrl = cl
        else:
            Y, target, j_of, stall_k, n_end, ops, truth_ctrl = self._stall_open_loop(
                row, rng, solver, grid, residual, (phi0, phi1, settle, ramp, n_pre, n_post), n_max, m)
            dist_1rev = None
        n_sim = (n_end // self.decim) * self.decim
        Y, target, j_of = Y[:n_sim], target[:n_sim], j_of[:n_sim]
        t = np.arange(n_sim) / self.fs
        tau = t / self.ts
        S = fourier.synthesis_matrix(N, self.theta_s)
        phis_sensors = np.stack([op.flow_at(self.theta_s, self.rig.axial_station) for op in ops])  # (n_grid, 16)
        if dist_1rev is None:
            dist_1rev, modulation = self._disturbance_terms(row, rng, tau)
        else:
            dist_1rev, modulation = dist_1rev[:n_sim], modulation[:n_sim]
        phi_sensors = phis_sensors[j_of] + (Y @ S.T) * modulation + dist_1rev
        return self._stall_record(ctx, run_dir, sp, grid, Y, target, j_of, stall_k, n_pre, n_sim, ops, phis_sensors,
                                  phi_sensors, truth_ctrl, (phi0, phi1, settle, ramp))

    def _ramp(self, n_max, grid, ramp_spec):
        """Throttle ramp per simulation step: the flow set point (n_max,) and its grid index (n_max,): held at
        ``phi0`` over the preroll and ``settle``, then linear to ``phi1`` over ``ramp`` seconds."""
        phi0, phi1, settle, ramp, n_pre = ramp_spec[:5]
        t = (np.arange(n_max) - n_pre) / self.fs
        frac = np.where(t < settle, 0.0, np.minimum((t - settle) / ramp, 1.0))
        target = phi0 + frac * (phi1 - phi0)
        j_of = np.clip(np.rint((grid[0] - target) / self.s["stall_model"]["grid_step"]), 0, len(grid) - 1).astype(int)
        return target, j_of

    def _stall_open_loop(self, row, rng, solver, grid, residual, ramp_spec, n_max, m):
        """The open-loop nonlinear harmonic model along the throttle ramp (no vane input); the residual pressure
        rise (:class:`analysis.rig.dynamics.PsiResidual`) of the face flow forces the inlet total pressure."""
        n_pre, n_post = ramp_spec[4], ramp_spec[5]
        sc = self.s["stall_model"]
        models = []
        for phi in grid:
            lin = solver.linear(float(phi))
            op = lin.steady
            Phi, Gam = lifted(lin.A, lin.G, self.h)
            models.append((Phi, Gam, lin.C, residual.about(op.flow_at), op))
        W = self._process_noise(rng, n_max, m)
        x = np.zeros(lin.A.shape[0])
        Y = np.empty((n_max, m))
        target, j_of = self._ramp(n_max, grid, ramp_spec)
        stall_k = None
        n_end = n_max
        for k in range(n_max):
            t = (k - n_pre) / self.fs
            Phi, Gam, C, base, _ = models[j_of[k]]
            Y[k] = C @ x
            u = W[k].copy()
            u[:m] += residual(x[:m], base)
            x = Phi @ x + Gam @ u
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"run {row['run_id']}: nonlinear stall model diverged at t = {t:.3f} s")
            if stall_k is None and k > n_pre and x[0] < -sc["detect_drop"]:
                stall_k = k
                n_end = min(n_max, k + n_post)
            if k + 1 >= n_end:
                break
        return Y, target, j_of, stall_k, n_end, [mdl[4] for mdl in models], {}

    def _stall_closed_loop(self, row, rng, solver, grid, W, residual, ramp_spec):
        """The nonlinear harmonic model along the throttle ramp in closed loop with the run's controller.

        Per grid flow the augmented loop of :meth:`_loop_system` (servos, plant, anti-alias filters) is
        discretized exactly at the simulation step; the control computer runs at the control rate with one
        sample of delay and the ±15° limit, as in :meth:`_closed_loop`; the stalled characteristic's residual
        (beyond its tangent, Eq. 5.10 and the stalled branch) enters at the compressor face flow ``dphi^(3)``.

        Truth: the sampled linear loop's growth rate on the grid (with this run's servos) and the flow where
        it crosses zero (``linear_loop_stall_point``), the saturated fraction of the commands.
        """
        n_pre, n_post = ramp_spec[4], ramp_spec[5]
        sc = self.s["stall_model"]
        N, m = self.N, fourier.n_coefficients(self.N)
        n_max = W.shape[0]
        servo = Servo.from_rig(self.rig, rng, self.fs)
        Mv = vane_coefficient_matrix(self.rig.vane_angles_deg, N, self.rig["agvs"]["spacing_deg"])
        S = fourier.synthesis_matrix(N, self.theta_s)
        ctrl, truth = self.controller(str(row["controller"]), row)
        t = np.arange(n_max) / self.fs
        dist_1rev, modulation = self._disturbance_terms(row, rng, t / self.ts)
        n_ctrl = -(-n_max // self.decim)
        extra = self._controller_view(dist_1rev, rng, n_ctrl)
        models, ops = {}, {}

        def model(j):
            """The loop at grid flow ``j``, built when the ramp first reaches it (flows below the stall: never)."""
            if j not in models:
                lin = solver.linear(float(grid[j]))
                ops[j] = lin.steady
                L = self._loop_system(lin, servo, Mv, S)
                Phi, Gam = lifted(L["A"], L["B"], self.h)
                models[j] = (Phi, Gam[:, :nv], Gam[:, nv:], np.vstack([L["Cout"], L["Cface"]]), L["Cy"],
                             residual.about(lin.steady.flow_at))
            return models[j]

        nv = self.rig["agvs"]["count"]
        Kd, Ckd, Ak, Bk = np.rad2deg(ctrl.Dk), np.rad2deg(ctrl.Ck), ctrl.Ak, ctrl.Bk
        dynamic = ctrl.n_states > 0
        lim = servo.limit_deg
        x = np.zeros(model(0)[0].shape[0])
        xk = np.zeros(ctrl.n_states)
        c = np.zeros(nv)
        nxt = c
        commands = np.zeros((n_ctrl, nv))
        Y = np.empty((n_max, m))
        target, j_of = self._ramp(n_max, grid, ramp_spec)
        stall_k = None
        n_end = n_max
        for k in range(n_max):
            t_k = (k - n_pre) / self.fs
            Phi, Gc, Gw, Cof, Cy, base = model(j_of[k])
            if k % self.decim == 0:
                kc = k // self.decim
                c = nxt
                commands[kc] = c
                y = Cy @ x + extra[kc]
                u = Kd @ y
                if dynamic:
                    u = u + Ckd @ xk
                    xk = Ak @ xk + Bk @ y
                nxt = np.clip(u, -lim, lim)
            yo = Cof @ x
            Y[k] = yo[:m]
            w = W[k].copy()
            w[:m] += residual(yo[m:], base)
            x = Phi @ x + Gc @ c + Gw @ w
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"run {row['run_id']}: nonlinear closed-loop stall model diverged at t = {t_k:.3f} s")
            if stall_k is None and k > n_pre and yo[m] < -sc["detect_drop"]:
                stall_k = k
                n_end = min(n_max, k + n_post)
            if k + 1 >= n_end:
                break
        # the sampled linear loop's neutral flow: bisection on the grid flows the ramp reached, linear in between
        growth = {}

        def rate(j):
            if j not in growth:
                Phi, Gc, _, _, Cy = model(j)[:5]
                growth[j] = float(self._sampled_loop_eigenvalues(Phi, Gc, ctrl, Cy)[1][0].real)
            return growth[j]

        n_visited = max(models) + 1                      # grid flows the ramp reached
        lo, hi = 0, n_visited - 1
        while rate(hi) < 0 and hi < len(grid) - 1:        # stalled before the linear loop: look further down
            hi = min(len(grid) - 1, hi + 8)
        phi_lin = float("nan")
        if rate(lo) < 0 < rate(hi):
            while hi - lo > 1:
                mid = (lo + hi) // 2
                lo, hi = (mid, hi) if rate(mid) < 0 else (lo, mid)
            g0, g1 = growth[lo], growth[hi]
            phi_lin = float(grid[lo] + (grid[hi] - grid[lo]) * g0 / (g0 - g1))
        ops = [ops[j] for j in range(n_visited)]        # the ramp visits every grid flow down to the last it reached
        n_used = -(-n_end // self.decim)
        sat = np.abs(commands[:n_used]) >= lim - 1e-9
        k_pre = n_used if stall_k is None else stall_k // self.decim     # the pre-stall part of the record
        k_2s = max(0, k_pre - int(round(2.0 * self.daq_rate)))
        truth.update({"computational_delay_samples": (1, "1"), "control_rate": (self.daq_rate, "Hz"),
                      "grid_growth_rate": (np.array([[grid[j], growth[j]] for j in sorted(growth)]), "phi, omega_r"),
                      "linear_loop_stall_point": (phi_lin, "1"),
                      "saturated_fraction": (float(np.mean(sat)), "1"),
                      "saturated_fraction_2s_before_stall": (float(np.mean(sat[k_2s:k_pre])) if k_pre > k_2s else 0.0, "1"),
                      "max_abs_command_before_stall": (float(np.abs(commands[:k_pre]).max()) if k_pre else 0.0, "deg")})
        return Y, target, j_of, stall_k, n_end, ops, (dist_1rev, modulation), truth

    def _stall_record(self, ctx, run_dir, sp, grid, Y, target, j_of, stall_k, n_pre, n_sim, ops, phis_sensors,
                      phi_sensors, truth_ctrl, ramp_spec):
        """Write the stall run's hot-wire log; its truth and summary."""
        row = ctx.row
        sc = self.s["stall_model"]
        phi0, phi1, settle, ramp = ramp_spec
        u_w0 = float(self.rig["nominal"]["wheel_speed_m_s"])
        speed = np.full(n_sim, u_w0)
        rec0 = n_pre // self.decim
        n_rec = n_sim // self.decim - rec0
        throttle = self._throttle_position(np.array([op.throttle_constant for op in ops])[j_of])
        files = [self._hotwire_record(ctx, run_dir / "hotwire.h5", phi_sensors, speed, rec0, n_rec, throttle=throttle,
                                      screen_angle_deg=float(row["screen_angle_deg"]), daq_t0=30.0, trigger_id=1)]
        stalled = stall_k is not None
        t_stall = (stall_k - n_pre) / self.fs if stalled else float("nan")
        phi_at_stall = float(target[stall_k]) if stalled else float("nan")
        # the onset: last time the first-harmonic amplitude was below 3x its pre-ramp level
        truth = {"stall": {"model_stall_point": (sp.mean_flow, "1"), "model_stall_eigenvalue": (complex(sp.eigenvalue), "omega_r"),
                           "stalled": (int(stalled), "1"), "stall_time": (t_stall, "s since record start"),
                           "mean_flow_setpoint_at_stall": (phi_at_stall, "1"),
                           "setpoint": (target[:: self.decim][rec0:], "1"),
                           "face_mean_flow": (target[:: self.decim][rec0:] + Y[:: self.decim, 0][rec0:], "1"),
                           "ramp": ([phi0, phi1, settle, ramp], "phi, phi, s, s"),
                           "grid_mean_flow": (grid[: len(ops)], "1"), "grid_flow_at_hotwires": (phis_sensors, "1")},
                 "characteristic": {"phi_branch": (sc["phi_branch"], "1"), "phi_valley": (sc["phi_valley"], "1"),
                                    "psi_valley": (sc["psi_valley"], "1"), "reverse_curvature": (sc["reverse_curvature"], "1")}}
        extra = {"model_stall_point": sp.mean_flow, "stalled": stalled, "mean_flow_setpoint_at_stall": phi_at_stall,
                 "stall_time_s": t_stall, "controller": str(row["controller"])}
        if truth_ctrl:
            truth["controller"] = truth_ctrl
            extra["linear_loop_stall_point"] = truth_ctrl["linear_loop_stall_point"][0]
        return files, truth, extra
