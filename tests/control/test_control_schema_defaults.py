"""The defaults of the ``control:`` config section live in workflow/schemas/control.schema.yaml (``default:``),
filled in by ``analysis.config.validate_config`` (the CLI; the workflow, workflow/rules/common.smk) exactly as by
Snakemake's ``snakemake.utils.validate``.

The expectations are the defaults the code used before they moved into the schema (issue 12, item 2), copied
from the ``.get(key, default)`` calls of commit 77b43a1: ``git show 77b43a1:<file>`` for the files named. Two
are not literally the old call's default: ``extra_controllers`` was ``.get("extra_controllers")`` (None), which
``controllers_from_config`` read as ``extra or {}`` (no extra controllers), so the schema says ``{}``; and
``search.flow_range`` was the tuple ``(0.40, 0.52)``, the schema's list is passed through ``tuple(...)``.
The pattern is tests/cli/test_config_defaults.py (whose control keys, max_harmonic, loop_overrides and
table_5_2.reference, are not repeated here).
"""

import copy

import pytest
from schema_defaults import project_config, snakemake_filled

from analysis.config import validate_config

# (key path inside control:, "*" = every entry of a mapping or list; the default in the code before; where)
OLD_DEFAULTS = [
    (("extra_controllers",), {}, "analysis/control/products.py (None, read as `extra or {}`)"),
    (("search", "flow_range"), (0.40, 0.52), "analysis/control/products.py, analysis/control/cli.py"),
    (("search", "step"), 0.01, "analysis/control/products.py, analysis/control/cli.py"),
    (("search", "xtol"), 1e-5, "analysis/control/products.py, analysis/control/cli.py"),
    (("table_5_2", "rows", "*", "layout"), "upstream_16", "analysis/control/products.py"),
    (("layouts", "upstream_16", "sensors"), "rig", "analysis/control/controllers.py"),
    (("layouts", "rotor1_8", "sensors"), "rig", "analysis/control/controllers.py"),  # a ring in the config
    (("layouts", "*", "actuators"), "rig", "analysis/control/controllers.py"),
    (("layouts", "upstream_8", "sensors", "first_angle_deg"), 0.0, "analysis/control/controllers.py"),
]


def _children(node, key):
    if key != "*":
        return [node[key]]
    return list(node.values()) if isinstance(node, dict) else list(node)


def _nodes(node, path):
    """Every node the key path reaches from ``node`` (``"*"`` fans out)."""
    nodes = [node]
    for key in path:
        nodes = [child for n in nodes for child in _children(n, key)]
    return nodes


def _without_defaulted_keys(cfg: dict) -> dict:
    """The project's config with every key of OLD_DEFAULTS deleted from ``control:`` (the innermost key of each
    path)."""
    cfg = copy.deepcopy(cfg)
    for path, _, _ in OLD_DEFAULTS:
        for parent in _nodes(cfg["control"], path[:-1]):
            parent.pop(path[-1], None)
    return cfg


def _snakemake_validated(cfg: dict) -> dict:
    return snakemake_filled(cfg, "control")


def _as_code_reads(value):
    """A pair of numbers (``search.flow_range``) as the code reads it, ``tuple(...)``; anything else as it is."""
    return tuple(value) if isinstance(value, list) and len(value) == 2 and not isinstance(value[0], list) else value


@pytest.mark.parametrize("path, old, where", OLD_DEFAULTS, ids=[".".join(d[0]) for d in OLD_DEFAULTS])
def test_schema_default_equals_the_codes_old_default(path, old, where):
    cli = validate_config(_without_defaulted_keys(project_config()))
    smk = _snakemake_validated(_without_defaulted_keys(project_config()))
    for filled, who in ((cli, "validate_config"), (smk, "Snakemake's validate")):
        values = _nodes(filled["control"], path)
        assert values, f"{'.'.join(path)}: nothing there"
        for value in values:
            assert _as_code_reads(value) == old, f"{'.'.join(path)} ({who}): the code's default was {old!r} ({where})"


def test_cli_and_workflow_fill_the_same_control_section():
    """Both validators complete the control section identically: with the defaulted keys missing, and the
    project's config as it is (the keys it leaves out, such as most rows' ``layout``, filled in)."""
    for cfg in (_without_defaulted_keys(project_config()), project_config()):
        cli = validate_config(copy.deepcopy(cfg))["control"]
        assert cli == _snakemake_validated(copy.deepcopy(cfg))["control"]


def test_a_set_value_is_kept():
    cfg = project_config()
    cfg["control"]["table_5_2"]["rows"][0]["layout"] = "upstream_8"
    cfg["control"]["search"] = {"step": 0.005}
    control = validate_config(cfg)["control"]
    assert control["table_5_2"]["rows"][0]["layout"] == "upstream_8"
    assert control["search"] == {"step": 0.005, "flow_range": [0.40, 0.52], "xtol": 1e-5}


def test_station_has_no_default_but_is_required():
    """``layouts.<name>.station`` was read with ``.get(.., "measurement")``; the schema requires it, so a layout
    without it is an error naming the key, not a silent default."""
    cfg = project_config()
    del cfg["control"]["layouts"]["upstream_16"]["station"]
    with pytest.raises(ValueError, match=r"control\.layouts\.upstream_16.*station"):
        validate_config(cfg, source="c.yaml")
