"""The config defaults of the report and raw-data code (analysis/report, analysis/rigdata) live in the schemas
(issue 12, item 2), filled in by ``analysis.config.validate_config`` (the CLI) as by Snakemake's
``snakemake.utils.validate`` (the workflow; ``workflow/rules/common.smk`` validates the top level before it calls
``resolve_campaign``).

The expectations are the defaults the code used before they moved into the schemas, copied as literals from commit
77b43a1: ``git show 77b43a1:<file>`` for the files named. Of the ``.get`` calls of analysis/report and
analysis/rigdata at that commit only ``simulated_dir`` was a config value with a default the schema did not hold;
the others read run-sheet rows, catalog entries, manifests, FRD metadata or the campaign dict the report rule
builds (not the config), or keys without a default (``campaign.path``, ``campaign.name``: errors naming the key).
"""

import copy
from pathlib import Path

import pytest
from snakemake.utils import validate as snakemake_validate

from analysis.config import load_yaml, validate_config
from analysis.rigdata.campaign import CampaignError, resolve_campaign

ROOT = Path(__file__).resolve().parents[2]
SCHEMAS = ROOT / "workflow" / "schemas"

# (key path from the top level, the default in the code before, where it was)
OLD_DEFAULTS = [
    (("simulated_dir",), "data/simulated", "analysis/rigdata/campaign.py (DEFAULT_SIMULATED_DIR)"),
]


def _config() -> dict:
    return load_yaml(ROOT / "config" / "config.yaml", what="config file")


def _without_defaulted_keys(cfg: dict) -> dict:
    """The project's config with every key of OLD_DEFAULTS deleted."""
    cfg = copy.deepcopy(cfg)
    for path, _, _ in OLD_DEFAULTS:
        node = cfg
        for key in path[:-1]:
            node = node[key]
        node.pop(path[-1], None)
    return cfg


def _lookup(cfg: dict, path):
    for key in path:
        cfg = cfg[key]
    return cfg


def _snakemake_validated(cfg: dict) -> dict:
    """``cfg`` validated as common.smk does before it resolves the campaign (the top-level schema)."""
    snakemake_validate(cfg, schema=str(SCHEMAS / "config.schema.yaml"))
    return cfg


@pytest.mark.parametrize("path, old, where", OLD_DEFAULTS, ids=lambda v: ".".join(v) if isinstance(v, tuple) else None)
def test_schema_default_equals_the_codes_old_default(path, old, where):
    cli = validate_config(_without_defaulted_keys(_config()))
    smk = _snakemake_validated(_without_defaulted_keys(_config()))
    assert _lookup(cli, path) == old, f"{'.'.join(path)}: the code's default was {old!r} ({where})"
    assert _lookup(smk, path) == old, "Snakemake's validate fills a different default"


def test_a_simulated_campaign_without_simulated_dir_lives_where_it_did(tmp_path):
    """Before, ``resolve_campaign`` put a simulated campaign under ``<root>/data/simulated/<name>`` when the config
    had no ``simulated_dir``; a validated config without the key resolves to the same folders."""
    cfg = validate_config(_without_defaulted_keys(_config()))
    cfg["campaign"] = {"kind": "simulated", "name": "ci"}
    lay = resolve_campaign(cfg, root=tmp_path)
    assert lay.raw == tmp_path / "data" / "simulated" / "ci" / "raw"
    assert lay.truth == tmp_path / "data" / "simulated" / "ci" / "truth"


def test_a_set_simulated_dir_is_kept(tmp_path):
    cfg = _config()
    cfg["simulated_dir"] = "elsewhere/sims"
    cfg["campaign"] = {"kind": "simulated", "name": "thesis"}
    lay = resolve_campaign(validate_config(cfg), root=tmp_path)
    assert lay.raw == tmp_path / "elsewhere" / "sims" / "thesis" / "raw"


def test_campaign_kind_has_no_default():
    """The code defaulted a missing ``campaign.kind`` to ``simulated`` (77b43a1), but the schema requires the key:
    the CLI and the workflow refuse such a config, so the code no longer assumes a kind either."""
    cfg = _config()
    cfg["campaign"] = {"name": "ci"}
    with pytest.raises(ValueError, match=r"key 'campaign': 'kind' is a required property"):
        validate_config(copy.deepcopy(cfg), source="c.yaml")
    with pytest.raises(CampaignError, match=r"campaign\.kind': expected one of .*, found None"):
        resolve_campaign(cfg)
