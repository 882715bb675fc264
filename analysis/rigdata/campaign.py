"""Where a campaign lives: a *recorded* campaign (a lab's logs, anywhere on disk, never written) or a
*simulated* one (written by the rig simulator into its own tree).

The config names the campaign to process in one line (``docs/raw-formats.md``, "Campaign layout")::

    campaign: {kind: simulated, name: thesis}            # <simulated_dir>/thesis/{raw,truth}, sheet config/campaigns/thesis.tsv
    campaign: {kind: recorded, path: data/raw/sample}     # <path>/runs.tsv + <path>/<run_id>/...; named by its folder

:func:`resolve_campaign` turns that into a :class:`CampaignLayout`; :func:`check_outputs_outside` refuses any
output path that could land inside a recorded campaign (the workflow calls it on every rule's outputs before a
job runs). Nothing here reads a raw file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

__all__ = ["CampaignError", "CampaignLayout", "resolve_campaign", "check_outputs_outside", "KINDS"]

KINDS = ("simulated", "recorded")


class CampaignError(ValueError):
    """The campaign configuration is impossible or unsafe (e.g. an output would land in a recorded campaign)."""


@dataclass(frozen=True)
class CampaignLayout:
    """Resolved locations of one campaign.

    Attributes
    ----------
    name : str
        Campaign name (output folders ``data/interim/<name>/``, ``data/processed/<name>/``).
    kind : {"simulated", "recorded"}
    raw : Path
        The folder of run folders (``<raw>/<run_id>/manifest.yaml``); read-only for ``recorded``.
    run_sheet : Path
        The run sheet read at parse time: ``<raw>/runs.tsv`` (recorded) or the committed
        ``<campaigns_dir>/<name>.tsv`` (simulated; the simulator copies it to ``<raw>/runs.tsv``).
    truth : Path or None
        The simulator's ground truth (``simulated`` only); never read by the analysis, only by validation code.
    """

    name: str
    kind: str
    raw: Path
    run_sheet: Path
    truth: Path | None

    @property
    def recorded(self) -> bool:
        return self.kind == "recorded"


def resolve_campaign(config: dict, root: str | os.PathLike = ".") -> CampaignLayout:
    """The campaign the config asks for (top-level key ``campaign``), paths relative to ``root``.

    Parameters
    ----------
    config : dict
        The config, validated (:func:`analysis.config.validate_config` or Snakemake's ``validate`` of the top
        level); reads ``campaign`` (``kind``; ``path`` for recorded, ``name`` for simulated), and for a simulated
        campaign ``simulated_dir`` and ``simulation.campaigns_dir``.
    root : str or os.PathLike
        Folder that relative paths resolve against (the workflow's folder).

    Returns
    -------
    CampaignLayout
        Name, kind, raw folder, run sheet and truth folder (``None`` for a recorded campaign).

    Raises
    ------
    CampaignError
        Unknown kind, a recorded campaign without ``path`` or whose folder/run sheet does not exist, a
        simulated campaign whose run sheet is not committed.
    """
    root = Path(root)
    spec = config.get("campaign")
    if not isinstance(spec, dict):
        raise CampaignError(
            f"config key 'campaign': expected a mapping {{kind: simulated|recorded, ...}}, found {spec!r}"
        )
    kind = spec.get("kind")  # required by config.schema.yaml: no default kind
    if kind not in KINDS:
        raise CampaignError(f"config key 'campaign.kind': expected one of {list(KINDS)}, found {kind!r}")
    if kind == "recorded":
        if not spec.get("path"):
            raise CampaignError(
                "config key 'campaign.path': expected the folder of a recorded campaign "
                "(runs.tsv and one folder per run), found none"
            )
        raw = Path(spec["path"])
        raw = raw if raw.is_absolute() else root / raw
        if not raw.is_dir():
            raise CampaignError(
                f"config key 'campaign.path': expected an existing campaign folder, found no folder {raw}"
            )
        sheet = raw / "runs.tsv"
        if not sheet.is_file():
            raise CampaignError(
                f"{sheet}: file: expected the run sheet of the recorded campaign {raw} "
                "(docs/raw-formats.md, 'Run sheet'), found no such file"
            )
        # a recorded campaign is named by its folder (a `name` merged in from the default simulated campaign by
        # `--config 'campaign={kind: recorded, path: ...}'` must not rename it)
        return CampaignLayout(raw.resolve().name, kind, raw, sheet, None)
    name = spec.get("name")
    if not name:
        raise CampaignError(
            "config key 'campaign.name': expected the name of a simulated campaign "
            "(a programme of simulation.programmes), found none"
        )
    if not config.get("simulation"):
        raise CampaignError(
            f"campaign {name!r} is simulated, but the config has no 'simulation' section (its campaigns_dir holds "
            "the committed run sheets)"
        )
    sheet = root / config["simulation"]["campaigns_dir"] / f"{name}.tsv"  # a required key of the schema
    base = root / config["simulated_dir"] / str(name)
    return CampaignLayout(str(name), kind, base / "raw", sheet, base / "truth")


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.relative_to(folder)
        return True
    except ValueError:
        return False


def _static_prefix(pattern: str) -> str:
    """The part of an output pattern before its first wildcard (``a/b/{run}.h5`` -> ``a/b/``)."""
    i = pattern.find("{")
    return pattern if i < 0 else pattern[:i]


def check_outputs_outside(
    layout: CampaignLayout, outputs: Iterable[str | os.PathLike], root: str | os.PathLike = "."
) -> None:
    """Refuse outputs that could be written inside a recorded campaign.

    Parameters
    ----------
    layout : CampaignLayout
        Nothing is checked for a simulated campaign (the simulator owns its tree).
    outputs : iterable of str or path
        Output paths or patterns (wildcards ``{...}`` allowed: the static part before the first wildcard is
        checked, so ``{x}`` patterns that could expand into the campaign are refused too).
    root : str or os.PathLike
        Folder that relative outputs resolve against (the workflow's folder).

    Raises
    ------
    CampaignError
        Naming the first offending output and the campaign folder.
    """
    if not layout.recorded:
        return
    root = Path(root).resolve()
    camp = layout.raw.resolve()
    for out in outputs:
        text = str(out)
        prefix = _static_prefix(text)
        wild = prefix != text
        base = Path(prefix) if (not wild or prefix.endswith("/")) else Path(prefix).parent
        p = (base if base.is_absolute() else root / base).resolve()
        # an output inside the campaign, or a wildcard pattern whose static folder holds the campaign (it
        # could expand into it)
        if _inside(p, camp) or (wild and _inside(camp, p)):
            raise CampaignError(
                f"output {text!r} would be written inside the recorded campaign {layout.raw} "
                f"(resolved {p}); a recorded campaign is never written — move the output folders "
                "(reports_dir, logs_dir, data_dir, processing.interim_dir/processed_dir, simulated_dir) or the campaign"
            )
