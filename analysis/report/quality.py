"""The data-quality block of the campaign report: run status, flags by type, warnings from the jobs' logs.

Reads ``reports/tables/data_quality.csv`` (written by :mod:`analysis.processing.quality`) and every
``logs/**/*.log``; nothing is recomputed. Messages are grouped by *type*: the text with the run id prefix
removed and every number replaced by ``#``, so that "hot-wire 3: 1.2 % of samples ..." and "hot-wire 7:
0.4 % of samples ..." count as one kind of flag.
"""

from __future__ import annotations

import csv
import re
from collections import OrderedDict
from collections.abc import Collection
from pathlib import Path

from analysis.report.render import relative_link

__all__ = ["message_type", "quality_summary", "scan_logs"]

#: logs named per item (run, batch) listed per message type
MAX_EXAMPLES = 8
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
_LEVEL = re.compile(r"^(WARNING|ERROR|CRITICAL)\b:?\s*(?:[\w.]+:\s)?(.*)$")
_PYWARN = re.compile(r"^.*?:\d+: (\w*Warning): (.*)$")


def message_type(text: str, run_id: str | Collection[str] | None = None) -> str:
    """A message with its run-id prefix (``run_id``, or any of several) removed and every number replaced by ``#``.

    Parameters
    ----------
    text : str
        A flag or log message (``"<run_id>: hot-wire 3: 1.2 % of samples ..."``).
    run_id : str or collection of str, optional
        The run id(s) whose ``"<run_id>: "`` prefix is removed.

    Returns
    -------
    str
        The message type (``"hot-wire #: # % of samples ..."``).
    """
    t = text.strip()
    ids = {run_id} if isinstance(run_id, str) else set(run_id or ())
    head, sep, rest = t.partition(": ")
    if sep and head in ids:
        t = rest.strip()
    return _NUMBER.sub("#", t)


def quality_summary(csv_path: str | Path, run_href: dict, page: str | Path) -> dict | None:
    """Counts, unusable runs and flag types from ``data_quality.csv``; ``None`` if the file does not exist.

    Parameters
    ----------
    csv_path : path
        ``reports/tables/data_quality.csv`` (columns run_id, kind, status, n_flags, dead_wires, unusable, flags;
        flags separated by " | ").
    run_href : dict
        run_id -> link of its report (or ``None``).
    page : path
        The page the links are written into.

    Returns
    -------
    dict or None
        ``n_runs``; ``counts`` (runs per status ``ok``, ``flagged``, ``UNUSABLE``); ``runs`` (per row: run_id,
        kind, status, flags as a list, unusable, href); ``unusable`` (the UNUSABLE runs); ``flag_types``
        (``{text, example, n, runs: [{run_id, href}]}`` per :func:`message_type`, flagging most runs first);
        ``href`` (link to the CSV). ``None`` if the file does not exist.

    Raises
    ------
    ValueError
        A missing column, naming the file.
    """
    csv_path = Path(csv_path)
    if not csv_path.exists():
        return None
    with csv_path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = {"run_id", "kind", "status", "flags", "unusable"} - set(reader.fieldnames or [])
        if missing:
            raise ValueError(f"{csv_path}: missing column(s) {sorted(missing)}")
        rows = list(reader)
    runs, types = [], OrderedDict()
    for r in rows:
        flags = [f.strip() for f in r["flags"].split(" | ") if f.strip()]
        runs.append(
            {
                "run_id": r["run_id"],
                "kind": r["kind"],
                "status": r["status"],
                "flags": flags,
                "unusable": r["unusable"],
                "href": run_href.get(r["run_id"]),
            }
        )
        for f in flags:
            key = message_type(f, r["run_id"])
            t = types.setdefault(key, {"text": key, "example": f, "n": 0, "runs": []})
            t["n"] += 1
            if r["run_id"] not in [x["run_id"] for x in t["runs"]]:
                t["runs"].append({"run_id": r["run_id"], "href": run_href.get(r["run_id"])})
    counts = {s: sum(r["status"] == s for r in runs) for s in ("ok", "flagged", "UNUSABLE")}
    return {
        "n_runs": len(runs),
        "counts": counts,
        "runs": runs,
        "unusable": [r for r in runs if r["status"] == "UNUSABLE"],
        "flag_types": sorted(types.values(), key=lambda t: (-len(t["runs"]), t["text"])),
        "href": relative_link(csv_path, page),
    }


def scan_logs(logs_dir: str | Path, page: str | Path, run_ids: Collection[str] = ()) -> dict:
    """Warnings and errors of every ``*.log`` under ``logs_dir``, grouped by message type.

    A line counts when it starts with ``WARNING``/``ERROR``/``CRITICAL`` (the workflow's logging format
    ``LEVEL logger: message``) or is a Python warning (``file:line: SomethingWarning: message``). A leading
    ``<run_id>: `` of one of ``run_ids`` is not part of the type (the same message of two runs is one type).

    Parameters
    ----------
    logs_dir : str or Path
        The jobs' log folder (``logs/``), searched recursively; a missing folder gives no groups.
    page : str or Path
        The page the links to the logs are written into.
    run_ids : collection of str
        Run ids whose ``"<run_id>: "`` prefix is removed from a message before it is typed.

    Returns
    -------
    dict
        ``n`` (lines), ``n_logs`` (logs with any), ``n_scanned``, ``groups``: ``[{level, text, example, n,
        logs: [{name, href}], n_logs}]`` errors first, then most frequent first (at most :data:`MAX_EXAMPLES`
        logs listed per group), ``dir`` (``logs_dir``).
    """
    logs_dir = Path(logs_dir)
    groups: dict = {}
    n, with_any, scanned = 0, set(), 0
    for log in sorted(logs_dir.rglob("*.log")) if logs_dir.is_dir() else []:
        scanned += 1
        try:
            lines = log.read_text(errors="replace").splitlines()
        except OSError:
            continue
        for line in lines:
            m = _LEVEL.match(line)
            level, msg = (m.group(1), m.group(2)) if m else (None, None)
            if m is None:
                w = _PYWARN.match(line)
                if w is None:
                    continue
                level, msg = w.group(1), w.group(2)
            n += 1
            with_any.add(log)
            key = (level, message_type(msg, run_ids))
            g = groups.setdefault(
                key, {"level": level, "text": key[1], "example": msg.strip(), "n": 0, "logs": [], "_seen": set()}
            )
            g["n"] += 1
            if log not in g["_seen"]:
                g["_seen"].add(log)
                if len(g["logs"]) < MAX_EXAMPLES:
                    g["logs"].append({"name": str(log.relative_to(logs_dir)), "href": relative_link(log, page)})
    out = []
    for g in groups.values():
        g["n_logs"] = len(g.pop("_seen"))
        out.append(g)
    out.sort(key=lambda g: (g["level"] not in ("ERROR", "CRITICAL"), -g["n"], g["text"]))
    return {"n": n, "n_logs": len(with_any), "n_scanned": scanned, "groups": out, "dir": str(logs_dir)}
