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

import pytest
from schema_defaults import project_config, snakemake_filled

from analysis.config import validate_config
from analysis.rigdata.campaign import CampaignError, resolve_campaign

# (top-level key, the default in the code before, where it was)
OLD_DEFAULTS = [
    ("simulated_dir", "data/simulated", "analysis/rigdata/campaign.py (DEFAULT_SIMULATED_DIR)"),
]


def _config_without_defaulted_keys() -> dict:
    """The project's config (config/config.yaml) with the top-level keys of OLD_DEFAULTS deleted."""
    cfg = project_config()
    for key, _, _ in OLD_DEFAULTS:
        del cfg[key]
    return cfg


@pytest.mark.parametrize("key, old, where", OLD_DEFAULTS, ids=[k for k, _, _ in OLD_DEFAULTS])
def test_schema_default_equals_the_codes_old_default(key, old, where):
    cli = validate_config(_config_without_defaulted_keys())
    # as common.smk validates the top level before it resolves the campaign
    smk = _config_without_defaulted_keys()
    snakemake_filled(smk)
    assert cli[key] == old, f"{key}: the code's default was {old!r} ({where})"
    assert smk[key] == old, "Snakemake's validate fills a different default"


def test_a_simulated_campaign_without_simulated_dir_lives_where_it_did(tmp_path):
    """Before, ``resolve_campaign`` put a simulated campaign under ``<root>/data/simulated/<name>`` when the config
    had no ``simulated_dir``; a validated config without the key resolves to the same folders."""
    cfg = validate_config(_config_without_defaulted_keys())
    cfg["campaign"] = {"kind": "simulated", "name": "ci"}
    lay = resolve_campaign(cfg, root=tmp_path)
    assert lay.raw == tmp_path / "data" / "simulated" / "ci" / "raw"
    assert lay.truth == tmp_path / "data" / "simulated" / "ci" / "truth"


def test_a_set_simulated_dir_is_kept(tmp_path):
    cfg = _config_without_defaulted_keys()
    cfg["simulated_dir"] = "elsewhere/sims"
    cfg["campaign"] = {"kind": "simulated", "name": "thesis"}
    lay = resolve_campaign(validate_config(cfg), root=tmp_path)
    assert lay.raw == tmp_path / "elsewhere" / "sims" / "thesis" / "raw"


def test_campaign_kind_has_no_default():
    """The code defaulted a missing ``campaign.kind`` to ``simulated`` (77b43a1), but the schema requires the key:
    the CLI and the workflow refuse such a config, so the code no longer assumes a kind either."""
    cfg = _config_without_defaulted_keys()
    cfg["campaign"] = {"name": "ci"}
    with pytest.raises(ValueError, match=r"key 'campaign': 'kind' is a required property"):
        validate_config(copy.deepcopy(cfg), source="c.yaml")
    with pytest.raises(CampaignError, match=r"campaign\.kind': expected one of .*, found None"):
        resolve_campaign(cfg)
