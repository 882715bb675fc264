"""Cross-source consistency of a run: manifest vs run sheet, Scanivalve port map, Scanivalve values vs physics.

Called by :func:`analysis.rigdata.formats.validate_run` (the one gate before ingest); every check raises
:class:`~analysis.rigdata.formats.RawFormatError` naming the file(s), the key/column and the expected vs found
value where the data cannot be right, and returns a *flag* (a sentence with the number) where it is only
suspicious.

* :func:`check_manifest_against_sheet` — the manifest's ``run:`` mapping field by field against the run-sheet
  row (numbers to a relative tolerance, strings exactly; issue 15).
* :func:`check_scan_ports` — every channel of the rig's port map (:func:`analysis.rigdata.description.scanivalve_ports`)
  present at its port.
* :func:`check_scan_sense` — the pressures against the declared unit: the Pitot dynamic head gives
  ``U = sqrt(2 (p_t - p_s) / rho)``, the orifice ``phi = C_o sqrt(2 dp / (rho u_w^2))``; with the wheel speed
  ``u_w = 2 pi r N`` both flow coefficients must lie in a plausible range and agree. A unit off by a factor f
  moves phi by sqrt(f) (inH2O read as Pa: x 1/15.8), far outside the range.
* :func:`sheet_row_of` — the run-sheet row of a run folder (``<campaign>/runs.tsv``, the folder's parent).

Thresholds: :data:`DEFAULT_CHECKS` (the config block ``processing.consistency``; documented with numbers in
``docs/raw-formats.md``).
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path

import numpy as np

from analysis.rigdata.formats import (
    OPTIONAL_RUN_SHEET_COLUMNS,
    PLAUSIBLE_LIMITS,
    PRESSURE_UNITS_PA,
    RUN_SHEET_COLUMNS,
    RawFormatError,
    ScanivalveScan,
    _fail,
)

__all__ = [
    "DEFAULT_CHECKS",
    "REQUIRED_QUANTITIES",
    "resolve_checks",
    "check_manifest_against_sheet",
    "check_scan_ports",
    "check_scan_sense",
    "sheet_row_of",
    "resolve_rig",
    "R_AIR",
]

R_AIR = 287.05  # J/(kg K)
REPO = Path(__file__).resolve().parents[2]
DEFAULT_RIG = "config/rigs/mit_three_stage.yaml"

#: Thresholds (config ``processing.consistency``; units in the key names / docs/raw-formats.md).
DEFAULT_CHECKS = {
    "flow_coefficient_range": (0.2, 1.0),  # Pitot-mean and orifice flow coefficient, -
    "pitot_orifice_max_rel_diff": 0.3,  # |phi_pitot / phi_orifice - 1| (0.07 in the d19 simulated scans)
    "sheet_flow_max_rel_diff": 0.1,  # |phi_orifice / run sheet mean_flow - 1| above this: a flag
    "ambient_pressure_Pa": PLAUSIBLE_LIMITS["ambient_pressure_Pa"],
    "ambient_temperature_K": PLAUSIBLE_LIMITS["ambient_temperature_K"],
    "max_abs_screen_angle_deg": PLAUSIBLE_LIMITS["max_abs_screen_angle_deg"],
    "screen_angle_tolerance_deg": 0.01,  # manifest entry vs the file's own screen angle
    "sheet_rtol": 1.0e-5,  # manifest run: numbers vs the run sheet (sheet written with 6 digits)
}


def resolve_checks(checks: dict | None) -> dict:
    """The thresholds: :data:`DEFAULT_CHECKS` updated by ``checks`` (unknown keys are an error).

    Parameters
    ----------
    checks : dict or None
        Config block ``processing.consistency`` (any of the keys of :data:`DEFAULT_CHECKS`), or ``None``.

    Returns
    -------
    dict
        Every key of :data:`DEFAULT_CHECKS`: ``flow_coefficient_range`` (low, high; dimensionless φ),
        ``pitot_orifice_max_rel_diff``, ``sheet_flow_max_rel_diff``, ``sheet_rtol`` (dimensionless),
        ``ambient_pressure_Pa`` (Pa), ``ambient_temperature_K`` (K), ``max_abs_screen_angle_deg``,
        ``screen_angle_tolerance_deg`` (deg).

    Raises
    ------
    ValueError
        A key of ``checks`` that is not one of :data:`DEFAULT_CHECKS`.
    """
    checks = dict(checks or {})
    unknown = [k for k in checks if k not in DEFAULT_CHECKS]
    if unknown:
        raise ValueError(f"processing.consistency: unknown key(s) {unknown}; expected some of {sorted(DEFAULT_CHECKS)}")
    return {**DEFAULT_CHECKS, **checks}


# ------------------------------------------------------------------------------------------ run sheet
#: The last run sheet read by :func:`sheet_row_of`, by file identity (resolved path, inode, modification time in ns,
#: size): a batch job ingests many runs of one campaign and the sheet (hundreds of rows, validated by pandas) was
#: read again for each. Private: callers get a fresh row dict, never the table.
_SHEET_CACHE: dict = {}


def _read_sheet_once(path: Path):
    """:func:`analysis.rigdata.formats.read_run_sheet` of ``path``, read again only when the file changes."""
    from analysis.rigdata.formats import read_run_sheet

    st = path.stat()
    key = (str(path.resolve()), st.st_ino, st.st_mtime_ns, st.st_size)
    if key not in _SHEET_CACHE:
        sheet = read_run_sheet(path)
        _SHEET_CACHE.clear()
        _SHEET_CACHE[key] = sheet
    return _SHEET_CACHE[key]


def sheet_row_of(run_dir, sheet_path=None) -> tuple[dict | None, Path | None]:
    """The run-sheet row of a run folder: ``(row, sheet_path)`` from ``<run_dir>/../runs.tsv``, or ``(None, None)``.

    ``sheet_path`` names another run sheet (``stallscope process --run-sheet``); it must exist.

    Parameters
    ----------
    run_dir : str or Path
        The run folder ``<campaign>/<run_id>`` (its name is the run id).
    sheet_path : str or Path, optional
        The run sheet to read instead of ``<run_dir>/../runs.tsv``.

    Returns
    -------
    row : dict or None
        The run's row (column -> value, as :func:`analysis.rigdata.formats.read_run_sheet` reads them), ``None``
        when no ``sheet_path`` is given and the campaign folder has no ``runs.tsv``.
    sheet_path : Path or None
        The sheet read.

    Raises
    ------
    RawFormatError
        The campaign's sheet exists but has no row for the folder (or does not validate).
    """
    run_dir = Path(run_dir)
    if sheet_path is None:
        sheet_path = run_dir.parent / "runs.tsv"
        if not sheet_path.is_file():
            return None, None
    sheet_path = Path(sheet_path)
    sheet = _read_sheet_once(sheet_path)
    rows = sheet[sheet["run_id"] == run_dir.name]
    if rows.empty:
        raise _fail(sheet_path, "column 'run_id'", f"a row for the run folder {run_dir.name!r}", "none")
    return rows.iloc[0].to_dict(), sheet_path


def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or (isinstance(v, np.floating) and np.isnan(v))


def _same(kind: str, m, s, rtol: float) -> bool:
    if kind in ("float", "int"):
        if _missing(m) or _missing(s):
            return _missing(m) and _missing(s)
        if isinstance(m, bool) or not isinstance(m, (int, float, np.integer, np.floating)):
            return False
        return abs(float(m) - float(s)) <= 1e-12 + rtol * abs(float(s))
    return isinstance(m, str) and m == s


def check_manifest_against_sheet(
    manifest: dict, sheet_row, *, manifest_path, sheet_path=None, rtol: float = 1e-5
) -> None:
    """Compare the manifest's ``run:`` mapping with the run-sheet row, field by field.

    Numbers agree to ``rtol`` (relative; the sheet holds 6 significant digits), NaN/``null`` only with NaN/``null``;
    strings exactly. Keys of ``run:`` that are not run-sheet columns are an error; columns missing from ``run:``
    are not compared. The simulator-only columns (``seed``, ``rig_variant``) are skipped where the sheet holds
    the value filled in for a recorded campaign's sheet without them.

    Parameters
    ----------
    manifest : dict
        From :func:`analysis.rigdata.formats.read_manifest`.
    sheet_row : dict or pandas.Series
        The run's row of :func:`analysis.rigdata.formats.read_run_sheet`.
    manifest_path, sheet_path : path
        For the message.
    rtol : float
        Relative tolerance (dimensionless) of the numbers (config ``processing.consistency.sheet_rtol``).

    Raises
    ------
    RawFormatError
        Naming both files, the field and both values (every disagreeing field).
    """
    row = dict(sheet_row)
    run = manifest["run"]
    sheet_name = sheet_path if sheet_path is not None else "the run sheet"
    rid = row.get("run_id")
    unknown = [k for k in run if k not in RUN_SHEET_COLUMNS]
    if unknown:
        hints = {k: difflib.get_close_matches(str(k), list(RUN_SHEET_COLUMNS), n=1) for k in unknown}
        said = ", ".join(f"{k!r}" + (f" (did you mean {h[0]!r}?)" if h else "") for k, h in hints.items())
        raise _fail(manifest_path, f"key 'run' field(s) {said}", "only run-sheet columns", "unknown field(s)")
    pairs = [("key 'run_id'", manifest["run_id"], rid, "str"), ("key 'kind'", manifest["kind"], row.get("kind"), "str")]
    for col, kind in RUN_SHEET_COLUMNS.items():
        if col not in run or col not in row:
            continue
        if col in OPTIONAL_RUN_SHEET_COLUMNS and row[col] == OPTIONAL_RUN_SHEET_COLUMNS[col]:
            continue
        pairs.append((f"key 'run.{col}'", run[col], row[col], kind))
    bad = []
    for where, m, s, kind in pairs:
        if not _same(kind, m, s, rtol):
            sv = s.item() if isinstance(s, np.generic) else s
            bad.append(f"{where}: expected {sv!r} (the run sheet {sheet_name}, row {rid!r}), found {m!r}")
    if bad:
        more = "; ".join(bad[1:])
        raise RawFormatError(
            f"{manifest_path}: {bad[0]} — the manifest and the run sheet disagree "
            f"(numbers compared to a relative tolerance of {rtol:g})" + (f"; also {more}" if more else "")
        )


# ------------------------------------------------------------------------------------------ rig description
def resolve_rig(rig, manifest: dict, run_dir):
    """The rig description of a run: ``rig`` (a RigConfig or a path) or the manifest's ``rig`` key.

    A relative ``rig`` path of the manifest is looked up in the campaign folder (the run folder's parent), the
    current directory and the repository; without the key, the repository's ``config/rigs/mit_three_stage.yaml``.

    Parameters
    ----------
    rig : RigConfig, str, Path or None
        A description given by the caller (config ``processing.rig`` or a CLI option); ``None`` to take the
        manifest's.
    manifest : dict
        The run's manifest (:func:`analysis.rigdata.formats.read_manifest`); key ``rig`` read if ``rig`` is None.
    run_dir : str or Path
        The run folder (for the lookup and the messages).

    Returns
    -------
    RigConfig
        The rig description.

    Raises
    ------
    RawFormatError
        The manifest's ``rig`` is not a non-empty string or names no existing file.
    """
    from analysis.rigdata.description import RigConfig

    if isinstance(rig, RigConfig):
        return rig
    if rig is not None:
        return RigConfig.from_yaml(rig)
    run_dir = Path(run_dir)
    name = manifest.get("rig", DEFAULT_RIG)
    if not isinstance(name, str) or not name:
        raise _fail(
            run_dir / "manifest.yaml",
            "key 'rig'",
            "the path of the rig description (config/rigs/<rig>.yaml)",
            repr(name),
        )
    p = Path(name)
    cands = [p] if p.is_absolute() else [run_dir.parent / p, Path.cwd() / p, REPO / p]
    for c in cands:
        if c.is_file():
            return RigConfig.from_yaml(c)
    raise _fail(
        run_dir / "manifest.yaml",
        "key 'rig'",
        "an existing rig description (looked in " + ", ".join(str(c.parent) for c in cands) + ")",
        repr(name),
    )


# ------------------------------------------------------------------------------------------ Scanivalve
#: Port-map quantities a scan must have, by run kind (others: all of the map; docs/raw-formats.md).
REQUIRED_QUANTITIES = {"calibration": ("pitot_total", "pitot_static")}


def check_scan_ports(scan: ScanivalveScan, ports, required=None) -> list[str]:
    """The channels of the port map present at their port numbers; returns flags for the rest.

    Parameters
    ----------
    scan : ScanivalveScan
        The run's Scanivalve file (:func:`analysis.rigdata.formats.read_scanivalve`; its ``table`` has columns
        ``port``, ``channel``).
    ports : list of (port, channel, quantity, angle_deg)
        :func:`analysis.rigdata.description.scanivalve_ports`.
    required : sequence of str, optional
        Quantities that must be present (``pitot_total``, ...); default every channel of the map. Missing
        channels of other quantities are a flag.

    Returns
    -------
    list of str
        Flags: port-map channels not logged but not required, logged channels not in the map (ignored).

    Raises
    ------
    RawFormatError
        A required channel missing (naming it and its port), or a channel logged at another port than the map's.
    """
    t = scan.table
    logged = dict(zip(t["channel"].astype(str), t["port"].astype(int)))
    absent = [(p, c, q) for p, c, q, _ in ports if c not in logged]
    missing = [(p, c) for p, c, q in absent if required is None or q in required]
    flags = []
    if absent and not missing:
        flags.append(
            f"{scan.path.name}: {len(absent)} channel(s) of the port map not logged (not needed for this run): "
            + ", ".join(c for _, c, _ in absent[:5])
            + (" ..." if len(absent) > 5 else "")
        )
    if missing:
        p, c = missing[0]
        last = t.iloc[-1]
        tail = p > int(t["port"].max())  # the map's last channels missing: the file stops early
        raise _fail(
            scan.path,
            f"column 'channel' (port {p})",
            f"every channel of the rig's port map ({len(ports)} channels, ports 1-{len(ports)})"
            if required is None
            else f"the {'/'.join(required)} channels of the rig's port map",
            f"no row for channel {c!r}"
            + (f" and {len(missing) - 1} more" if len(missing) > 1 else "")
            + (f" (last row: port {last['port']} {last['channel']!r}; a truncated file?)" if tail else ""),
        )
    moved = [(p, c, logged[c]) for p, c, _, _ in ports if c in logged and logged[c] != p]
    if moved:
        p, c, q = moved[0]
        raise _fail(scan.path, f"column 'port' (channel {c!r})", f"port {p} (the rig's port map)", f"port {q}")
    known = {c for _, c, _, _ in ports}
    extra = sorted(c for c in logged if c not in known)
    if extra:
        flags.append(
            f"{scan.path.name}: {len(extra)} channel(s) not in the rig's port map ignored: "
            + ", ".join(f"{c!r} (port {logged[c]})" for c in extra[:5])
        )
    return flags


def _phi_values(scan: ScanivalveScan, wheel_speed: float, discharge_constant: float) -> tuple[float, float, float]:
    """(mean Pitot flow coefficient, orifice flow coefficient, mean Pitot dynamic head Pa)."""
    t = scan.table
    ch = t["channel"].astype(str).to_numpy()
    p = t["pressure_Pa"].to_numpy(float)
    tot = {c[len("pitot_total_") :]: v for c, v in zip(ch, p) if c.startswith("pitot_total_")}
    sta = {c[len("pitot_static_") :]: v for c, v in zip(ch, p) if c.startswith("pitot_static_")}
    keys = sorted(set(tot) & set(sta))
    dq = np.array([tot[k] - sta[k] for k in keys], float)
    rho = scan.air_density
    phi_p = float(np.mean(np.sqrt(2.0 * np.clip(dq, 0.0, None) / rho)) / wheel_speed) if dq.size else float("nan")
    dp = p[ch == "orifice_dp"]
    phi_o = (
        float(discharge_constant * np.sqrt(2.0 * max(float(dp[0]), 0.0) / (rho * wheel_speed**2)))
        if dp.size
        else float("nan")
    )
    return phi_p, phi_o, float(np.mean(dq)) if dq.size else float("nan")


def _looks_like(phi: float, declared: str, target: float) -> tuple[str, float]:
    """The pressure unit under which ``phi`` (computed with ``declared``) comes closest to ``target``; phi ~ sqrt(unit)."""
    if not (phi > 0):
        return declared, phi
    scale = {u: math.sqrt(f / PRESSURE_UNITS_PA[declared]) for u, f in PRESSURE_UNITS_PA.items()}
    best = min(scale, key=lambda u: abs(math.log(phi * scale[u] / target)))
    return best, phi * scale[best]


def check_scan_sense(
    scan: ScanivalveScan,
    *,
    rotor_speed_rpm: float,
    mean_radius_m: float,
    discharge_constant: float = 1.0,
    mean_flow: float | None = None,
    checks: dict | None = None,
) -> list[str]:
    """Scanivalve pressures against the declared unit through the physics of the rig.

    With the wheel speed ``u_w = 2 pi r N`` (``N`` the run's rotor speed), the mean over the Pitot probes of
    ``sqrt(2 (p_t - p_s) / rho) / u_w`` and the orifice ``C_o sqrt(2 dp / (rho u_w^2))`` must both lie in
    ``flow_coefficient_range`` and agree to ``pitot_orifice_max_rel_diff``; an orifice flow coefficient more than
    ``sheet_flow_max_rel_diff`` from the run sheet's ``mean_flow`` is a flag.

    Parameters
    ----------
    scan : ScanivalveScan
        The run's Scanivalve file: ``table`` (``channel``, ``pressure_Pa`` gauge, Pa), ``unit`` (the header's pressure
        unit), ``air_density`` (kg/m^3), ``path``.
    rotor_speed_rpm : float
        Run sheet ``rotor_speed_rpm``, rev/min.
    mean_radius_m : float
        Rig ``nominal.mean_radius_m``, m.
    discharge_constant : float
        Rig ``orifice.discharge_constant``, -.
    mean_flow : float, optional
        Run sheet ``mean_flow`` (the operating point), -; the reference for the unit guess and the flag.
    checks : dict, optional
        Config ``processing.consistency`` (:func:`resolve_checks`; reads ``flow_coefficient_range``,
        ``pitot_orifice_max_rel_diff``, ``sheet_flow_max_rel_diff``).

    Returns
    -------
    list of str
        Flags.

    Raises
    ------
    RawFormatError
        A flow coefficient outside the range (the message names the unit the values look like), or Pitot and
        orifice disagreeing.
    """
    c = resolve_checks(checks)
    lo, hi = c["flow_coefficient_range"]
    uw = 2.0 * math.pi * mean_radius_m * rotor_speed_rpm / 60.0
    phi_p, phi_o, dq = _phi_values(scan, uw, discharge_constant)
    declared = scan.unit
    at = f"at {rotor_speed_rpm:g} rpm (u_w = {uw:.1f} m/s, rho = {scan.air_density:.3f} kg/m^3)"
    ok_mf = mean_flow is not None and np.isfinite(mean_flow) and mean_flow > 0
    target = float(mean_flow) if ok_mf else math.sqrt(lo * hi)
    out = [(n, v) for n, v in (("orifice", phi_o), ("Pitot", phi_p)) if np.isfinite(v) and not (lo <= v <= hi)]
    if out:
        name, v = out[0]
        unit, v_as = _looks_like(v, declared, target)
        looks = (
            f"values that look like {unit}: implied phi = {v:.3g} ({name}) {at}; read as {unit} phi = {v_as:.3g}"
            if unit != declared
            else f"an implied phi = {v:.3g} ({name}) {at}, in no unit of the list plausible"
        )
        raise _fail(
            scan.path,
            f"column 'pressure' (header unit {declared!r})",
            f"a flow coefficient in {lo:g}-{hi:g} (Pitot {phi_p:.3g}, orifice {phi_o:.3g}; mean Pitot dynamic "
            f"head {dq:.4g} Pa)",
            looks,
        )
    flags = []
    if np.isfinite(phi_p) and np.isfinite(phi_o):
        rel = phi_p / phi_o - 1.0
        if abs(rel) > c["pitot_orifice_max_rel_diff"]:
            raise _fail(
                scan.path,
                "channels 'pitot_total_*'/'pitot_static_*' vs 'orifice_dp'",
                f"Pitot and orifice flow coefficients within {100 * c['pitot_orifice_max_rel_diff']:.0f} %",
                f"Pitot phi = {phi_p:.3g}, orifice phi = {phi_o:.3g} ({100 * rel:+.0f} %) {at}",
            )
    if ok_mf and np.isfinite(phi_o):
        rel = phi_o / float(mean_flow) - 1.0
        if abs(rel) > c["sheet_flow_max_rel_diff"]:
            unit, v_as = _looks_like(phi_o, declared, float(mean_flow))
            hint = f"; the values read as {unit} would give {v_as:.3g}" if unit != declared else ""
            flags.append(
                f"{scan.path.name}: orifice flow coefficient {phi_o:.3g} vs run sheet mean_flow {float(mean_flow):.3g} "
                f"({100 * rel:+.1f} %, more than {100 * c['sheet_flow_max_rel_diff']:.0f} %) with unit {declared!r}{hint}"
            )
    return flags
