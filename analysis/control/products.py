"""Chapter 5 products from the model's closed loop: Tables 5.1, 5.2, Fig. 5.5 (root loci), Fig. 5.2 (offsets).

Everything is computed from the ``control:`` and ``model:`` config sections; thesis numbers enter only the
comparison columns, read from the reference YAML (``control.thesis_reference``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.control.controllers import Controller, controllers_from_config, layouts_from_config
from analysis.control.loop import LoopSettings, LoopStructure, root_locus
from analysis.control.stall import closed_loop_stall_point
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.sweeps import ModelSettings

__all__ = [
    "SETUP_KEYS",
    "ControlSetup",
    "table_5_1",
    "table_5_2",
    "rig_stall_points",
    "rig_controller_of",
    "read_rig_runs",
    "root_locus_data",
    "fig_5_5",
    "offset_sweep",
    "fig_5_2",
    "lqg_controllers",
    "percent_increase",
]


#: The ``control:`` keys :meth:`ControlSetup.from_config` and :meth:`ControlSetup.stall` read (the rest are the
#: products' own sections); ``workflow/rules/control.smk`` passes these to every control rule (CONTROL_SETUP_KEYS).
SETUP_KEYS = ("rig", "max_harmonic", "extra_controllers", "loop_overrides", "layouts", "search")


@dataclass
class ControlSetup:
    """Everything a Chapter 5 product needs, from the config (built once per script).

    Attributes
    ----------
    settings : ModelSettings (the ``model:`` section)
    compressor : Compressor
    distortions : {name: Distortion} (``model.distortions``)
    rig : RigConfig (``control.rig``)
    controllers : {name: Controller} (Table 5.1 from the rig file + ``control.extra_controllers``)
    layouts : {name: Layout}
    loop : LoopSettings
    cfg : dict, the ``control:`` section
    """

    settings: ModelSettings
    compressor: Compressor
    distortions: dict
    rig: object
    controllers: dict
    layouts: dict
    loop: LoopSettings
    cfg: dict
    _structures: dict = field(default_factory=dict)

    @classmethod
    def from_config(cls, control_cfg: dict, model_cfg: dict, root: str | Path = ".") -> "ControlSetup":
        """Build the setup from the validated ``control:`` and ``model:`` sections (defaults filled in by
        :func:`analysis.config.validate_config` or Snakemake's ``validate``).

        Parameters
        ----------
        control_cfg : dict
            The ``control:`` section; reads ``rig`` (rig file), ``max_harmonic`` (H), ``extra_controllers``,
            ``layouts`` and ``loop_overrides``, and keeps the section for ``search`` and the products' keys.
        model_cfg : dict
            The ``model:`` section (:meth:`ModelSettings.from_config`; ``compressor`` file, ``distortions``).
        root : str or Path
            Folder the config's relative file paths resolve against.

        Returns
        -------
        ControlSetup
            Table 5.1's and the extra controllers, the layouts (each checked to resolve harmonics 0..H) and the
            rig's loop settings with the overrides.

        Raises
        ------
        ValueError
            A controller or layout of the config is invalid (see :func:`controllers_from_config`,
            :func:`layouts_from_config`).
        """
        from analysis.model.sweeps import distortions_from_config
        from analysis.rigdata.description import RigConfig

        root = Path(root)
        rig = RigConfig.from_yaml(root / control_cfg["rig"])
        H = int(control_cfg["max_harmonic"])  # default: control.schema.yaml
        ctrls = controllers_from_config(
            rig["control"],
            control_cfg["extra_controllers"],  # defaults: control.schema.yaml
            max_harmonic=H,
            rig_source=f"{control_cfg['rig']}: control.controllers",
        )
        layouts = layouts_from_config(control_cfg["layouts"], rig)
        for lay in layouts.values():
            lay.check(H)
        return cls(
            ModelSettings.from_config(model_cfg),
            Compressor.from_yaml(root / model_cfg["compressor"]),
            distortions_from_config(model_cfg["distortions"]),
            rig,
            ctrls,
            layouts,
            LoopSettings.from_rig(rig, **control_cfg["loop_overrides"]),
            control_cfg,
        )

    @property
    def max_harmonic(self) -> int:
        return int(self.cfg["max_harmonic"])

    def controller(self, name: str):
        """A controller by name (``none`` = open loop).

        Parameters
        ----------
        name : str
            A key of ``controllers`` (Table 5.1 or ``control.extra_controllers``), or ``none``.

        Returns
        -------
        Controller or None
            None for ``none``.

        Raises
        ------
        ValueError
            An unknown name (the message lists the known ones).
        """
        if name == "none":
            return None
        if name not in self.controllers:
            raise ValueError(
                f"control: unknown controller '{name}'; known: none, {', '.join(sorted(self.controllers))}"
            )
        return self.controllers[name]

    def structure(self, layout: str) -> LoopStructure:
        """The loop of a layout, built once and cached.

        Parameters
        ----------
        layout : str
            A key of ``control.layouts``.

        Returns
        -------
        LoopStructure
            With the setup's loop settings, the model's N harmonics and H = ``max_harmonic``.

        Raises
        ------
        ValueError
            An unknown layout.
        """
        if layout not in self.layouts:
            raise ValueError(f"control: unknown layout '{layout}'; known: {sorted(self.layouts)}")
        if layout not in self._structures:
            self._structures[layout] = LoopStructure(
                self.layouts[layout], self.loop, self.settings.n_perturbation, self.max_harmonic
            )
        return self._structures[layout]

    def distortion(self, name: str) -> Distortion:
        """A distortion of ``model.distortions`` by name; ValueError naming the known ones if there is none.

        Parameters
        ----------
        name : str
            A key of ``model.distortions`` (e.g. ``uniform``, ``d19``).

        Returns
        -------
        Distortion
            The inlet distortion (:class:`analysis.model.distortion.Distortion`).
        """
        if name not in self.distortions:
            raise ValueError(
                f"control: unknown distortion '{name}'; known (model.distortions): {sorted(self.distortions)}"
            )
        return self.distortions[name]

    def stall(self, distortion: str, controller, layout: str = "upstream_16", **kwargs):
        """Closed-loop stall point with the search of ``control.search`` (:func:`closed_loop_stall_point`).

        Parameters
        ----------
        distortion : str
            A key of ``model.distortions``.
        controller : str, Controller, DiscreteController, callable or None
            A name (:meth:`controller`) or the controller itself; None or ``none`` = open loop.
        layout : str
            A key of ``control.layouts``.
        **kwargs
            Keywords of :func:`closed_loop_stall_point` (``theta_o_deg``, ``gain``, ``guess``, ``solver``, or
            ``flow_range``, ``step``, ``xtol`` replacing the config's).

        Returns
        -------
        ClosedLoopStall
            The stall point (flow coefficient) and its neutral eigenvalue (rotor frequencies).

        Raises
        ------
        ValueError
            Unknown names, or no stall point in the flow range.
        """
        s = self.cfg["search"]  # defaults: control.schema.yaml
        kw = dict(flow_range=tuple(s["flow_range"]), step=float(s["step"]), xtol=float(s["xtol"]))
        kw.update(kwargs)
        ctrl = self.controller(controller) if isinstance(controller, str) else controller
        return closed_loop_stall_point(
            self.settings, self.compressor, self.distortion(distortion), self.structure(layout), ctrl, **kw
        )


# ---------------------------------------------------------------------------- Table 5.1
def table_5_1(controllers: dict[str, Controller], names=None) -> pd.DataFrame:
    """Gains |k_pq| and spatial phases beta_pq (deg) of the constant-gain controllers (Table 5.1 layout).

    Parameters
    ----------
    controllers : dict of str to Controller
        The controllers (``ControlSetup.controllers``).
    names : iterable of str or None
        Which, in this order; None = all, in the mapping's order.

    Returns
    -------
    DataFrame
        One row per controller: ``controller``, ``kpq`` = |k_pq| (AGV rad per flow coefficient times the rig's
        ``gain_scale``) and ``betapq_deg`` (deg, NaN for a zero gain) for pq = 00, 11, 21, 12, 22, 33, 01, 10
        (01, 10, 12 only where non-zero), ``description``.
    """
    names = list(controllers) if names is None else list(names)
    cols = [(0, 0), (1, 1), (2, 1), (1, 2), (2, 2), (3, 3), (0, 1), (1, 0)]
    rows = []
    for n in names:
        c = controllers[n]
        row = {"controller": n}
        for p, q in cols:
            k = c.K[p, q] if max(p, q) <= c.max_harmonic else 0
            if (p, q) in ((0, 1), (1, 0), (1, 2)) and k == 0:
                continue
            row[f"k{p}{q}"] = float(abs(k))
            if p or q:
                row[f"beta{p}{q}_deg"] = float(np.rad2deg(np.angle(k))) if k != 0 else np.nan
        row["description"] = c.description
        rows.append(row)
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------- Table 5.2
def percent_increase(phi_open: float, phi: float, phi_uniform: float) -> float:
    """Increase in stable range as Table 5.2 computes it: ``100 (phi_open - phi) / phi_uniform`` (all rows
    relative to the uniform-flow open-loop stall point; the no-control row is called with
    ``(phi_open_distorted, phi_uniform, phi_uniform)``: the range *lost* to the distortion, printed positive).

    Parameters
    ----------
    phi_open : float
        Open-loop stall point of the distortion (flow coefficient).
    phi : float
        Closed-loop stall point (flow coefficient).
    phi_uniform : float
        Open-loop stall point of the reference distortion (``control.table_5_2.reference``; flow coefficient).

    Returns
    -------
    float
        The increase in stable range (% of ``phi_uniform``).
    """
    return 100.0 * (phi_open - phi) / phi_uniform


def rig_controller_of(row: dict) -> str | None:
    """The run-sheet controller whose stall runs give a Table 5.2 row's "simulated rig" value: the row's
    ``rig_controller`` if given, else its controller on the 16 upstream wires (``upstream_16``), else none.

    Parameters
    ----------
    row : dict
        A validated ``control.table_5_2.rows`` entry: ``controller``, ``layout`` (default ``upstream_16``,
        control.schema.yaml), optional ``rig_controller``.

    Returns
    -------
    str or None
        The run-sheet controller, or None (the rig column is "not run").
    """
    if "rig_controller" in row:
        return row["rig_controller"]
    return row["controller"] if row["layout"] == "upstream_16" else None


def read_rig_runs(path) -> pd.DataFrame | None:
    """The processing stage's per-stall-run table (``stall_points_experiment.csv``); None if it has no rows.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    DataFrame or None
        One row per stall run, with at least ``distortion``, ``controller``, ``phi_stall_experiment`` (flow
        coefficient) and ``stalled``; None for an empty file or a table without rows.

    Raises
    ------
    ValueError
        A column Table 5.2 needs is missing (naming the file and the column).
    """
    try:
        runs = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return None
    for col in ("distortion", "controller", "phi_stall_experiment", "stalled"):
        if col not in runs.columns:
            raise ValueError(f"{path}: column '{col}' missing; expected the processing stage's stall points per run")
    return runs if len(runs) else None


def rig_stall_points(runs: pd.DataFrame | None, distortion: str, controller: str | None) -> tuple[float, int, str]:
    """Mean detected stalling flow of the stall runs of one distortion and controller (the processing stage's
    ``stall_points_experiment.csv``).

    Parameters
    ----------
    runs : DataFrame or None
        The per-run table (:func:`read_rig_runs`); None = no stall runs.
    distortion : str
        Distortion name of the runs.
    controller : str or None
        Run-sheet controller of the runs (:func:`rig_controller_of`); None = "not run".

    Returns
    -------
    (flow or NaN, number of runs, note: "" | "not run" | "did not stall")
        The mean stalling flow coefficient of the runs that stalled and how many they are; with "did not
        stall" the number of runs of the selection.
    """
    if runs is None or controller is None or not len(runs):
        return np.nan, 0, "not run"
    sel = runs[(runs["distortion"] == distortion) & (runs["controller"].astype(str) == controller)]
    if not len(sel):
        return np.nan, 0, "not run"
    stalled = sel[sel["stalled"].astype(bool) & np.isfinite(sel["phi_stall_experiment"].astype(float))]
    if not len(stalled):
        return np.nan, len(sel), "did not stall"
    return float(stalled["phi_stall_experiment"].mean()), len(stalled), ""


def table_5_2(
    setup: ControlSetup,
    open_loop: dict[str, float],
    reference: dict | None = None,
    extra_controllers: dict | None = None,
    log=None,
    rig_runs: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Closed-loop stall point of every ``control.table_5_2.rows`` entry at every distortion.

    Parameters
    ----------
    setup : ControlSetup
    open_loop : {distortion name: open-loop stall point} (the model stage's stall points)
    reference : the thesis reference mapping (``table_5_2`` key) for the measured column, optional
    extra_controllers : {name: DiscreteController or callable} for rows not in ``setup.controllers`` (LQG)
    log : file-like or None
        Where one line per (row, distortion) is printed (the script's log); None = silent.
    rig_runs : the processing stage's detected stalling flow per stall run (``stall_points_experiment.csv``), for
        the "simulated rig" column (:func:`rig_stall_points`; "not run" where the campaign has no such run)

    Returns
    -------
    DataFrame with one row per (row, distortion): model stall point, % increase, thesis value and %, the
    simulated (or recorded) rig's detected stall point and its difference from the model's (% of the model's).
    """
    cfg = setup.cfg["table_5_2"]
    ref_name = cfg["reference"]  # default: control.schema.yaml
    phi_u = float(open_loop[ref_name])
    thesis = (reference or {}).get("table_5_2", {})
    thesis_u = (reference or {}).get("table_5_2_uniform_open_loop")
    out = []
    for row in cfg["rows"]:
        for dname in row.get("distortions", cfg["distortions"]):
            cname, lay = row["controller"], row["layout"]  # default: control.schema.yaml
            rec = {"controller": row["label"], "controller_key": cname, "layout": lay, "distortion": dname}
            phi_o = float(open_loop[dname])
            try:
                if cname == "none":
                    phi, lam = phi_o, np.nan
                else:
                    ctrl = (extra_controllers or {}).get(cname) or setup.controller(cname)
                    if isinstance(ctrl, dict):  # per-distortion designs (LQG)
                        ctrl = ctrl[dname]
                    sp = setup.stall(dname, ctrl, lay)
                    phi, lam = sp.mean_flow, sp.eigenvalue
                rec.update(
                    model_stall=phi,
                    model_pct=(
                        percent_increase(phi_o, phi_u, phi_u)
                        if cname == "none"
                        else percent_increase(phi_o, phi, phi_u)
                    ),
                    model_frequency=float(np.imag(lam)) if np.isfinite(lam) else np.nan,
                    note="",
                )
            except ValueError as exc:
                rec.update(model_stall=np.nan, model_pct=np.nan, model_frequency=np.nan, note=str(exc))
            t = thesis.get(row.get("thesis_key", row["label"]), {}).get(
                f"{dname}_{lay}" if lay == "rotor1_8" else dname
            )
            rec["thesis_stall"] = float(t) if t is not None else np.nan
            if t is not None and thesis_u is not None:
                t_open = thesis.get("No control", {}).get(dname)
                rec["thesis_pct"] = (
                    percent_increase(t, thesis_u, thesis_u)
                    if cname == "none"
                    else percent_increase(t_open, t, thesis_u)
                )
            else:
                rec["thesis_pct"] = np.nan
            rig, n_runs, rig_note = rig_stall_points(rig_runs, dname, rig_controller_of(row))
            rec.update(
                rig_stall=rig,
                rig_runs=n_runs,
                rig_note=rig_note,
                rig_vs_model_pct=100.0 * (rig / rec["model_stall"] - 1.0) if np.isfinite(rig) else np.nan,
            )
            if log:
                print(
                    f"{row['label']:>26s} {dname}: model {rec['model_stall']:.4f} ({rec['model_pct']:+.2f} %), "
                    f"thesis {rec['thesis_stall']:.3f}, rig {rec['rig_stall']:.4f} {rig_note}",
                    file=log,
                )
            out.append(rec)
    return pd.DataFrame(out)


# ---------------------------------------------------------------------------- Fig. 5.5
def root_locus_data(
    setup: ControlSetup,
    mean_flow: float,
    distortion: str,
    controllers,
    layout: str = "upstream_16",
    n_gains: int = 51,
    window=((-1.2, 0.1), (0.0, 1.6)),
) -> pd.DataFrame:
    """Closed-loop eigenvalues of each controller for gains 0 -> 100 % (Fig. 5.5), inside ``window``.

    Parameters
    ----------
    setup : ControlSetup
        Plant, controllers and loops.
    mean_flow : float
        Operating point (flow coefficient).
    distortion : str
        A key of ``model.distortions``.
    controllers : iterable of str
        Constant-gain controller names.
    layout : str
        A key of ``control.layouts``.
    n_gains : int
        Gain factors from 0 to 1.
    window : ((Re min, Re max), (Im min, Im max))
        The plotted part of the complex plane (rotor frequencies).

    Returns
    -------
    DataFrame: controller, gain (0..1), real, imag, mode (open-loop mode number at gain 0, -1 otherwise).
    """
    lin = setup.settings.linear(setup.compressor, setup.distortion(distortion), mean_flow)
    st = setup.structure(layout)
    gains = np.linspace(0.0, 1.0, int(n_gains))
    (r0, r1), (i0, i1) = window
    modes = {m.number: m.eigenvalue for m in lin.modes(radius=2.0) if m.number >= 0}
    frames = []
    for name in controllers:
        lam = root_locus(lin, st, setup.controller(name), gains)
        g = np.repeat(gains, lam.shape[1])
        z = lam.ravel()
        keep = (z.real >= r0) & (z.real <= r1) & (z.imag >= i0) & (z.imag <= i1)
        mode = np.full(z.size, -1)
        at0 = np.flatnonzero(keep & (g == 0))
        for num, ev in modes.items():
            if at0.size:
                j = at0[np.argmin(np.abs(z[at0] - ev))]
                if abs(z[j] - ev) < 1e-6:
                    mode[j] = num
        frames.append(
            pd.DataFrame(
                {"controller": name, "gain": g[keep], "real": z.real[keep], "imag": z.imag[keep], "mode": mode[keep]}
            )
        )
    return pd.DataFrame(pd.concat(frames, ignore_index=True)).assign(mean_flow=mean_flow, distortion=distortion)


def fig_5_5(data: pd.DataFrame, title: str = ""):
    """Root loci: dots for every gain step, x = HF, * = DF at 100 %, open-loop poles (gain 0) circled and numbered.

    Parameters
    ----------
    data : DataFrame
        :func:`root_locus_data`'s table.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (:mod:`analysis.report.plots`).
    """
    from analysis.report.plots import finish_axes, finished, new_figure, tight_layout  # matplotlib: figure jobs only

    fig, ax = new_figure(figsize=(7.5, 6.0))
    styles = {"HF": ("tab:blue", "x"), "DF": ("tab:red", "*")}
    for name, d in data.groupby("controller", sort=False):
        color, marker = styles.get(name, ("tab:green", "+"))
        ax.plot(d["real"], d["imag"], ".", ms=2.5, color=color, alpha=0.6)
        end = d[d["gain"] == d["gain"].max()]
        ax.plot(end["real"], end["imag"], marker, ms=9, color=color, ls="none", label=f"{name} (100 %)")
    g0 = data[data["gain"] == 0].drop_duplicates(["real", "imag"])
    ax.plot(g0["real"], g0["imag"], "o", mfc="none", mec="k", ms=8, ls="none", label="open loop (0 %)")
    for _, r in g0[g0["mode"] >= 0].iterrows():
        ax.annotate(str(int(r["mode"])), (r["real"], r["imag"]), xytext=(-12, 4), textcoords="offset points")
    ax.axvline(0, color="k", lw=0.8)
    finish_axes(
        ax,
        "Re $\\lambda$ (rotor frequencies)",
        "Im $\\lambda$ (rotor frequencies)",
        title,
        legend="lower left",
        title_size=9,
    )
    return finished(tight_layout(fig))  # fig.tight_layout with each axis's ticks located once


# ---------------------------------------------------------------------------- Fig. 5.2
def offset_sweep(
    setup: ControlSetup, distortion: str, controllers: dict, offsets_deg, layout: str = "upstream_16", log=None
) -> pd.DataFrame:
    """Closed-loop stall point against the sensor/actuator offset theta_o (Eqs. 5.7–5.8, the rotated plant).

    Parameters
    ----------
    setup : ControlSetup
        Plant, loops and the search of ``control.search``.
    distortion : str
        A key of ``model.distortions``.
    controllers : {label: Controller | DiscreteController}
    offsets_deg : array_like, theta_o in degrees (sensors and actuators turned by theta_o = screen by -theta_o)
    layout : str
        A key of ``control.layouts``.
    log : file-like or None
        Where one line per point is printed; None = silent.

    Returns
    -------
    DataFrame: controller, theta_o_deg, stall (NaN where the loop is unstable over the whole search range, note).

    Notes
    -----
    Each offset's search is warm-started (:func:`closed_loop_stall_point` ``guess``) from the controller's previous
    stall points: their linear extrapolation (the last one after a single point), continuing their steady solves;
    the first offset, and every one after a NaN, is searched from the top of the flow range.
    """
    rows = []
    for label, ctrl in controllers.items():
        found: list[float] = []  # this controller's stall points since the last NaN
        plants = setup.settings.solver(setup.compressor, setup.distortion(distortion))
        for th in np.asarray(offsets_deg, float):
            guess = (2 * found[-1] - found[-2]) if len(found) > 1 else (found[-1] if found else None)
            try:
                sp = setup.stall(distortion, ctrl, layout, theta_o_deg=float(th), guess=guess, solver=plants)
                rows.append({"controller": label, "theta_o_deg": float(th), "stall": sp.mean_flow, "note": ""})
                found.append(sp.mean_flow)
            except ValueError as exc:
                rows.append({"controller": label, "theta_o_deg": float(th), "stall": np.nan, "note": str(exc)})
                found = []
            if log:
                print(f"{label} theta_o = {th:+.0f} deg: {rows[-1]['stall']:.4f} {rows[-1]['note']}", file=log)
    return pd.DataFrame(rows)


def fig_5_2(data: pd.DataFrame, open_loop: float, title: str = ""):
    """Stall point vs theta_o per controller, the open-loop stall point dashed (Fig. 5.2).

    Parameters
    ----------
    data : DataFrame
        :func:`offset_sweep`'s table.
    open_loop : float
        Open-loop stall point of the distortion (flow coefficient).
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    from analysis.report.plots import finish_axes, finished, new_figure, tight_layout

    fig, ax = new_figure(figsize=(7.5, 4.8))
    marks = {"LQG": "o-", "HFC": "s-", "HF": "x--", "DF": "*--"}
    for name, d in data.groupby("controller", sort=False):
        ax.plot(d["theta_o_deg"], d["stall"], marks.get(name, ".-"), label=name, ms=5)
    ax.axhline(open_loop, color="k", ls="--", lw=1.0, label="no control")
    finish_axes(
        ax,
        "offset $\\theta_o$ of sensors and actuators (deg) = screen turned by $-\\theta_o$",
        "stalling flow coefficient $\\phi$",
        title,
        title_size=9,
    )
    return finished(tight_layout(fig))  # fig.tight_layout with each axis's ticks located once


# ---------------------------------------------------------------------------- LQG
def lqg_controllers(setup: ControlSetup, open_loop: dict | None = None, distortions=None, log=None):
    """Design the LQG controller (§5.2.1) for each distortion of the rig file's ``control.lqg.targets`` (the design
    the simulator's controller ``LQG`` also uses).

    Parameters
    ----------
    setup : ControlSetup
        Plant, the rig file (``control.lqg``) and the ``upstream_16`` loop the controller is designed for.
    open_loop : dict or None
        Not used by the design (the targets come from the rig file); kept for the scripts' call.
    distortions : iterable of str or None
        Only these targets; None = all.
    log : file-like or None
        Where each design's summary is printed; None = silent.

    Returns
    -------
    ({"LQG": {distortion: DiscreteController}}, {distortion: design summary}) — empty if the rig file has no
    ``control.lqg``.
    """
    from analysis.control.lqg import design_lqg, rig_lqg_settings

    if not setup.rig["control"].get("lqg"):
        return {}, {}
    lq = rig_lqg_settings(setup.rig)
    layout = "upstream_16"
    ctrls, summaries = {}, {}
    for dname, target in lq.targets.items():
        if distortions is not None and dname not in distortions:
            continue
        des = design_lqg(
            setup.settings,
            setup.compressor,
            setup.distortion(dname),
            setup.structure(layout),
            lq,
            float(target),
            name="LQG",
        )
        ctrls[dname] = des.controller
        summaries[dname] = des.summary()
        if log:
            print(f"LQG {dname}: {summaries[dname]}", file=log)
    return {"LQG": ctrls}, summaries
