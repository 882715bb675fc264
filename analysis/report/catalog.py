"""The report catalog: every product's id, title, caption, files and chapter, read once for both reports.

The catalog is a set of YAML files ``workflow/report/catalog/<stage>.yaml`` (one per stage, so that stages never
edit each other's entries). Each holds a list of entries::

    - id: fig_3_2                 # thesis numbering: fig_<chapter>_<n>, table_<chapter>_<n>
      title: Three-stage compressor pressure rise characteristics
      caption: Solid psi, dashed psi_i ...
      files: [figures/fig_3_2.png, figures/fig_3_2.svg]   # relative to the reports folder
      campaign_kinds: [simulated]   # optional: only for these campaign kinds (e.g. products that need the truth)
      chapter: "4"                  # optional: needed when the id carries no thesis number

``workflow/report/chapters.yaml`` lists the chapters in page order (``key``, ``title``). Both the HTML index
(:mod:`analysis.report.index`) and the Snakemake report (:class:`SnakemakeCatalog`, used by ``report_product``
in ``workflow/rules/common.smk``) take captions and chapters from here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from analysis.config import load_yaml

__all__ = ["load_catalog", "load_chapters", "chapter_of", "label_of", "sort_key", "SnakemakeCatalog", "ReportMark"]

_NUMBERED = re.compile(r"(fig|table)_([0-9]+|[A-Z])_([0-9]+)(.*)")


def load_catalog(catalog_dir: str | Path) -> list[dict]:
    """Read every ``*.yaml`` catalog file; validate each entry; return entries sorted by thesis number.

    Each entry gets ``caption`` (default empty), ``chapter`` (:func:`chapter_of`), ``label`` (:func:`label_of`)
    and ``_source`` (the file name).

    Parameters
    ----------
    catalog_dir : str or Path
        Folder of the catalog files (``workflow/report/catalog``); every ``*.yaml`` in it is read, in name order. A
        folder without YAML files gives an empty catalog.

    Returns
    -------
    list of dict
        The entries (keys ``id``, ``title``, ``files``, ``caption``, ``chapter``, ``label``, ``_source`` and any
        optional field such as ``campaign_kinds``), ordered by :func:`sort_key` of their ids.

    Raises
    ------
    ValueError
        A file that is not a list, an entry without ``id``/``title``/``files``, or ``files`` not a list — naming the
        file and the entry.
    """
    entries = []
    for path in sorted(Path(catalog_dir).glob("*.yaml")):
        data = load_yaml(path, what="report catalog file", mapping=False) or []
        if not isinstance(data, list):
            raise ValueError(f"{path}: expected a list of catalog entries, found {type(data).__name__}")
        for i, entry in enumerate(data):
            if not isinstance(entry, dict):
                raise ValueError(f"{path}: entry {i} is a {type(entry).__name__}, expected a mapping")
            for key in ("id", "title", "files"):
                if key not in entry:
                    raise ValueError(f"{path}: entry {i} ({entry.get('id', '?')}) has no '{key}'")
            if not isinstance(entry["files"], list):
                raise ValueError(f"{path}: entry {entry['id']}: 'files' must be a list, found {entry['files']!r}")
            entry.setdefault("caption", "")
            entry["_source"] = path.name
            entry["chapter"] = chapter_of(entry, path)
            entry["label"] = label_of(entry["id"])
            entries.append(entry)
    return sorted(entries, key=lambda e: sort_key(e["id"]))


def chapter_of(entry: dict, source: str | Path = "catalog") -> str:
    """Chapter key of a catalog entry: its ``chapter`` field, else the chapter of its thesis number.

    ``fig_3_2`` → ``"3"``, ``table_E_1_model`` → ``"E"``. An entry with neither is an error naming it.

    Parameters
    ----------
    entry : dict
        A catalog entry (``id``, optionally ``chapter``).
    source : str or Path
        The catalog file the entry comes from, for the message.

    Returns
    -------
    str
        The chapter key (``"3"``, ``"4"``, ``"E"``, ... as in ``chapters.yaml``).

    Raises
    ------
    ValueError
        The entry has no ``chapter`` field and its id no thesis number.
    """
    if entry.get("chapter") is not None:
        return str(entry["chapter"])
    m = _NUMBERED.match(str(entry["id"]))
    if not m:
        raise ValueError(
            f"{source}: entry {entry['id']} has no thesis number (fig_<chapter>_<n>) and no 'chapter' field"
        )
    return m.group(2)


def label_of(ident: str) -> str:
    """Thesis-style label of an id: ``fig_3_2`` → ``Fig. 3.2``, ``table_E_1_model`` → ``Table E.1 (model)``.

    Parameters
    ----------
    ident : str
        A catalog id.

    Returns
    -------
    str
        The label; an id without a thesis number (``fig_<chapter>_<n>``, ``table_<chapter>_<n>``) unchanged.
    """
    m = _NUMBERED.match(ident)
    if not m:
        return ident
    kind, chap, num, rest = m.groups()
    suffix = f" ({rest.lstrip('_').replace('_', ' ')})" if rest else ""
    return f"{'Fig.' if kind == 'fig' else 'Table'} {chap}.{num}{suffix}"


def sort_key(ident: str):
    """Order of products within a chapter: figures by number, then tables by number, then the others by id.

    Parameters
    ----------
    ident : str
        A catalog id, numbered (``fig_4_22``, ``table_E_1_model``) or not (``speed_lines``).

    Returns
    -------
    tuple
        ``(kind, chapter key, number, rest of the id)``, kind 0 for figures, 1 for tables, 2 for unnumbered ids;
        numbered chapters sort before lettered appendices.
    """
    m = _NUMBERED.match(ident)
    if not m:
        return (2, (2, 0), 0, ident)
    kind, chap, num, rest = m.groups()
    chap_key = (0, int(chap)) if chap.isdigit() else (1, ord(chap[0]))
    return (0 if kind == "fig" else 1, chap_key, int(num), rest)


def load_chapters(path: str | Path) -> list[dict]:
    """Chapters in page order from ``chapters.yaml``.

    Parameters
    ----------
    path : str or Path
        ``workflow/report/chapters.yaml``: a YAML list of ``{key, title}`` mappings.

    Returns
    -------
    list of dict
        ``{"key": str, "title": str}`` per chapter, in the file's order (keys made strings).

    Raises
    ------
    ValueError
        Not a list, a chapter without ``key`` or ``title``, or a key given twice.
    """
    path = Path(path)
    data = load_yaml(path, what="report chapters file", mapping=False) or []
    if not isinstance(data, list):
        raise ValueError(f"{path}: expected a list of chapters, found {type(data).__name__}")
    seen = set()
    for i, ch in enumerate(data):
        if not isinstance(ch, dict) or "key" not in ch or "title" not in ch:
            raise ValueError(f"{path}: chapter {i} needs 'key' and 'title', found {ch!r}")
        ch["key"] = str(ch["key"])
        if ch["key"] in seen:
            raise ValueError(f"{path}: chapter key {ch['key']!r} appears twice")
        seen.add(ch["key"])
    return data


def _rst_escape(text: str) -> str:
    """Plain text as reStructuredText inline text (no markup characters interpreted)."""
    return re.sub(r"([\\`*_|<>\[\]])", r"\\\1", " ".join(str(text).split()))


def caption_rst(entry: dict) -> str:
    """The Snakemake-report caption of an entry: bold label and title, then the caption (Jinja-raw: never templated).

    Parameters
    ----------
    entry : dict
        A catalog entry of :func:`load_catalog` (``id``, ``label``, ``title``, optionally ``caption``).

    Returns
    -------
    str
        reStructuredText (markup characters of the catalog text escaped) inside ``{% raw %}...{% endraw %}``.
    """
    head = (
        f"**{_rst_escape(entry['label'])}** — {_rst_escape(entry['title'])}"
        if entry["label"] != entry["id"]
        else f"**{_rst_escape(entry['title'])}**"
    )
    body = _rst_escape(entry.get("caption", ""))
    return "{% raw %}" + head + "\n\n" + body + "\n{% endraw %}\n"


@dataclass
class ReportMark:
    """Arguments of ``snakemake.io.report`` for one output (or one output pattern with wildcards)."""

    caption: str
    category: str | Callable
    subcategory: str | Callable
    labels: dict | Callable = field(default_factory=dict)


class SnakemakeCatalog:
    """Catalog products as ``report()`` marks for ``snakemake --report``.

    Parameters
    ----------
    catalog_dir : path
        ``workflow/report/catalog``.
    chapters : path
        ``workflow/report/chapters.yaml`` (category names = chapter titles).
    captions_dir : path
        Folder the caption ``.rst`` files are written to (Snakemake reads a caption from a file). Written only
        when the content changes; derived from the catalog, never edited.
    """

    def __init__(self, catalog_dir: str | Path, chapters: str | Path, captions_dir: str | Path):
        from analysis.report.io import atomic_path

        self.entries = load_catalog(catalog_dir)
        titles = {c["key"]: c["title"] for c in load_chapters(chapters)}
        for e in self.entries:
            if e["chapter"] not in titles:
                raise ValueError(f"{e['_source']}: entry {e['id']}: chapter {e['chapter']!r} is not in {chapters}")
        self.titles = titles
        self.captions_dir = Path(captions_dir).resolve()
        self.by_file: dict[str, dict] = {}
        for e in self.entries:
            for f in e["files"]:
                self.by_file.setdefault(f, e)  # a file shared by two entries (speed_lines.csv) goes with the first
        for e in self.entries:
            target = self.captions_dir / f"{e['id']}.rst"
            text = caption_rst(e)
            if not target.exists() or target.read_text() != text:
                with atomic_path(target) as tmp:
                    tmp.write_text(text)

    def mark(self, rel_path: str) -> ReportMark | None:
        """The report mark of a product path relative to the reports folder; ``None`` if not catalogued.

        A path with wildcards (``figures/{fig}.png``) matches every catalogued file it can produce: the caption is
        a file that chooses the entry by the wildcard value, chapter and product are functions of the wildcards.

        Parameters
        ----------
        rel_path : str
            An output path relative to the reports folder (``figures/fig_3_2.png``), possibly with wildcards
            (``{name}`` or ``{name,regex}``).

        Returns
        -------
        ReportMark or None
            Caption file, category (chapter title), subcategory (label and title) and labels (product id, file
            kind); for a pattern these are functions of the wildcards. ``None`` if no catalogued file matches.
        """
        rel_path = str(rel_path)
        if "{" not in rel_path:
            e = self.by_file.get(rel_path)
            if e is None:
                return None
            return ReportMark(
                caption=str(self.captions_dir / f"{e['id']}.rst"),
                category=self.titles[e["chapter"]],
                subcategory=f"{e['label']}: {e['title']}",
                labels=self._labels(e, rel_path),
            )
        names = re.findall(r"\{(\w+)(?:,[^}]*)?\}", rel_path)
        regex = re.compile(
            re.sub(r"\\\{(\w+)(?:,[^}]*)?\\\}", lambda m: f"(?P<{m.group(1)}>[^/]+)", re.escape(rel_path)) + "$"
        )
        matched = {}
        for f, e in self.by_file.items():
            m = regex.match(f)
            if m:
                matched[tuple(m.group(n) for n in names)] = e
        if not matched:
            return None
        # one caption file for the pattern: a Jinja choice on the wildcard values (Snakemake renders captions with Jinja)
        branches = []
        for values, e in sorted(matched.items()):
            cond = " and ".join(f"snakemake.wildcards.{n} == {v!r}" for n, v in zip(names, values))
            branches.append(("{% if " if not branches else "{% elif ") + cond + " %}" + caption_rst(e))
        text = "".join(branches) + "{% endif %}\n"
        safe = re.sub(r"[^A-Za-z0-9_.-]", "_", rel_path)
        target = self.captions_dir / f"pattern_{safe}.rst"
        if not target.exists() or target.read_text() != text:
            from analysis.report.io import atomic_path

            with atomic_path(target) as tmp:
                tmp.write_text(text)

        def pick(wildcards):
            return matched[tuple(str(wildcards[n]) for n in names)]

        return ReportMark(
            caption=str(target),
            category=lambda wildcards: self.titles[pick(wildcards)["chapter"]],
            subcategory=lambda wildcards: f"{pick(wildcards)['label']}: {pick(wildcards)['title']}",
            labels=lambda wildcards: self._labels(pick(wildcards), rel_path),
        )

    def _labels(self, entry: dict, rel_path: str) -> dict:
        return {"product": entry["id"], "file": self._kind(rel_path)}

    @staticmethod
    def _kind(rel_path: str) -> str:
        suffix = Path(rel_path).suffix.lower()
        return {
            ".png": "figure (PNG)",
            ".svg": "figure (SVG)",
            ".csv": "table (CSV)",
            ".md": "table (Markdown)",
            ".json": "data (JSON)",
            ".html": "page (HTML)",
            ".npz": "data (NPZ)",
        }.get(suffix, suffix.lstrip(".") or "file")
