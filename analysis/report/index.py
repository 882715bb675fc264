"""Build ``reports/index.html``: every report product listed by thesis number with its caption.

The catalog is a set of YAML files ``workflow/report/catalog/<stage>.yaml`` (one per stage, so that
stages never edit each other's entries). Each holds a list of entries::

    - id: fig_3_2                 # thesis numbering: fig_<chapter>_<n>, table_<chapter>_<n>
      title: Three-stage compressor pressure rise characteristics
      caption: Solid psi, dashed psi_i ...
      files: [figures/fig_3_2.png, figures/fig_3_2.svg]   # relative to the reports folder
      campaign_kinds: [simulated]   # optional: only for these campaign kinds (e.g. products that need the truth)
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import yaml

from analysis.report.io import atomic_path


def load_catalog(catalog_dir: str | Path) -> list[dict]:
    """Read every ``*.yaml`` catalog file; validate each entry; return entries sorted by thesis number."""
    entries = []
    for path in sorted(Path(catalog_dir).glob("*.yaml")):
        data = yaml.safe_load(path.read_text()) or []
        if not isinstance(data, list):
            raise ValueError(f"{path}: expected a list of catalog entries, found {type(data).__name__}")
        for i, entry in enumerate(data):
            for key in ("id", "title", "files"):
                if key not in entry:
                    raise ValueError(f"{path}: entry {i} has no '{key}'")
            entry.setdefault("caption", "")
            entry["_source"] = path.name
            entries.append(entry)
    return sorted(entries, key=lambda e: _sort_key(e["id"]))


def _sort_key(ident: str):
    m = re.match(r"(fig|table)_([0-9A-Z]+)_([0-9]+)(.*)", ident)
    if not m:
        return (2, ident, 0, "")
    kind, chap, num, rest = m.groups()
    chap_key = (0, int(chap)) if chap.isdigit() else (1, ord(chap[0]))
    return (0 if kind == "fig" else 1, chap_key, int(num), rest)


def _campaign_line(campaign: dict | None, reports_dir: Path) -> str:
    if not campaign:
        return ""
    quality = ""
    dq = reports_dir / "tables" / "data_quality.csv"
    if dq.exists():
        import csv

        with dq.open(newline="") as fh:
            status = [row["status"] for row in csv.DictReader(fh)]
        n_bad, n_flag = status.count("UNUSABLE"), status.count("flagged")
        style = ' class="missing"' if n_bad else ""
        quality = (f' — <span{style}><b>{len(status)} runs: {len(status) - n_bad - n_flag} ok, {n_flag} flagged, '
                   f'{n_bad} UNUSABLE</b></span>')
    return (f'<p>Campaign <b>{html.escape(str(campaign.get("name")))}</b> ({html.escape(str(campaign.get("kind")))}, '
            f'raw logs in <code>{html.escape(str(campaign.get("raw")))}</code>){quality}; data quality of every run: '
            '<a href="tables/data_quality.md">tables/data_quality</a>.</p>')


def build_index(catalog_dir: str | Path, reports_dir: str | Path, output: str | Path, *,
                campaign: dict | None = None, expected: list[str] | None = None) -> Path:
    """Write the HTML index. Entries whose files are missing are listed as missing, never dropped.

    Parameters
    ----------
    campaign : dict, optional
        ``{"name", "kind", "raw"}`` of the campaign processed: shown at the top; entries whose
        ``campaign_kinds`` exclude its kind are listed as not applicable (e.g. the ground-truth recovery of a
        recorded campaign), not as missing.
    expected : list of str, optional
        Product paths (relative to ``reports_dir``) that the workflow makes for this campaign; an entry none of
        whose files is expected is listed as not made for this campaign (e.g. table E.1 for a campaign without
        the App. E uniform-flow set), not as missing.
    """
    reports_dir = Path(reports_dir)
    entries = load_catalog(catalog_dir)
    kind = (campaign or {}).get("kind")
    rows = []
    for e in entries:
        if kind and e.get("campaign_kinds") and kind not in e["campaign_kinds"]:
            rows.append(f'<tr><td class="id">{html.escape(e["id"])}</td><td><b>{html.escape(e["title"])}</b><br>'
                        f'<i>not applicable to a {html.escape(kind)} campaign</i></td><td></td></tr>')
            continue
        if expected is not None and not any(f in expected for f in e["files"]):
            rows.append(f'<tr><td class="id">{html.escape(e["id"])}</td><td><b>{html.escape(e["title"])}</b><br>'
                        '<i>not made for this campaign (its runs do not include what this product needs)</i></td><td></td></tr>')
            continue
        links = []
        for f in e["files"]:
            exists = (reports_dir / f).exists()
            label = html.escape(Path(f).name)
            links.append(f'<a href="{html.escape(f)}">{label}</a>' if exists else f'<span class="missing">{label} (missing)</span>')
        img = next((f for f in e["files"] if f.endswith(".png") and (reports_dir / f).exists()), None)
        thumb = f'<img src="{html.escape(img)}" alt="{html.escape(e["id"])}">' if img else ""
        rows.append(
            f'<tr><td class="id">{html.escape(e["id"])}</td><td><b>{html.escape(e["title"])}</b><br>'
            f'{html.escape(e["caption"])}<br>{" · ".join(links)}</td><td>{thumb}</td></tr>'
        )
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>stallscope report</title>
<style>body{{font-family:sans-serif;margin:2em}} td{{vertical-align:top;padding:6px;border-bottom:1px solid #ddd}}
td.id{{font-family:monospace;white-space:nowrap}} img{{max-width:320px}} .missing{{color:#b00}}</style></head>
<body><h1>stallscope report</h1>
<p>Figures and tables numbered as in <i>Active Control of Rotating Stall with Inlet Distortion</i> (MIT, 1996).</p>
{_campaign_line(campaign, reports_dir)}
<table>{''.join(rows)}</table></body></html>
"""
    output = Path(output)
    with atomic_path(output) as tmp:
        tmp.write_text(page)
    return output
