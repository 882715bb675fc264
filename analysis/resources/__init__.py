"""Files the library needs at run time, shipped inside the package (found through :mod:`importlib.resources`).

The files here are *copies* of the repository's files, which stay where the workflow and the users expect them:

==========================================  ==============================================
package resource                            repository file (what people edit)
==========================================  ==============================================
``compressors/mit_three_stage.yaml``        ``config/compressors/mit_three_stage.yaml``
``rigs/mit_three_stage.yaml``               ``config/rigs/mit_three_stage.yaml``
``schemas/<section>.schema.yaml``           ``workflow/schemas/<section>.schema.yaml``
==========================================  ==============================================

They must stay byte-identical (``tests/cli/test_resources.py`` checks it and prints the ``cp`` commands that
re-sync them). An installed wheel has only these; a path given by the user (``--compressor FILE``, a config's
``model.compressor``) always wins over the packaged default.
"""

from __future__ import annotations

from importlib.resources import files
from importlib.resources.abc import Traversable

__all__ = ["MIRRORS", "resource", "default_compressor", "default_rig", "schema"]

#: package resource -> the repository file it mirrors (paths relative to the repository root)
MIRRORS: dict[str, str] = {
    "compressors/mit_three_stage.yaml": "config/compressors/mit_three_stage.yaml",
    "rigs/mit_three_stage.yaml": "config/rigs/mit_three_stage.yaml",
    **{f"schemas/{s}.schema.yaml": f"workflow/schemas/{s}.schema.yaml"
       for s in ("config", "model", "simulation", "processing", "sysid")},
}


def resource(relpath: str) -> Traversable:
    """The packaged file ``relpath`` (e.g. ``"rigs/mit_three_stage.yaml"``); FileNotFoundError if absent."""
    node = files(__name__)
    for part in relpath.split("/"):
        node = node / part
    if not node.is_file():
        raise FileNotFoundError(2, "packaged resource missing (broken installation?)", str(node))
    return node


def default_compressor() -> Traversable:
    """The MIT three-stage compressor description (thesis Table 3.2)."""
    return resource("compressors/mit_three_stage.yaml")


def default_rig() -> Traversable:
    """The MIT three-stage rig description (thesis §2.3)."""
    return resource("rigs/mit_three_stage.yaml")


def schema(section: str) -> Traversable:
    """The JSON schema (YAML) of a config section: ``"config"`` (top level), ``"model"``, ``"simulation"``, ..."""
    return resource(f"schemas/{section}.schema.yaml")
