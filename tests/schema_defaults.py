"""Helpers of the config-defaults tests (``tests/*/test_*_schema_defaults.py``, ``tests/cli/test_config_defaults.py``).

The defaults of the config live in the JSON schemas (``workflow/schemas/*.schema.yaml``, ``default:``); the tests
delete keys from the project's config and check what the two validators fill in: the CLI's
:func:`analysis.config.validate_config` and Snakemake's ``snakemake.utils.validate`` (what a workflow using
Snakemake's own validation would see). Importable from every test folder (``tests/`` is on ``sys.path``, as the
folder of the root ``conftest.py``).
"""

from __future__ import annotations

import copy
import functools
import operator
from pathlib import Path

from snakemake.utils import validate as snakemake_validate

from analysis.config import load_yaml, validate_config

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"


def project_config() -> dict:
    """``config/config.yaml`` as written (not validated: no defaults filled in)."""
    return load_yaml(ROOT / "config" / "config.yaml", what="config file")


def lookup(node, path):
    """``node[path[0]][path[1]]...``."""
    return functools.reduce(operator.getitem, path, node)


def without(node, paths):
    """A deep copy of ``node`` with the innermost key of each path deleted (its parent blocks kept; a missing key
    or parent mapping is no error; an integer key indexes a list)."""
    node = copy.deepcopy(node)
    for *parents, leaf in paths:
        functools.reduce(_child, parents, node).pop(leaf, None)
    return node


def _child(block, key):
    """``block[key]`` of a list, ``block.get(key, {})`` of a mapping (a missing block reads as empty)."""
    return block[key] if isinstance(block, list) else block.get(key, {})


def cli_filled(cfg: dict) -> dict:
    """``cfg`` (a whole config) as the CLI fills it: :func:`analysis.config.validate_config`, in place."""
    return validate_config(cfg)


def snakemake_filled(cfg: dict, section: str | None = None) -> dict:
    """``cfg`` (a whole config) filled in place by Snakemake's validate: the top level, then ``section`` with its
    own schema."""
    snakemake_validate(cfg, schema=str(SCHEMAS / "config.schema.yaml"))
    if section:
        snakemake_validate(cfg[section], schema=str(SCHEMAS / f"{section}.schema.yaml"))
    return cfg
