"""The defaults of the ``model:`` config section live in ``workflow/schemas/model.schema.yaml`` (``default:``), filled
in by ``analysis.config.validate_config`` (the CLI) exactly as by Snakemake's ``snakemake.utils.validate`` (the
workflow); the model code reads ``cfg[key]`` (issue 12, item 2).

The expectations are the defaults the code used before they moved into the schema, copied as literals from the
``.get(key, default)`` calls of commit 77b43a1 (``git show 77b43a1:<file>`` for the files named;
``ModelSettings.from_config`` took its defaults from the dataclass fields ``d = cls()`` of the same file).
"""

import pytest
from schema_defaults import lookup, project_config, snakemake_filled, without

from analysis.config import validate_config
from analysis.model.distortion import Distortion
from analysis.model.settings import ModelSettings

# (key path inside config["model"], the default in the code before, where it was)
OLD_DEFAULTS = [
    (("steady_tolerance",), 1e-11, "analysis/model/settings.py (ModelSettings.tol)"),
    (("dynamic_head_reference",), "operating", "analysis/model/settings.py (ModelSettings.dynamic_head_reference)"),
    (("keep_tau_perturbation",), False, "analysis/model/settings.py (ModelSettings.keep_tau_perturbation)"),
    (("stall_mode_max_harmonic",), 3, "analysis/model/settings.py (ModelSettings.max_harmonic)"),
    (("dominant_zero_band",), (0.5, 1.5), "analysis/model/settings.py (ModelSettings.zero_band)"),
    (("figures", "eigenvalue_map", "max_mode_number"), 3, "analysis/model/steps.py (model_eigenvalue_map)"),
    (("distortions", "d19", "label"), "", "analysis/model/distortion.py (Distortion.from_config)"),
]

#: keys the code defaulted before (32, 16, 120.0, 180.0) that the schema requires: a config without them is refused
REQUIRED = [
    ("n_steady",),
    ("n_perturbation",),
    ("distortions", "d19", "extent_deg"),
    ("distortions", "d19", "center_deg"),
]


def _without_model(paths) -> dict:
    """The project's config without the innermost key of each path inside ``model``."""
    cfg = project_config()
    cfg["model"] = without(cfg["model"], paths)
    return cfg


def snakemake_filled_model(cfg: dict) -> dict:
    return snakemake_filled(cfg, "model")


def _plain(value):
    """Tuples as lists (a YAML default is a list; the code's ``zero_band`` default was a tuple)."""
    return list(value) if isinstance(value, tuple) else value


PATHS = [path for path, _, _ in OLD_DEFAULTS]


@pytest.mark.parametrize("path, old, where", OLD_DEFAULTS, ids=[".".join(p) for p in PATHS])
def test_schema_default_equals_the_codes_old_default(path, old, where):
    cli = validate_config(_without_model(PATHS))
    smk = snakemake_filled_model(_without_model(PATHS))
    assert lookup(cli["model"], path) == _plain(old), (
        f"model.{'.'.join(path)}: the code's default was {old!r} ({where})"
    )
    assert type(lookup(cli["model"], path)) is type(_plain(old))
    assert lookup(smk["model"], path) == _plain(old), "Snakemake's validate fills a different default"


def test_cli_and_workflow_fill_the_same_model_section():
    cli = validate_config(_without_model(PATHS))["model"]
    assert cli == snakemake_filled_model(_without_model(PATHS))["model"]
    assert validate_config(project_config())["model"] == project_config()["model"], (
        "the project's model section sets every default"
    )


def test_settings_from_a_filled_config_are_the_old_defaults():
    """A ``model:`` section holding only what the schema requires gives the settings the code defaulted to."""
    cfg = _without_model(PATHS)
    validate_config(cfg)
    settings = ModelSettings.from_config(cfg["model"])
    assert (settings.tol, settings.dynamic_head_reference, settings.keep_tau_perturbation) == (
        1e-11,
        "operating",
        False,
    )
    assert (settings.max_harmonic, settings.zero_band) == (3, (0.5, 1.5))
    assert (settings.model, settings.steady_losses) == ("xhg", "lagged")  # no config key: the class defaults
    d19 = Distortion.from_config(cfg["model"]["distortions"]["d19"])
    assert d19.label == "1.9 dynamic head, 120 deg"  # label "" -> Distortion.square's generated label


@pytest.mark.parametrize("path", REQUIRED, ids=lambda p: ".".join(p))
def test_a_required_key_is_refused_not_defaulted(path):
    with pytest.raises(ValueError, match=rf"'{path[-1]}' is a required property"):
        validate_config(_without_model([path]), source="c.yaml")
