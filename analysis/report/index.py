"""Build ``reports/index.html``: the campaign report, chapter by chapter, from the report catalog.

Sections: the campaign and a table of contents; provenance (campaign, config hash, git commit, package versions,
date: :mod:`analysis.report.provenance`); data quality (run status counts from ``tables/data_quality.csv``,
unusable runs, flags by type, warnings of ``logs/**.log`` — :mod:`analysis.report.quality`); one section per
chapter (``workflow/report/chapters.yaml``) with every catalogued product: caption, clickable figure, tables
rendered inline, file links; the run list (kind, operating point, status, flags) linking every run report.

Figures are embedded as ``data:`` URIs and the stylesheet inline (:mod:`analysis.report.render`): the page is
one file that can be e-mailed; the links to run reports, CSV/SVG files and logs resolve in the reports folder.
The catalog format is described in :mod:`analysis.report.catalog`.
"""

from __future__ import annotations

import os
from pathlib import Path

from analysis.report.catalog import load_catalog, load_chapters
from analysis.report.render import png_data_uri, read_table, relative_link, render_page

__all__ = ["build_index", "load_catalog", "operating_point"]

#: rows of a product table shown inline (the file has them all)
INLINE_TABLE_ROWS = 40
#: figures wider than this (pixels; multi-panel figures) are shown at the full page width, not as a thumbnail
WIDE_FIGURE_PX = 1200


def png_width(path: str | Path) -> int:
    """Width in pixels of a PNG file (from its IHDR chunk); 0 if the file is not a PNG.

    Parameters
    ----------
    path : str or Path
        The file (its first 24 bytes are read).

    Returns
    -------
    int
        Image width (pixels), or 0.
    """
    with open(path, "rb") as fh:
        head = fh.read(24)
    return int.from_bytes(head[16:20], "big") if head[:8] == b"\x89PNG\r\n\x1a\n" else 0


def operating_point(row: dict) -> str:
    """One line for a run's operating point from its run-sheet row (distortion, flow, controller, excitation).

    Parameters
    ----------
    row : dict
        A run-sheet row (:func:`analysis.rigdata.formats.read_run_sheet`); read if present:
        ``distortion_magnitude`` (inlet dynamic heads), ``distortion_extent_deg``, ``screen_angle_deg`` (deg),
        ``mean_flow``, ``end_flow`` (flow coefficient φ), ``controller``, ``excitation_harmonic`` (n),
        ``excitation_frequency`` (rotor frequencies ω_r), ``excitation_direction``,
        ``excitation_amplitude_deg`` (AGV deflection, deg). Missing or NaN values are left out of the line.

    Returns
    -------
    str
        E.g. ``"0.19 dyn. heads over 120°; φ = 0.480; excitation: harmonic 1 at 0.3 ω_r co-rotating, 2°"``
        (parts joined by ``"; "``).
    """

    def num(key):
        try:
            v = float(row.get(key))
        except (TypeError, ValueError):
            return None
        return None if v != v else v

    parts = []
    mag, ext = num("distortion_magnitude"), num("distortion_extent_deg")
    if not mag:
        parts.append("uniform flow")
    else:
        d = f"{mag:g} dyn. heads over {ext:g}°" if ext is not None else f"{mag:g} dyn. heads"
        screen = num("screen_angle_deg")
        parts.append(d + (f", screen at {screen:g}°" if screen else ""))
    phi, end = num("mean_flow"), num("end_flow")
    if phi is not None:
        parts.append(f"φ {phi:.3f} → {end:.3f}" if end is not None else f"φ = {phi:.3f}")
    ctrl = str(row.get("controller", "none") or "none")
    if ctrl != "none":
        parts.append(f"controller {ctrl}")
    h = num("excitation_harmonic")
    if h is not None and h >= 0:
        f, amp, direction = (
            num("excitation_frequency"),
            num("excitation_amplitude_deg"),
            row.get("excitation_direction", ""),
        )
        exc = f"excitation: harmonic {int(h)}"
        if f is not None:
            exc += f" at {f:g} ω_r"
        if direction and direction != "none":
            exc += f" {direction}-rotating" if direction in ("co", "counter") else f" {direction}"
        if amp is not None:
            exc += f", {amp:g}°"
        parts.append(exc)
    return "; ".join(parts)


def _entry_context(e: dict, reports_dir: Path, output: Path, kind: str | None, expected: list[str] | None) -> dict:
    ctx = {
        "id": e["id"],
        "label": e["label"] if e["label"] != e["id"] else "",
        "title": e["title"],
        "caption": e["caption"],
        "state": "ok",
        "note": "",
        "files": [],
        "figure": None,
        "wide": False,
        "tables": [],
        "pages": [],
    }
    if kind and e.get("campaign_kinds") and kind not in e["campaign_kinds"]:
        ctx.update(state="na", note=f"not applicable to a {kind} campaign")
        return ctx
    if expected is not None and not any(f in expected for f in e["files"]):
        ctx.update(state="na", note="not made for this campaign (its runs do not include what this product needs)")
        return ctx
    for f in e["files"]:
        path = reports_dir / f
        ctx["files"].append({"name": Path(f).name, "href": relative_link(path, output) if path.exists() else None})
    png = next((f for f in e["files"] if f.endswith(".png") and (reports_dir / f).exists()), None)
    if png:
        ctx["figure"] = png_data_uri(reports_dir / png)
        ctx["wide"] = png_width(reports_dir / png) > WIDE_FIGURE_PX
    # tables inline: the product tables (tables/*.csv, else the .md); data files stay links
    shown = set()
    for f in e["files"]:
        path = reports_dir / f
        stem = str(Path(f).with_suffix(""))
        if not f.startswith("tables/") or stem in shown or not path.exists():
            continue
        if f.endswith(".md") and (reports_dir / (stem + ".csv")).exists():
            continue
        if f.endswith((".csv", ".md")):
            try:
                ctx["tables"].append(
                    {"table": read_table(path, INLINE_TABLE_ROWS), "href": relative_link(path, output), "error": ""}
                )
            except (ValueError, OSError) as exc:
                ctx["tables"].append({"table": None, "href": None, "error": f"{f}: not readable as a table ({exc})"})
            shown.add(stem)
    ctx["pages"] = [fl for fl in ctx["files"] if fl["name"].endswith(".html") and fl["href"]]
    return ctx


# shape: eleven parameters - the page's sources (catalog, reports folder, run sheet, logs, config, repository,
# chapters), each optional one a section of the page; the one caller (workflow/scripts/report_index.py) names them all.
def build_index(
    catalog_dir: str | Path,
    reports_dir: str | Path,
    output: str | Path,
    *,
    campaign: dict | None = None,
    expected: list[str] | None = None,
    run_sheet: str | Path | None = None,
    logs_dir: str | Path | None = None,
    config: dict | None = None,
    repo: str | Path | None = None,
    chapters: str | Path | None = None,
    runs_dir: str = "runs",
) -> Path:
    """Write the campaign report. Entries whose files are missing are listed as missing, never dropped.

    Parameters
    ----------
    catalog_dir : path
        ``workflow/report/catalog`` (a folder without YAML files gives a page without products).
    reports_dir : path
        The reports folder (catalog file paths are relative to it).
    output : path
        The page (``reports/index.html``); written atomically.
    campaign : dict, optional
        ``{"name", "kind", "raw"}`` of the campaign processed: shown at the top; entries whose
        ``campaign_kinds`` exclude its kind are listed as not applicable (e.g. the ground-truth recovery of a
        recorded campaign), not as missing.
    expected : list of str, optional
        Product paths (relative to ``reports_dir``) that the workflow makes for this campaign; an entry none of
        whose files is expected is listed as not made for this campaign (e.g. table E.1 for a campaign without
        the App. E uniform-flow set), not as missing.
    run_sheet : path, optional
        The campaign's run sheet: the run list (every run, its report ``<runs_dir>/<run_id>/report.html``).
    logs_dir : path, optional
        Folder of the jobs' logs: warnings and errors counted and linked.
    config : dict, optional
        The workflow configuration (its hash in the provenance block).
    repo : path, optional
        Folder of the workflow (git commit in the provenance block).
    chapters : path, optional
        ``chapters.yaml`` (default: beside ``catalog_dir``); without it products are grouped by chapter key.
    runs_dir : str
        Folder of the run reports inside ``reports_dir`` (``<runs_dir>/<run_id>/report.html``).

    Returns
    -------
    Path
        ``output``.
    """
    from analysis.report.provenance import provenance
    from analysis.report.quality import quality_summary, scan_logs

    reports_dir, output = Path(reports_dir), Path(output)
    entries = load_catalog(catalog_dir)
    chapters_path = Path(chapters) if chapters else Path(catalog_dir).parent / "chapters.yaml"
    chapter_list = load_chapters(chapters_path) if chapters_path.exists() else []
    known = {c["key"] for c in chapter_list}
    chapter_list += [{"key": k, "title": f"Chapter {k}"} for k in sorted({e["chapter"] for e in entries} - known)]
    kind = (campaign or {}).get("kind")

    rows = []
    if run_sheet is not None:
        from analysis.rigdata.formats import read_run_sheet

        sheet = read_run_sheet(run_sheet)
        rows = sheet.to_dict("records")
    run_href = {}
    for r in rows:
        page = reports_dir / runs_dir / str(r["run_id"]) / "report.html"
        run_href[str(r["run_id"])] = relative_link(page, output) if page.exists() else None
    quality = quality_summary(reports_dir / "tables" / "data_quality.csv", run_href, output)
    warnings = scan_logs(logs_dir, output, run_ids=set(run_href)) if logs_dir is not None else None
    status = {q["run_id"]: q for q in quality["runs"]} if quality else {}
    run_list = []
    for r in rows:
        rid = str(r["run_id"])
        q = status.get(rid, {})
        run_list.append(
            {
                "run_id": rid,
                "href": run_href[rid],
                "kind": r.get("kind", ""),
                "op": operating_point(r),
                "label": r.get("flow_label", "") if isinstance(r.get("flow_label"), str) else "",
                "status": q.get("status", "—"),
                "flags": q.get("flags", []),
                "unusable": q.get("unusable", ""),
            }
        )

    sections = []
    for ch in chapter_list:
        items = [_entry_context(e, reports_dir, output, kind, expected) for e in entries if e["chapter"] == ch["key"]]
        if items:
            sections.append(
                {"key": ch["key"], "anchor": f"chapter-{ch['key']}", "title": ch["title"], "entries": items}
            )
    prov = provenance(campaign=campaign, config=config, repo=repo)
    return render_page(
        "index.html",
        output,
        campaign=campaign,
        sections=sections,
        provenance=prov,
        quality=quality,
        warnings=warnings,
        runs=run_list,
        n_products=sum(len(s["entries"]) for s in sections),
        data_quality_href=_href_if(reports_dir / "tables" / "data_quality.md", output),
    )


def _href_if(path: Path, page: Path) -> str | None:
    return relative_link(path, page) if os.path.exists(path) else None
