"""Files the library needs at run time, shipped inside the package (found through :mod:`importlib.resources`).

One copy of each file, where the workflow and the users expect it; the folders here are **symbolic links** to
the repository's folders, and setuptools copies the linked files into the wheel at build time
(``[tool.setuptools.package-data]`` in pyproject.toml):

==========================  ========================  ==========================================
package folder              links to                  holds
==========================  ========================  ==========================================
``compressors/``            ``config/compressors/``   compressor descriptions (default: Table 3.2)
``rigs/``                   ``config/rigs/``          rig descriptions (default: MIT three-stage)
``schemas/``                ``workflow/schemas/``     the config's JSON schemas (YAML)
==========================  ========================  ==========================================

So an edit of ``config/rigs/mit_three_stage.yaml`` or of a schema is the package's too: nothing to keep in
sync (``tests/cli/test_config_loader.py`` checks the links, ``tests/cli/test_wheel_install.py`` the wheel's
files). An installed wheel has only these; a path given by the user (``--compressor FILE``, a config's
``model.compressor``) always wins over the packaged default.
"""

from __future__ import annotations

from importlib.resources import files
from importlib.resources.abc import Traversable

__all__ = ["MIRRORS", "resource", "default_compressor", "default_rig", "schema"]

#: package folder -> the repository folder it links to (relative to the repository root)
MIRRORS: dict[str, str] = {"compressors": "config/compressors", "rigs": "config/rigs", "schemas": "workflow/schemas"}


def resource(relpath: str) -> Traversable:
    """The packaged file ``relpath`` (e.g. ``"rigs/mit_three_stage.yaml"``).

    Parameters
    ----------
    relpath : str
        Path inside the package, ``/``-separated, starting with a folder of :data:`MIRRORS`.

    Returns
    -------
    importlib.resources.abc.Traversable
        The file (readable with ``read_text``; a real path in a checkout or an unpacked wheel).

    Raises
    ------
    FileNotFoundError
        If the package holds no such file (``filename`` is where it was looked for).
    """
    node = files(__name__)
    for part in relpath.split("/"):
        node = node / part
    if not node.is_file():
        raise FileNotFoundError(2, "packaged resource missing (broken installation?)", str(node))
    return node


def default_compressor() -> Traversable:
    """The MIT three-stage compressor description (thesis Table 3.2).

    Returns
    -------
    importlib.resources.abc.Traversable
        ``compressors/mit_three_stage.yaml`` (read by :meth:`analysis.model.Compressor.from_yaml`).
    """
    return resource("compressors/mit_three_stage.yaml")


def default_rig() -> Traversable:
    """The MIT three-stage rig description (thesis §2.3).

    Returns
    -------
    importlib.resources.abc.Traversable
        ``rigs/mit_three_stage.yaml``.
    """
    return resource("rigs/mit_three_stage.yaml")


def schema(section: str) -> Traversable:
    """The JSON schema (YAML) of a config section.

    Parameters
    ----------
    section : str
        ``"config"`` (the top level), ``"model"``, ``"simulation"``, ``"processing"``, ``"sysid"`` or
        ``"control"``.

    Returns
    -------
    importlib.resources.abc.Traversable
        ``schemas/<section>.schema.yaml``.

    Raises
    ------
    FileNotFoundError
        If there is no schema of that name.
    """
    return resource(f"schemas/{section}.schema.yaml")
