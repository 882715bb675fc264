"""Run-sheet logic of the processing stage: which runs feed which product (cheap, pandas only).

An *operating-point set* ("opset") groups the forced runs that together give one transfer-function
matrix: same distortion, operating point (flow label, or mean flow), controller and rig variant (runs
simulated on a "true" compressor, :mod:`analysis.rig.variants`). Its name is used in file names, e.g.
``d19_stall+17pct_none`` or ``uniform_phi0.470_none_appE``.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pandas is imported by the functions that need it: the workflow's parse, served from the
    import pandas as pd  # cache (campaign_plan), then never imports it

__all__ = ["opset_name", "opsets", "runs_of_kind", "flow_tag", "rig_variant", "plan_batches", "campaign_plan"]


def flow_tag(row) -> str:
    """Operating-point tag of a run: the flow label (``stall+17%`` -> ``stall+17pct``) or ``phi0.500``.

    Parameters
    ----------
    row : mapping
        A run-sheet row (dict or pandas Series): ``flow_label`` (optional), ``mean_flow``.

    Returns
    -------
    str
        File-name-safe tag.
    """
    label = str(row.get("flow_label", "") or "")
    if label and label.lower() != "nan":
        return re.sub(r"[^A-Za-z0-9_.+\-]", "", label.replace("%", "pct"))
    return f"phi{float(row['mean_flow']):.3f}"


def rig_variant(row) -> str:
    """The rig variant a run was simulated on (``nominal`` = the design compressor; older sheets lack the column).

    Parameters
    ----------
    row : mapping
        A run-sheet row (dict or pandas Series): ``rig_variant`` (optional).

    Returns
    -------
    str
    """
    from analysis.rigdata.formats import NOMINAL

    return str(row.get("rig_variant", NOMINAL) or NOMINAL)


def opset_name(row) -> str:
    """File-name-safe name of a run's operating-point set: ``<distortion>_<flow tag>_<controller>[_<rig variant>]``.

    Parameters
    ----------
    row : mapping
        A run-sheet row (dict or pandas Series): ``distortion``, ``controller`` (optional), those of :func:`flow_tag` and :func:`rig_variant`.

    Returns
    -------
    str
    """
    ctrl = str(row.get("controller", "none") or "none")
    from analysis.rigdata.formats import NOMINAL

    name = f"{row['distortion']}_{flow_tag(row)}_{ctrl}"
    variant = rig_variant(row)
    return name if variant == NOMINAL else f"{name}_{variant}"


def runs_of_kind(sheet: pd.DataFrame, *kinds: str) -> pd.DataFrame:
    """Rows of the given kinds (``calibration``, ``steady``, ``noise``, ``forced``, ``stall``).

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet.
    *kinds : str
        Run kinds wanted.

    Returns
    -------
    pandas.DataFrame
        The rows whose ``kind`` is one of ``kinds``, in run-sheet order.
    """
    return sheet[sheet["kind"].isin(kinds)]


def opsets(sheet: pd.DataFrame) -> dict[str, list[str]]:
    """{opset name: [run ids]} for the forced runs of a run sheet.

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet.

    Returns
    -------
    dict of str to list of str
        :func:`opset_name` -> the run ids of its forced runs, in run-sheet order.
    """
    forced = runs_of_kind(sheet, "forced")
    out: dict[str, list[str]] = {}
    for row in forced.to_dict("records"):
        out.setdefault(opset_name(row), []).append(str(row["run_id"]))
    return out


def plan_batches(
    sheet: pd.DataFrame, record_s: float = 600.0, max_runs: int = 64, group_by: str = "set"
) -> dict[str, list[str]]:
    """Runs processed (or simulated) together in one workflow job: ``{batch id: [run ids]}``, in run-sheet order.

    A job's fixed cost (a Python process and its imports, ~1-3 s) is paid once per batch instead of once per run.
    Runs are grouped — by default by what they feed: the forced runs of one operating-point set
    (:func:`opset_name`), or one kind for the other runs; with ``group_by="kind"`` by kind only (the simulator's
    batches: a simulated run's files do not depend on its batch, and the processing stage's sets need not cut
    the simulation into small jobs) — and each group is cut into consecutive batches of at most ``record_s``
    seconds of record (``duration_s``) and ``max_runs`` runs, so that a batch job takes roughly the same time
    whatever the kind. The plan depends only on the sheet's rows and their order: editing or touching one run
    re-runs its batch, and a run appended to the sheet changes only the last batch of its group.

    Parameters
    ----------
    sheet : DataFrame
        The run sheet (:func:`analysis.rigdata.formats.read_run_sheet`).
    record_s : float
        Record seconds per batch (s, > 0). A run longer than that is a batch of its own.
    max_runs : int
        Runs per batch (>= 1).
    group_by : {"set", "kind"}
        ``"set"``: a forced run's group is its operating-point set (the processing stage); ``"kind"``: every run's
        group is its kind (the simulator).

    Returns
    -------
    dict
        Batch ids ``<group>__<k>`` (``k`` = 00, 01, ... within the group; file-name safe) to run ids.
    """
    if not record_s > 0 or int(max_runs) < 1:
        raise ValueError(f"batches need record_s > 0 and max_runs >= 1, got record_s={record_s}, max_runs={max_runs}")
    if group_by not in ("set", "kind"):
        raise ValueError(f"batches are grouped by 'set' or 'kind', got group_by={group_by!r}")
    groups: dict[str, list[tuple[str, float]]] = {}
    for row in sheet.to_dict("records"):
        by_set = group_by == "set" and row["kind"] == "forced"
        group = opset_name(row) if by_set else str(row["kind"])
        groups.setdefault(group, []).append((str(row["run_id"]), float(row["duration_s"])))
    batches: dict[str, list[str]] = {}
    for group, runs in groups.items():
        k, current, seconds = 0, [], 0.0
        for run_id, duration in runs:
            if current and (seconds + duration > record_s or len(current) >= int(max_runs)):
                batches[f"{group}__{k:02d}"] = current
                k, current, seconds = k + 1, [], 0.0
            current.append(run_id)
            seconds += duration
        batches[f"{group}__{k:02d}"] = current
    return batches


def opset_info(sheet: pd.DataFrame, name: str) -> dict:
    """Distortion, mean flow, controller and run ids of one opset (for metadata and model overlays).

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet.
    name : str
        An opset name (:func:`opset_name`).

    Returns
    -------
    dict
        ``opset``, ``distortion``, ``distortion_magnitude`` (inlet dynamic heads), ``distortion_extent_deg``,
        ``screen_angle_deg`` (deg), ``mean_flow`` (mean phi of its runs), ``flow_label``, ``controller``,
        ``rig_variant``, ``run_ids``.

    Raises
    ------
    ValueError
        No forced run forms that opset.
    """
    import numpy as np

    forced = runs_of_kind(sheet, "forced")
    rows = forced[[opset_name(r) == name for r in forced.to_dict("records")]]
    if rows.empty:
        raise ValueError(f"no forced runs form the operating-point set {name!r}; known: {sorted(opsets(sheet))}")
    r0 = rows.iloc[0]
    return {
        "opset": name,
        "distortion": str(r0["distortion"]),
        "distortion_magnitude": float(r0["distortion_magnitude"]),
        "distortion_extent_deg": float(r0["distortion_extent_deg"]),
        "screen_angle_deg": float(r0["screen_angle_deg"]),
        "mean_flow": float(np.mean(rows["mean_flow"])),
        "flow_label": str(r0.get("flow_label", "")),
        "controller": str(r0["controller"]),
        "rig_variant": rig_variant(r0),
        "run_ids": [str(x) for x in rows["run_id"]],
    }


def _pick(rows: pd.DataFrame, by: str = "mean_flow", ascending: bool = True):
    if rows.empty:
        return None
    return str(rows.sort_values(by, ascending=ascending).iloc[0]["run_id"])


def _fig_5_6_sets(forced: list[dict], uni: list) -> dict:
    """Fig. 5.6: the uniform-flow open-loop sets (design rig) at the two lowest mean flows (the thesis: its stall
    point and phi = 0.470). At each flow the set with the most runs is the figure's (``tf_fig_5_6``, lowest flow
    first); the others at those flows — amplitude variants — are ``tf_fig_5_6_variants`` (for the numbers)."""
    names = Counter(opset_name(r) for r in forced)  # runs per set (one pass over the forced rows)
    count = {n: names[n] for n, _ in uni}
    by_flow: dict = {}
    for n, r in uni:
        by_flow.setdefault(round(float(r["mean_flow"]), 6), []).append(n)
    flows = sorted(by_flow)[:2]
    main = [max(sorted(by_flow[f]), key=lambda n: count[n]) for f in flows]
    return {"tf_fig_5_6": main, "tf_fig_5_6_variants": sorted(n for f in flows for n in by_flow[f] if n not in main)}


def figure_selection(sheet: pd.DataFrame, main_distortion: str = "d19") -> dict:
    """Which runs / opsets feed which thesis figure (None where the campaign lacks the runs).

    * Fig 4.15 / 4.17: open-loop noise run with the main distortion at the lowest flow (closest to stall);
      Fig 4.16 the same for uniform flow; Figs 5.3 / 5.4: closed-loop (DF, HF) noise runs with the main
      distortion.
    * Figs 4.18-4.21: open-loop opset with the main distortion nearest phi = 0.5; Figs 4.23-4.26: all its
      open-loop opsets (decreasing flow); ``tf_uniform``: the uniform-flow opset at the lowest flow; Fig 5.6:
      ``tf_fig_5_6`` / ``tf_fig_5_6_variants`` (:func:`_fig_5_6_sets`).
    * Figs 4.12-4.14, 4.10: the first stall run with the main distortion.

    Parameters
    ----------
    sheet : pandas.DataFrame
        The run sheet.
    main_distortion : str
        Config ``processing.main_distortion``: the distortion of the thesis figures.

    Returns
    -------
    dict
        Figure key (``psd_distorted``, ``tf_main``, ``tf_operating_points``, ``stall_main``, ``steady_runs``, ...)
        -> a run id, an opset name, a list of them, or None where the campaign lacks the runs.
    """
    noise = sheet[sheet["kind"] == "noise"]
    ol = noise[noise["controller"] == "none"]
    sel: dict = {
        "psd_distorted": _pick(ol[ol["distortion"] == main_distortion]),
        "psd_uniform": _pick(ol[ol["distortion"] == "uniform"]),
        "psd_df": _pick(noise[(noise["distortion"] == main_distortion) & (noise["controller"] == "DF")]),
        "psd_hf": _pick(noise[(noise["distortion"] == main_distortion) & (noise["controller"] == "HF")]),
    }
    from analysis.rigdata.formats import NOMINAL

    # the forced rows as dicts, once: a DataFrame row (iterrows) costs ~0.3 ms, which every parse of the workflow paid
    forced = sheet[sheet["kind"] == "forced"].to_dict("records")
    sets = {}
    for r in forced:
        # the thesis figures show the design rig; runs on a rig variant feed parameter identification only
        if rig_variant(r) == NOMINAL:
            sets.setdefault(opset_name(r), r)
    ol_main = [(n, r) for n, r in sets.items() if r["distortion"] == main_distortion and r["controller"] == "none"]
    ol_main.sort(key=lambda nr: -float(nr[1]["mean_flow"]))
    sel["tf_main"] = min(ol_main, key=lambda nr: abs(float(nr[1]["mean_flow"]) - 0.5))[0] if ol_main else None
    sel["tf_operating_points"] = [n for n, _ in ol_main]
    uni = [(n, r) for n, r in sets.items() if r["distortion"] == "uniform" and r["controller"] == "none"]
    sel["tf_uniform"] = min(uni, key=lambda nr: float(nr[1]["mean_flow"]))[0] if uni else None
    sel.update(_fig_5_6_sets(forced, uni))
    uni_main = [(n, r) for n, r in uni]
    sel["tf_uniform_overlay"] = (
        min(uni_main, key=lambda nr: abs(float(nr[1]["mean_flow"]) - 0.5))[0] if uni_main else None
    )
    cl = [(n, r) for n, r in sets.items() if r["controller"] != "none"]
    sel["tf_closed_loop"] = [n for n, _ in cl]
    stall = sheet[sheet["kind"] == "stall"]
    sel["stall_main"] = _pick(
        stall[(stall["distortion"] == main_distortion) & (stall["controller"] == "none")], "run_id"
    )
    sel["stall_runs"] = [str(x) for x in stall["run_id"]]
    steady = sheet[sheet["kind"] == "steady"]
    sel["steady_runs"] = [str(x) for x in steady["run_id"]]
    sel["calibration_runs"] = [str(x) for x in sheet[sheet["kind"] == "calibration"]["run_id"]]
    return sel


def campaign_plan(
    sheet_path,
    *,
    batches: dict,
    simulate_batches: dict | None = None,
    main_distortion: str = "d19",
    cache=None,
) -> dict:
    """What the workflow's parse needs of a campaign's run sheet, read and validated once per content of the sheet.

    The rows (:func:`analysis.rigdata.formats.read_run_sheet`, as ``to_dict("records")``), the processing batches
    and the simulator's (:func:`plan_batches`), the operating-point sets (:func:`opsets`) and the figure selection
    (:func:`figure_selection`). With ``cache`` (a folder), the plan is kept as JSON keyed by the sheet's bytes,
    the settings, this module's and the reader's source and the installed pandas
    (:func:`analysis.config.cached_json`): a parse whose sheet did not change reads it back without importing
    pandas (~0.5 s of CPU of every ``snakemake -n``).

    Parameters
    ----------
    sheet_path : str or Path
        The run sheet.
    batches : dict
        Keywords of :func:`plan_batches` for the processing batches (``record_s``, ``max_runs``).
    simulate_batches : dict, optional
        The same for the simulator's batches (grouped by kind); None: no simulator batches (recorded campaign).
    main_distortion : str
        Config ``processing.main_distortion`` (:func:`figure_selection`).
    cache : str or Path, optional
        The folder of the kept plans (the workflow's ``.snakemake/stallscope/parse``); None: not kept.

    Returns
    -------
    dict
        ``rows`` (list of dict, in sheet order), ``batches``, ``simulate_batches`` (``{}`` when not asked for),
        ``opsets``, ``selection`` (``{}`` each for an empty sheet).
    """
    from analysis.config import cached_json

    settings = {"batches": batches, "simulate_batches": simulate_batches, "main_distortion": main_distortion}
    try:
        key = [Path(sheet_path).read_bytes(), json.dumps(settings, sort_keys=True)]
    except OSError:  # no such sheet: the reader says so, naming the file
        key, cache = [], None
    reader = Path(__file__).parents[1] / "rigdata" / "formats.py"
    return cached_json(
        cache,
        "plan",
        key,
        lambda: _campaign_plan(sheet_path, batches, simulate_batches, main_distortion),
        code=[__file__, reader],
        packages=["pandas", "numpy"],
    )


def _campaign_plan(sheet_path, batches: dict, simulate_batches: dict | None, main_distortion: str) -> dict:
    """:func:`campaign_plan` without the cache."""
    from analysis.rigdata.formats import read_run_sheet

    sheet = read_run_sheet(sheet_path)
    rows = sheet.to_dict("records")
    if not rows:
        return {"rows": [], "batches": {}, "simulate_batches": {}, "opsets": {}, "selection": {}}
    return {
        "rows": rows,
        "batches": plan_batches(sheet, **batches),
        "simulate_batches": plan_batches(sheet, **simulate_batches, group_by="kind") if simulate_batches else {},
        "opsets": opsets(sheet),
        "selection": figure_selection(sheet, main_distortion),
    }
