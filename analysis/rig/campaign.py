"""The thesis's experimental programme as a run sheet (``config/campaigns/<campaign>.tsv``).

:func:`plan_campaign` turns a programme (``simulation.programmes.<campaign>`` in config/config.yaml) into
one row per run: hot-wire calibrations exactly as §2.4.1 (3 flows per distortion), steady Scanivalve
scans along speed lines and with the screen rotated (§4.1), unforced noise runs (~2400 revolutions,
§4.2.2), forced-response runs (one harmonic 0..3 and one frequency at a time, counter-rotating, 2° near
the first two modes and 5° elsewhere, whole periods in the integration time, avoiding 0.5, 1 and 2
omega_r, App. C.2) at phi_stall + 17 %, + 7 % and - 0.4 % (the last in closed loop), closed-loop
*reference sets* (``forced.reference_sets``: at each chosen frequency seven closed-loop runs, the reference
on harmonic 0 and on harmonics 1..3 counter- and co-rotating, run ids ``refset_<dist>_<offset>_<ctrl>_w<freq>_h<q><dir>``,
so that the MIMO indirect estimate G = G2 G1^-1 of Eqs. C.14-C.27 is solvable), closed-loop noise
runs with the Table 5.1 controllers, and stall-inception runs with a slowly closing throttle (§2.4.2), open
loop and (``closed_loop_stall``, run ids ``stall_<dist>_<controller>``) with each controller of Table 5.2.

Operating points are written as absolute flow coefficients computed from the model's stall point, so
the sheet is a plain committed text file that the workflow reads at parse time.
"""

from __future__ import annotations

import zlib

import numpy as np
import pandas as pd

from analysis.rigdata.formats import RUN_SHEET_COLUMNS
from analysis.rig.variants import NOMINAL, rig_compressor

__all__ = ["plan_campaign", "forced_frequencies", "excitation_amplitude", "capped_amplitude"]

AVOID = (0.5, 1.0, 2.0)


def forced_frequencies(nominal, rotor_hz: float, duration_s: float, avoid_width: float = 0.02) -> list[float]:
    """Excitation frequencies (rotor frequencies) with a whole number of periods in ``duration_s``.

    Each nominal frequency is rounded to ``k / duration_s`` Hz; those within ``avoid_width`` of 0.5, 1
    or 2 omega_r are moved one period count away (App. C.2).

    Parameters
    ----------
    nominal : iterable of float
        Wanted excitation frequencies, rotor frequencies ω_r.
    rotor_hz : float
        Rotor frequency, Hz.
    duration_s : float
        Integration time of the run, s.
    avoid_width : float
        Half-width of the avoided bands, ω_r.

    Returns
    -------
    list of float
        The frequencies, ω_r, rounded to 6 decimals, sorted, duplicates merged.
    """
    out = []
    for w in nominal:
        k = max(1, int(round(w * rotor_hz * duration_s)))
        for _ in range(100):
            f = k / duration_s / rotor_hz
            if all(abs(f - a) > avoid_width for a in AVOID):
                break
            k += 1 if f >= w else -1
        out.append(round(k / duration_s / rotor_hz, 6))
    return sorted(set(out))


def excitation_amplitude(frequency: float, mode_frequencies, near: float = 0.12) -> float:
    """2° within ``near`` omega_r of the first two modes, 5° elsewhere (App. C.2).

    Parameters
    ----------
    frequency : float
        Excitation frequency, ω_r.
    mode_frequencies : iterable of float
        Frequencies of the first two modes of the linear model, ω_r.
    near : float
        How near a mode counts as near, ω_r.

    Returns
    -------
    float
        Vane excitation amplitude, degrees.
    """
    return 2.0 if any(abs(frequency - m) < near for m in mode_frequencies) else 5.0


def capped_amplitude(amplitude_deg: float, gain: float, max_response: float | None) -> float:
    """The excitation amplitude (deg) reduced, if needed, so that ``gain * amplitude <= max_response``.

    Parameters
    ----------
    amplitude_deg : float
        The App. C.2 choice (:func:`excitation_amplitude`), degrees.
    gain : float
        Largest ``|g_pq|`` of the linear model over the outputs for the run's input harmonic and signed
        frequency(ies), flow coefficient per radian, at the compressor face (the sensors' ``g_pq`` times
        ``e^{-p x_m}``: the face perturbation is what the second-order term of psi sees).
    max_response : float or None
        Largest predicted face-flow response (None: no cap). Near stall, with the second-order term of psi, a
        larger perturbation leaves the operating point's basin (the run stalls).

    Returns
    -------
    float
        The amplitude, degrees (rounded to 0.001° when capped).
    """
    if max_response is None or not gain > 0:
        return float(amplitude_deg)
    return float(min(amplitude_deg, round(np.rad2deg(max_response / gain), 3)))


def _seed(run_id: str) -> int:
    return zlib.crc32(run_id.encode()) & 0x7FFFFFFF


def _pct(x: float) -> str:
    """Offset from the stall point in run ids: ``p17.0`` (+17 %), ``m0.4`` (-0.4 %)."""
    return f"{'p' if x >= 0 else 'm'}{abs(x):.1f}"


def plan_campaign(name: str, simulation: dict, model_cfg: dict, compressor, rig, *, log=print) -> pd.DataFrame:
    """Run sheet of campaign ``name``.

    The programme's sections in sheet order: calibrations (§2.4.1), steady scans (§4.1), noise runs (§4.2.2),
    forced sets and closed-loop reference sets (App. C.2), closed-loop noise runs (Table 5.1), open-loop stall
    ramps (§2.4.2) and closed-loop stall ramps (Table 5.2).

    Parameters
    ----------
    name : str
        Key of ``simulation['programmes']``.
    simulation : dict
        The ``simulation:`` section, validated (:func:`analysis.config.validate_config`; the programme's optional
        keys filled in from the schema): reads ``programmes``, ``calibration``, ``rig_variants`` and the harmonic
        counts (:func:`analysis.rig.runs.context.rig_model_settings`).
    model_cfg : dict
        The ``model:`` section: ``distortions`` (the run sheet's labels, magnitude in inlet dynamic heads and
        extent in degrees).
    compressor : analysis.model.Compressor
        The design compressor (stall points and linear models of the sheet).
    rig : analysis.rigdata.description.RigConfig
        The rig description (``nominal.rotor_speed_rpm``).
    log : callable
        ``log(message)`` for progress (the stall point of each distortion).

    Returns
    -------
    pandas.DataFrame
        One row per run, the columns of :data:`analysis.rigdata.formats.RUN_SHEET_COLUMNS`.
    """
    progs = simulation["programmes"]
    if name not in progs:
        raise ValueError(
            f"campaign {name!r} is not defined; expected one of {sorted(progs)} under simulation.programmes"
        )
    plan = _CampaignPlan(name, simulation, model_cfg, compressor, rig, log)
    prog = progs[name]
    # a programme lists the sections it runs (a section not given plans no runs), planned in sheet order
    for section, add_runs in (
        ("calibration", plan.calibrations),
        ("steady", plan.steady_scans),
        ("noise", plan.noise_runs),
        ("forced", plan.forced),
        ("closed_loop", plan.closed_loop_noise),
        ("stall", plan.stall_ramps),
        ("closed_loop_stall", plan.closed_loop_stall_ramps),
    ):
        if section in prog:
            add_runs(prog[section])
    df = pd.DataFrame(plan.rows, columns=list(RUN_SHEET_COLUMNS))
    if df["run_id"].duplicated().any():
        raise ValueError(f"campaign {name}: duplicate run ids {sorted(df['run_id'][df['run_id'].duplicated()])}")
    return df


class _CampaignPlan:
    """The rows of one campaign's run sheet, added section by section (:func:`plan_campaign`).

    Holds the model the simulator uses (its numerics, the distortions by label) and the open-loop model stall
    point of each distortion, computed once when a section first needs it.
    """

    def __init__(self, name: str, simulation: dict, model_cfg: dict, compressor, rig, log):
        from analysis.rig.runs.context import rig_model_settings

        self.name = name
        self.simulation = simulation
        self.dists = model_cfg["distortions"]
        self.compressor = compressor
        self.rpm = float(rig["nominal"]["rotor_speed_rpm"])
        self.rotor_hz = self.rpm / 60.0
        self.settings = rig_model_settings(simulation)  # the simulator's model numerics
        self.log = log
        self.cache = {}
        self.rows = []

    # ------------------------------------------------------------------ the model behind the sheet
    def distortion(self, label):
        """The distortion the simulator gives a run of ``label`` (its run-sheet fields, screen angle 0)."""
        from analysis.model import Distortion

        d = self.dists[label]
        return Distortion.from_run_row(
            {
                "distortion_magnitude": float(d["magnitude"]),
                "distortion_extent_deg": float(d["extent_deg"]),
                "screen_angle_deg": 0.0,
            }
        )

    def stall(self, label):
        """The open-loop model stall point (mean flow) of distortion ``label``."""
        if label not in self.cache:
            self.cache[label] = self.settings.stall_point(self.compressor, self.distortion(label)).mean_flow
            self.log(f"plan {self.name}: stall point {label} = {self.cache[label]:.5f}")
        return self.cache[label]

    def linear(self, label, phi, comp=None):
        """The linear model at mean flow ``phi`` with distortion ``label``."""
        from analysis.model import operating_point

        return operating_point(
            self.compressor if comp is None else comp, self.distortion(label), phi, self.settings
        ).linear

    @staticmethod
    def modes(lin):
        """Frequencies of the first two modes (where App. C.2 excites with 2°)."""
        return [m.frequency for m in lin.modes() if m.number in (1, 2)]

    def add(self, run_id, kind, label, mean_flow, **kw):
        """One row: the defaults of every column, then ``kw``."""
        d = self.dists[label]
        row = {
            "run_id": run_id,
            "kind": kind,
            "distortion": label,
            "distortion_magnitude": float(d["magnitude"]),
            "distortion_extent_deg": float(d["extent_deg"]),
            "screen_angle_deg": 0.0,
            "mean_flow": round(float(mean_flow), 6),
            "end_flow": np.nan,
            "flow_label": "",
            "controller": "none",
            "excitation_harmonic": -1,
            "excitation_frequency": np.nan,
            "excitation_amplitude_deg": np.nan,
            "excitation_direction": "none",
            "rotor_speed_rpm": self.rpm,
            "screen_step_deg": np.nan,
            "duration_s": 1.0,
            "settle_s": 0.0,
            "seed": _seed(run_id),
            "rig_variant": NOMINAL,
        }
        row.update(kw)
        self.rows.append(row)

    # ------------------------------------------------------------------ the programme's sections
    def calibrations(self, section):
        """Hot-wire calibrations, three speeds and flows per distortion (§2.4.1)."""
        cal = self.simulation["calibration"]
        for label in section["distortions"]:
            for k, (speed, flow) in enumerate(zip(cal["speeds_rpm"], cal["flows"])):
                self.add(
                    f"cal_{label}_{k + 1}",
                    "calibration",
                    label,
                    flow,
                    rotor_speed_rpm=float(speed),
                    flow_label=f"calibration flow {k + 1} of 3",
                    duration_s=float(cal["record_s"]),
                )

    def steady_scans(self, st):
        """Scanivalve scans along the speed lines, then the profile maps with the screen rotated (§4.1)."""
        for label in st["distortions"]:
            for phi in st["speed_line_flows"]:
                self.add(
                    f"steady_{label}_{phi:.3f}",
                    "steady",
                    label,
                    phi,
                    flow_label="speed line",
                    duration_s=float(st["record_s"]),
                )
        if "profiles" not in st:  # profile maps only when given
            return
        prof = st["profiles"]
        for label in prof["distortions"]:
            phi = prof["mean_flow"]
            self.add(
                f"profile_{label}_{phi:.3f}",
                "steady",
                label,
                phi,
                flow_label="profile map",
                screen_step_deg=float(prof["screen_step_deg"]),
                duration_s=1.0,
            )

    def noise_runs(self, nz):
        """Unforced open-loop noise runs at offsets from the stall point (§4.2.2)."""
        for label in nz["distortions"]:
            for off in nz["offsets_pct"]:
                self.add(
                    f"noise_{label}_{_pct(off)}",
                    "noise",
                    label,
                    self.stall(label) * (1 + off / 100),
                    flow_label=f"stall{off:+.1f}%",
                    duration_s=float(nz["duration_s"]),
                )

    def forced(self, fo):
        """The forced section (App. C.2): its open- and closed-loop sets, then its closed-loop reference sets."""
        for fset in fo["sets"]:
            self.forced_set(fset, fo)
        for rset in fo["reference_sets"]:
            self.reference_set(rset, fo)

    def forced_set(self, fset, fo):
        """One forced set (App. C.2): every operating point x amplitude scale x harmonic x direction x frequency."""
        name = self.name
        # a set's duration and frequencies, if not given, are the forced section's
        T = float(fset.get("duration_s", fo["duration_s"]))
        freqs = forced_frequencies(fset.get("frequencies", fo["frequencies"]), self.rotor_hz, T)
        ctrl = fset["controller"]
        variant = str(fset["rig_variant"])
        variants = self.simulation["rig_variants"]
        try:
            comp = rig_compressor(self.compressor, variants, variant)
        except ValueError as exc:
            raise ValueError(f"campaign {name}: forced set: {exc}") from None
        directions = list(fset["directions"])
        if "offsets_pct" in fset and "mean_flows" in fset:
            raise ValueError(f"campaign {name}: a forced set gives either offsets_pct or mean_flows, not both")
        for label in fset["distortions"]:
            if "mean_flows" in fset:
                points = [(float(p), f"phi{float(p):.3f}", f"phi{float(p):.3f}") for p in fset["mean_flows"]]
            else:
                points = [
                    (self.stall(label) * (1 + off / 100), _pct(off), f"stall{off:+.1f}%") for off in fset["offsets_pct"]
                ]
            cap = fset.get("max_response")  # optional: no cap when not given
            scales = [float(x) for x in fset["amplitude_scales"]]
            for (phi, tag0, label0), scale in [(pt, x) for pt in points for x in scales]:
                # amplitude variants (scale != 1) are operating-point sets of their own: "<tag>_x<scale>"
                tag, flow_label = (tag0, label0) if scale == 1.0 else (f"{tag0}_x{scale:g}", f"{label0} x{scale:g}")
                lin = self.linear(label, phi, comp)
                mf = self.modes(lin)
                for q in fset["harmonics"]:
                    # harmonic 0 is a real input: one run gives both signs of frequency (no direction)
                    for direction in ["counter"] if q == 0 else directions:
                        for w in freqs:
                            amp = excitation_amplitude(w, mf)
                            if cap is not None:
                                amp = _face_capped_amplitude(amp, lin, comp, q, direction, w, float(cap))
                            amp = round(amp * scale, 3)
                            rid = _forced_run_id(label, tag, q, w, direction, ctrl, variant)
                            self.add(
                                rid,
                                "forced",
                                label,
                                phi,
                                flow_label=flow_label,
                                controller=ctrl,
                                excitation_harmonic=int(q),
                                excitation_frequency=float(w),
                                excitation_amplitude_deg=amp,
                                excitation_direction=direction,
                                duration_s=T,
                                settle_s=float(fo["settle_s"]),
                                rig_variant=variant,
                            )

    def reference_set(self, rset, fo):
        """Closed-loop reference set (App. C.2, Eqs. C.14-C.27): at each frequency one run per real input channel
        (harmonic 0, and harmonics 1..3 in each direction) so that G = G2 G1^-1 can be solved as a full matrix."""
        T = float(rset.get("duration_s", fo["duration_s"]))  # the forced section's unless given
        freqs = forced_frequencies(rset["frequencies"], self.rotor_hz, T)
        ctrl = rset["controller"]
        channels = [(0, "counter", "h0")] + [(q, d, f"h{q}{d}") for q in (1, 2, 3) for d in ("counter", "co")]
        for label in rset["distortions"]:
            for off in rset["offsets_pct"]:
                phi = self.stall(label) * (1 + off / 100)
                mf = self.modes(self.linear(label, phi))
                for w in freqs:
                    for q, direction, tag in channels:
                        self.add(
                            f"refset_{label}_{_pct(off)}_{ctrl}_w{w:.4f}_{tag}",
                            "forced",
                            label,
                            phi,
                            flow_label=f"stall{off:+.1f}%",
                            controller=ctrl,
                            excitation_harmonic=q,
                            excitation_frequency=float(w),
                            excitation_amplitude_deg=excitation_amplitude(w, mf),
                            excitation_direction=direction,
                            duration_s=T,
                            settle_s=float(fo["settle_s"]),
                        )

    def closed_loop_noise(self, cl):
        """Closed-loop noise runs with the Table 5.1 controllers at one offset from the open-loop stall point."""
        for label in cl["distortions"]:
            for ctrl in cl["controllers"]:
                off = float(cl["offset_pct"])
                self.add(
                    f"closedloop_{label}_{ctrl}_{_pct(off)}",
                    "noise",
                    label,
                    self.stall(label) * (1 + off / 100),
                    flow_label=f"stall{off:+.1f}%",
                    controller=ctrl,
                    duration_s=float(cl["duration_s"]),
                )

    def stall_ramps(self, sl):
        """Open-loop stall inception: the throttle closed slowly through the stall point (§2.4.2)."""
        for label in sl["distortions"]:
            s = self.stall(label)
            self.add(
                f"stall_{label}",
                "stall",
                label,
                s * (1 + sl["start_offset_pct"] / 100),
                end_flow=round(s * (1 + sl["end_offset_pct"] / 100), 6),
                flow_label=f"ramp stall{sl['start_offset_pct']:+.1f}% to {sl['end_offset_pct']:+.1f}%",
                duration_s=float(sl["ramp_s"]),
                settle_s=float(sl["settle_s"]),
            )

    def closed_loop_stall_ramps(self, cs):
        """Closed-loop stall inception (Table 5.2, "simulated rig"): the throttle closed slowly with each controller
        from start_offset_pct to end_offset_pct of the open-loop model stall point (§2.4.2), one run per controller."""
        for cset in cs["sets"]:
            for label in cset["distortions"]:
                s = self.stall(label)
                for ctrl in cset["controllers"]:
                    self.add(
                        f"stall_{label}_{ctrl}",
                        "stall",
                        label,
                        s * (1 + cs["start_offset_pct"] / 100),
                        end_flow=round(s * (1 + cs["end_offset_pct"] / 100), 6),
                        controller=ctrl,
                        flow_label=f"ramp stall{cs['start_offset_pct']:+.1f}% to {cs['end_offset_pct']:+.1f}%",
                        duration_s=float(cs["ramp_s"]),
                        settle_s=float(cs["settle_s"]),
                    )


def _face_capped_amplitude(amp, lin, comp, q, direction, w, cap):
    """:func:`capped_amplitude` with the largest compressor-face gain of harmonic ``q`` at the run's signed frequency
    (both signs for harmonic 0)."""
    signed = [-w, w] if q == 0 else [w if direction == "co" else -w]
    face = np.exp(-np.arange(4) * comp.x_m)[:, None]  # x_m -> compressor face
    gain = (np.abs(lin.transfer_function(signed, inputs=(q,)))[:, 0] * face).max()
    return capped_amplitude(amp, gain, cap)


def _forced_run_id(label, tag, q, w, direction, ctrl, variant) -> str:
    """``forced_<dist>_<point>_h<q>_w<freq>[_co][_<controller>][_<variant>]``."""
    rid = f"forced_{label}_{tag}_h{q}_w{w:.4f}"
    if direction == "co":
        rid = f"{rid}_co"
    if ctrl != "none":
        rid = f"{rid}_{ctrl}"
    if variant != NOMINAL:
        rid = f"{rid}_{variant}"
    return rid


# ================================================================================================ running
def load_config(path="config/config.yaml") -> dict:
    """The stallscope config, read and validated with the workflow's schemas (:func:`analysis.config.load_config`).

    Only the ``model`` and ``simulation`` sections are used here.

    Parameters
    ----------
    path : str or Path
        The stallscope config file (YAML).

    Returns
    -------
    dict
        The config, every schema default filled in.

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        Naming the file and the key: invalid YAML, duplicate key, unknown section, schema violation, no
        ``simulation`` section.
    """
    from analysis.config import load_config as _load

    cfg = _load(path)
    if "simulation" not in cfg:
        raise ValueError(f"{path}: key 'simulation': expected the simulator's section, found none")
    return cfg


def make_simulator(cfg: dict, campaign: str, root="."):
    """A :class:`analysis.rig.simulator.Simulator` from the config.

    Parameters
    ----------
    cfg : dict
        The validated config: reads ``simulation`` (its ``rig`` file) and ``model.compressor``.
    campaign : str
        The campaign name (``simulation.forced_second_order`` is matched against it; written in the manifests).
    root : str or Path
        The folder the config's relative paths are against.

    Returns
    -------
    analysis.rig.simulator.Simulator
    """
    from pathlib import Path

    from analysis.model import Compressor
    from analysis.rigdata.description import RigConfig
    from analysis.rig.simulator import Simulator

    root = Path(root)
    sim_cfg = cfg["simulation"]
    rig = RigConfig.from_yaml(root / sim_cfg["rig"])
    comp = Compressor.from_yaml(root / cfg["model"]["compressor"])
    return Simulator(rig, sim_cfg, comp, campaign)


def _worker(args, progress=None):
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    cfg, campaign, root, rows, raw, truth = args
    sim = make_simulator(cfg, campaign, root)
    for k, (index, row) in enumerate(rows, start=1):
        sim.run(row, raw, truth, run_index=index)
        if progress is not None:
            progress(k, len(rows), f"simulated {row['run_id']}")
    return len(rows)


def simulate_campaign(
    cfg: dict,
    campaign: str,
    sheet: pd.DataFrame,
    raw_root,
    truth_root,
    *,
    jobs: int = 1,
    root=".",
    run_ids=None,
    write_sheet: bool = True,
    progress=None,
) -> None:
    """Simulate every run of ``sheet`` (or ``run_ids``) into ``raw_root`` / ``truth_root``.

    ``jobs > 1`` uses a process pool (one simulator per process). Also writes ``raw_root/runs.tsv`` and
    ``truth_root/campaign.json`` (:func:`campaign_truth`) unless ``write_sheet`` is false (single Snakemake
    jobs: those have their own rules). The stall runs first, then noise, forced, calibration and steady runs (each
    kind the longest first), dealt round-robin to the workers; a run's files do not depend on the order.

    Parameters
    ----------
    cfg : dict
        The validated config (:func:`make_simulator`; ``control`` for closed-loop runs).
    campaign : str
        The campaign name.
    sheet : pandas.DataFrame
        The run sheet (:data:`analysis.rigdata.formats.RUN_SHEET_COLUMNS`).
    raw_root, truth_root : str or Path
        Folders of the raw run folders and of the ground truth.
    jobs : int
        Processes (``spawn``); 1 simulates in this process.
    root : str or Path
        The folder the config's relative paths are against.
    run_ids : set of str, optional
        Simulate only these runs (default all).
    write_sheet : bool
        Also write ``runs.tsv`` and ``campaign.json``.
    progress : callable, optional
        ``progress(i, n, text)``, called after each run (``jobs == 1`` only).
    """
    from pathlib import Path

    from analysis.rigdata.formats import write_run_sheet

    raw_root, truth_root = Path(raw_root), Path(truth_root)
    raw_root.mkdir(parents=True, exist_ok=True)
    if write_sheet:
        from analysis.report.io import write_json

        write_run_sheet(sheet, raw_root / "runs.tsv")
        write_json(
            campaign_truth(sheet, Path(root) / cfg["model"]["compressor"], cfg["simulation"]),
            truth_root / "campaign.json",
        )
    items = [(i, r) for i, r in enumerate(sheet.to_dict("records")) if run_ids is None or r["run_id"] in run_ids]
    # heavy runs first, round-robin over workers
    cost = {"stall": 0, "noise": 1, "forced": 2, "calibration": 3, "steady": 4}
    items.sort(key=lambda ir: (cost[ir[1]["kind"]], -ir[1]["duration_s"]))
    if jobs <= 1:
        _worker((cfg, campaign, root, items, raw_root, truth_root), progress)
        return
    import multiprocessing as mp

    chunks = [items[k::jobs] for k in range(jobs)]
    with mp.get_context("spawn").Pool(jobs) as pool:
        pool.map(_worker, [(cfg, campaign, root, c, raw_root, truth_root) for c in chunks])


def campaign_truth(sheet: pd.DataFrame, compressor_path, simulation: dict) -> dict:
    """Ground truth of a campaign: the model (XHG) stall point and its eigenvalue for every distortion.

    The stall point of each distortion label at its nominal screen position (the first row of the label, screen
    angle 0), with the simulator's model numerics (:func:`analysis.rig.runs.context.rig_model_settings`).

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet (``distortion``, ``distortion_magnitude``, ``distortion_extent_deg`` per run).
    compressor_path : str or Path
        The compressor file (``config/compressors/*.yaml``).
    simulation : dict
        The validated ``simulation:`` section (the harmonic counts).

    Returns
    -------
    dict
        JSON-ready: ``note`` and ``stall_points``, label -> ``mean_flow`` (φ), ``eigenvalue`` ``[re, im]`` and
        ``first_mode_frequency`` (ω_r), ``distortion_magnitude`` (inlet dynamic heads).
    """
    from analysis.model import Compressor, Distortion
    from analysis.rig.runs.context import rig_model_settings

    comp = Compressor.from_yaml(compressor_path)
    settings = rig_model_settings(simulation)
    out = {}
    for label, grp in sheet.groupby("distortion"):
        row = grp.iloc[0]
        mag = float(row["distortion_magnitude"])
        sp = settings.stall_point(comp, Distortion.from_run_row(row, screen_angle_deg=0.0))
        out[str(label)] = {
            "mean_flow": sp.mean_flow,
            "eigenvalue": [sp.eigenvalue.real, sp.eigenvalue.imag],
            "first_mode_frequency": float(sp.eigenvalue.imag),
            "distortion_magnitude": mag,
        }
    return {"note": "simulator ground truth; never read by the analysis", "stall_points": out}
