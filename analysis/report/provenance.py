"""Provenance of a report: campaign, configuration hash, git commit, package versions, date.

Everything is read at build time from the running environment: nothing here is a stored expectation.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["config_hash", "git_commit", "package_versions", "provenance"]

#: distributions whose versions produced the numbers (the package itself first)
PACKAGES = (
    "stallscope",
    "numpy",
    "scipy",
    "pandas",
    "h5py",
    "matplotlib",
    "control",
    "snakemake",
    "jinja2",
    "PyYAML",
    "jsonschema",
)


def config_hash(config: dict) -> str:
    """SHA-256 (first 16 hex digits) of the configuration as canonical JSON (sorted keys, no whitespace).

    Parameters
    ----------
    config : dict
        The merged workflow configuration (values JSON cannot hold are hashed as their ``str``).

    Returns
    -------
    str
        16 lower-case hexadecimal digits.
    """
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def git_commit(repo: str | Path) -> str:
    """``<commit> (branch)`` of the checkout at ``repo``, ``+ uncommitted changes`` when dirty; why not, otherwise.

    Parameters
    ----------
    repo : str or Path
        A folder of the checkout (``git -C repo``).

    Returns
    -------
    str
        The commit's first 12 hex digits, `` (<branch>)`` unless the head is detached, `` + uncommitted changes``
        when tracked files differ; ``unknown (...)`` saying why when git cannot run or ``repo`` is no checkout.
    """

    def git(*args):
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, timeout=20)

    try:
        head = git("rev-parse", "HEAD")
    except (OSError, subprocess.SubprocessError) as exc:
        return f"unknown (git not runnable: {exc})"
    if head.returncode != 0:
        return "unknown (not a git checkout)"
    commit = head.stdout.strip()
    branch = git("rev-parse", "--abbrev-ref", "HEAD").stdout.strip()
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    return (
        commit[:12]
        + (f" ({branch})" if branch and branch != "HEAD" else "")
        + (" + uncommitted changes" if dirty else "")
    )


def package_versions(names=PACKAGES) -> list[tuple[str, str]]:
    """``[(name, version)]`` of the installed distributions (``not installed`` when absent), Python first.

    Parameters
    ----------
    names : iterable of str
        Distribution names (default :data:`PACKAGES`).

    Returns
    -------
    list of (str, str)
        ``("python", <version>)``, then ``(name, version)`` per name in the given order.
    """
    out = [("python", platform.python_version())]
    for name in names:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "not installed"))
    return out


def provenance(
    campaign: dict | None = None,
    config: dict | None = None,
    repo: str | Path | None = None,
    now: _dt.datetime | None = None,
) -> dict:
    """The provenance block: ``{"items": [(key, value)], "packages": [(name, version)]}``.

    Parameters
    ----------
    campaign : dict, optional
        ``{"name", "kind", "raw"}`` of the campaign processed (the item lines ``campaign`` and ``raw logs``).
    config : dict, optional
        The merged configuration (:func:`config_hash`); ``not given`` without it.
    repo : str or Path, optional
        The workflow's checkout (:func:`git_commit`); ``not given`` without it.
    now : datetime.datetime, optional
        The build time shown (timezone-aware, UTC); default the current time.

    Returns
    -------
    dict
        ``items``: list of (label, text) pairs (campaign, raw logs, configuration hash, git commit, built);
        ``packages``: :func:`package_versions`.
    """
    now = now or _dt.datetime.now(_dt.timezone.utc)
    items = []
    if campaign:
        items.append(("campaign", f"{campaign.get('name')} ({campaign.get('kind')})"))
        items.append(("raw logs", str(campaign.get("raw"))))
    items.append(
        (
            "configuration hash",
            config_hash(config) + " (SHA-256 of the merged config)" if config is not None else "not given",
        )
    )
    items.append(("git commit", git_commit(repo) if repo is not None else "not given"))
    items.append(("built", now.strftime("%Y-%m-%d %H:%M UTC")))
    return {"items": items, "packages": package_versions()}
