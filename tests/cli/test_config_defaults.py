"""The config defaults live in the JSON schemas (workflow/schemas/*.schema.yaml, ``default:``), filled in by
``analysis.config.validate_config`` (the CLI) exactly as by Snakemake's ``snakemake.utils.validate`` (the workflow).

The expectations are the defaults the code used before they moved into the schemas (issue 12, item 2), copied
from the ``.get(key, default)`` calls of commit 658b743: ``git show 658b743:<file>`` for the files named.
"""

import copy
from pathlib import Path

import pytest
from snakemake.utils import validate as snakemake_validate

from analysis.config import load_yaml, validate_config

ROOT = Path(__file__).resolve().parents[2]
SCHEMAS = ROOT / "workflow" / "schemas"

# (section or None for the top level, key path, the default in the code before, where it was)
OLD_DEFAULTS = [
    (None, ("reports_dir",), "reports", "workflow/rules/common.smk"),
    (None, ("logs_dir",), "logs", "workflow/rules/common.smk"),
    (None, ("workflow", "batch_record_s"), 600.0, "workflow/rules/common.smk"),
    (None, ("workflow", "batch_max_runs"), 64, "workflow/rules/common.smk"),
    ("processing", ("interim_dir",), "data/interim", "workflow/rules/processing_common.smk"),
    ("processing", ("processed_dir",), "data/processed", "workflow/rules/processing_common.smk"),
    ("processing", ("main_distortion",), "d19", "workflow/rules/processing_common.smk"),
    ("processing", ("transfer", "settle_s"), 0.0, "workflow/scripts/processing_transfer.py"),
    ("processing", ("transfer", "mode"), "trim", "workflow/scripts/processing_transfer.py"),
    ("processing", ("transfer", "freq_rtol"), 2e-3, "workflow/scripts/processing_transfer.py"),
    (
        "processing",
        ("transfer", "anti_alias"),
        {"order": 4, "cutoff_hz": 200.0},
        "workflow/scripts/processing_transfer.py",
    ),
    ("processing", ("calibration", "temperature_correction"), True, "workflow/scripts/processing_calibration.py"),
    ("processing", ("calibration", "max_rel_error"), 0.05, "workflow/scripts/processing_calibration.py"),
    # the block's own keys have defaults since b5c3eac (the values analysis/sysid/steps.py used): an absent block
    # is filled with them
    (
        "sysid",
        ("bases",),
        {"max_degree": 8, "orders": [2, 4, 6, 8, 10, 12, 14, 16], "decades": 3.0, "seed": 7},
        "workflow/rules/sysid.smk, analysis/sysid/steps.py",
    ),
    ("sysid", ("fit_processing_frds",), True, "workflow/rules/sysid.smk"),
    ("sysid", ("measured",), {}, "workflow/rules/sysid_common.smk"),
    ("simulation", ("rig_variants",), {}, "workflow/rules/sysid_common.smk"),
    ("control", ("max_harmonic",), 3, "analysis/control/products.py"),
    ("control", ("loop_overrides",), {}, "analysis/control/products.py"),
    ("control", ("table_5_2", "reference"), "uniform", "analysis/control/products.py"),
    ("control", ("root_locus", "layout"), "upstream_16", "workflow/scripts/control_root_locus.py"),
    ("control", ("root_locus", "window"), [[-1.2, 0.1], [0.0, 1.6]], "workflow/scripts/control_root_locus.py"),
    ("control", ("offset_sweep", "layout"), "upstream_16", "workflow/scripts/control_offset_sweep.py"),
    ("control", ("vane_limit", "layout"), "upstream_16", "workflow/scripts/control_vane_limit.py"),
    ("control", ("vane_limit", "n_samples"), 600, "workflow/scripts/control_vane_limit.py"),
    ("control", ("critical_amplitude", "rtol"), 0.02, "workflow/scripts/control_critical_amplitude.py"),
    ("control", ("critical_amplitude", "t_end"), 300.0, "workflow/scripts/control_critical_amplitude.py"),
]


def _config() -> dict:
    return load_yaml(ROOT / "config" / "config.yaml", what="config file")


def _section(cfg: dict, section):
    return cfg if section is None else cfg[section]


def _without_defaulted_keys(cfg: dict) -> dict:
    """The project's config with every key of OLD_DEFAULTS deleted (the innermost key of each path)."""
    cfg = copy.deepcopy(cfg)
    for section, path, _, _ in OLD_DEFAULTS:
        node = _section(cfg, section)
        for key in path[:-1]:
            node = node.get(key, {})
        node.pop(path[-1], None)
    return cfg


def _lookup(cfg: dict, section, path):
    node = _section(cfg, section)
    for key in path:
        node = node[key]
    return node


def _snakemake_validated(cfg: dict) -> dict:
    """``cfg`` validated as the workflow does (common.smk: the top level, then each stage file its section)."""
    snakemake_validate(cfg, schema=str(SCHEMAS / "config.schema.yaml"))
    for section in ("model", "control", "simulation", "processing", "sysid"):
        snakemake_validate(cfg[section], schema=str(SCHEMAS / f"{section}.schema.yaml"))
    return cfg


@pytest.mark.parametrize(
    "section, path, old, where", OLD_DEFAULTS, ids=lambda v: ".".join(v) if isinstance(v, tuple) else None
)
def test_schema_default_equals_the_codes_old_default(section, path, old, where):
    cli = validate_config(_without_defaulted_keys(_config()))
    smk = _snakemake_validated(_without_defaulted_keys(_config()))
    assert _lookup(cli, section, path) == old, f"{'.'.join(path)}: the code's default was {old!r} ({where})"
    assert _lookup(smk, section, path) == old, "Snakemake's validate fills a different default"


def test_cli_and_workflow_fill_the_same_config():
    """The CLI's validate_config and Snakemake's validate complete a config missing the optional keys identically,
    and change nothing in the project's complete config (its values are the defaults or set on purpose)."""
    assert validate_config(_without_defaulted_keys(_config())) == _snakemake_validated(
        _without_defaulted_keys(_config())
    )
    full = _config()
    assert validate_config(copy.deepcopy(full)) == _snakemake_validated(copy.deepcopy(full))


def test_missing_optional_key_validates_and_gets_its_default():
    cfg = _config()
    del cfg["processing"]["transfer"]  # a whole optional block: its keys' defaults too
    del cfg["workflow"]
    cfg["control"]["root_locus"].pop("layout")
    out = validate_config(cfg)
    assert out is cfg
    assert cfg["processing"]["transfer"] == {
        "settle_s": 0.0,
        "mode": "trim",
        "freq_rtol": 0.002,
        "anti_alias": {"order": 4, "cutoff_hz": 200.0},
    }
    assert cfg["workflow"] == {
        "batch_record_s": 600.0,
        "batch_max_runs": 64,
        "simulate_batch_record_s": 1200.0,
        "simulate_batch_max_runs": 128,
    }
    assert cfg["control"]["root_locus"]["layout"] == "upstream_16"


def test_a_set_value_is_kept_and_defaults_are_copies():
    cfg = _config()
    cfg["processing"]["transfer"] = {"mode": "strict", "anti_alias": None}
    validate_config(cfg)
    assert cfg["processing"]["transfer"]["mode"] == "strict" and cfg["processing"]["transfer"]["anti_alias"] is None
    a, b = _without_defaulted_keys(_config()), _without_defaulted_keys(_config())
    validate_config(a), validate_config(b)
    a["sysid"]["measured"]["x"] = "x.npz"
    assert b["sysid"]["measured"] == {}


def test_an_invalid_value_is_still_an_error():
    cfg = _config()
    cfg["processing"]["transfer"] = {"mode": "nearest"}
    with pytest.raises(ValueError, match=r"key 'processing\.transfer\.mode'"):
        validate_config(cfg, source="c.yaml")
