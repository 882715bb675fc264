"""The sysid stage's config defaults live in workflow/schemas/sysid.schema.yaml (``default:``), filled in by
``analysis.config.validate_config`` (the CLI) and by Snakemake's ``snakemake.utils.validate`` (the workflow).

The expectations are the defaults the sysid steps used before they moved into the schema (issue 12, item 2),
copied as literals from the ``.get(key, default)`` calls of commit 77b43a1:
``git show 77b43a1:analysis/sysid/steps.py`` (``sysid_bases``, ``sysid_paramid``, ``sysid_paramid_model``,
``sysid_pole_zero``, ``sysid_pole_zero_campaign``).
"""

import copy

import pytest
from schema_defaults import cli_filled, lookup, project_config, snakemake_filled, without

from analysis.config import validate_config

# (key path inside the sysid section, the default in the code before, the step that read it)
OLD_DEFAULTS = [
    (("bases", "orders"), [2, 4, 6, 8, 10, 12, 14, 16], "sysid_bases"),
    (("bases", "seed"), 7, "sysid_bases"),
    (("bases", "decades"), 3.0, "sysid_bases"),
    (("bases", "max_degree"), 8, "sysid_bases"),
    (("paramid", "confidence"), 0.95, "sysid_paramid, sysid_paramid_model"),
    (("figure_4_22", "radius"), 3.0, "sysid_pole_zero, sysid_pole_zero_campaign"),
]


def _without(cfg: dict, paths) -> dict:
    """The config without the innermost key of each sysid key path."""
    cfg = copy.deepcopy(cfg)
    cfg["sysid"] = without(cfg["sysid"], paths)
    return cfg


def _cli(cfg: dict) -> dict:
    return cli_filled(cfg)["sysid"]


def _workflow(cfg: dict) -> dict:
    return snakemake_filled(cfg, "sysid")["sysid"]


@pytest.mark.parametrize("path, old, where", OLD_DEFAULTS, ids=lambda v: ".".join(v) if isinstance(v, tuple) else None)
def test_schema_default_equals_the_steps_old_default(path, old, where):
    missing = [p for p, _, _ in OLD_DEFAULTS]
    cli = _cli(_without(project_config(), missing))
    smk = _workflow(_without(project_config(), missing))
    assert lookup(cli, path) == old, f"sysid.{'.'.join(path)}: the code's default was {old!r} ({where})"
    assert lookup(smk, path) == old, "Snakemake's validate fills a different default"
    assert type(lookup(cli, path)) is type(old)  # 3.0 stays a float, 7 an int (the CSV/JSON products print them)


def test_a_missing_bases_block_gets_every_default():
    """Without ``sysid.bases`` (optional, default {}) its keys are filled in turn, as the step needs them all."""
    expected = {path[-1]: old for path, old, _ in OLD_DEFAULTS if path[0] == "bases"}
    for fill in (_cli, _workflow):
        cfg = project_config()
        del cfg["sysid"]["bases"]
        assert fill(cfg)["bases"] == expected, fill.__name__


def test_cli_and_workflow_fill_the_same_sysid_section():
    missing = [p for p, _, _ in OLD_DEFAULTS]
    assert _cli(_without(project_config(), missing)) == _workflow(_without(project_config(), missing))
    cfg = project_config()
    del cfg["sysid"]["bases"]
    assert _cli(copy.deepcopy(cfg)) == _workflow(copy.deepcopy(cfg))


def test_a_set_value_is_kept():
    cfg = project_config()
    cfg["sysid"]["bases"] = {"max_degree": 5}
    cfg["sysid"]["figure_4_22"]["radius"] = 2.0
    out = _cli(cfg)
    assert out["bases"]["max_degree"] == 5 and out["bases"]["seed"] == 7
    assert out["figure_4_22"]["radius"] == 2.0


def test_an_invalid_value_is_still_an_error():
    cfg = project_config()
    cfg["sysid"]["paramid"]["confidence"] = 1.5
    with pytest.raises(ValueError, match=r"key 'sysid\.paramid\.confidence'"):
        validate_config(cfg, source="c.yaml")
