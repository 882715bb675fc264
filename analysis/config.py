"""Reading the project's YAML files: one loader for the config, compressor and rig descriptions.

* :func:`load_yaml` — safe YAML with **duplicate keys an error** (PyYAML silently keeps the last one); every
  error is a ``ValueError`` (or ``FileNotFoundError``) whose message names the file, and the line and key.
* :func:`validate_config` — the workflow's JSON schemas (``workflow/schemas/*.schema.yaml``, shipped as package
  data, :mod:`analysis.resources`) applied to a config: the top level (a misspelt section is an error naming
  it) and every section that has a schema; an optional key missing from the config gets the schema's
  ``default:``, as Snakemake's ``snakemake.utils.validate`` sets it in the workflow (the defaults live in the
  schemas only: code reads ``cfg[key]``, never ``cfg.get(key, default)`` for a defaulted key).
* :func:`load_config` — both.
* :func:`cached_json` — a value computed once per content of what it depends on (the workflow's parse: the
  validated config, the campaign's plan), kept as JSON under ``.snakemake/stallscope/parse/``.
"""

from __future__ import annotations

import copy
import difflib
import errno
import hashlib
import json
import os
from pathlib import Path
from typing import Any

import yaml

__all__ = ["load_yaml", "validate_config", "validate_section", "load_config", "cached_json", "SECTION_SCHEMAS"]

#: config sections validated by their own schema (as the workflow does, workflow/rules/*.smk); a section of
#: the config with a packaged ``<section>.schema.yaml`` not listed here is validated too
SECTION_SCHEMAS = ("model", "simulation", "processing", "sysid", "control")


class _UniqueKeyLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """SafeLoader (libyaml's parser where available: the workflow reads every config file when it is parsed) that
    refuses a mapping with the same key twice (merge keys ``<<`` still work)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # unhashable key: the base class reports it
                    continue
                if first is not None:
                    raise _DuplicateKey(key, first, key_node.start_mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


class _DuplicateKey(Exception):
    def __init__(self, key, first, mark):
        super().__init__(key)
        self.key, self.first, self.mark = key, first, mark


def _name(path) -> str:
    return str(path)


def load_yaml(path, *, what: str = "YAML file", mapping: bool = True) -> Any:
    """Parse a YAML file safely, refusing duplicate keys.

    Parameters
    ----------
    path : str, Path or importlib.resources Traversable
        The file.
    what : str
        What the file is, for the messages (``"compressor file"``, ``"config file"``, ...).
    mapping : bool
        Require a mapping (``key: value`` lines) at the top level.

    Raises
    ------
    FileNotFoundError
        The file does not exist (``filename`` is the path; ``strerror`` says what was looked for).
    ValueError
        A directory, not UTF-8 text, not valid YAML, a duplicate key, or not a mapping; the message starts
        with the file name and gives the line (1-based) where YAML locates the problem.

    Returns
    -------
    dict or any YAML value
        The parsed document: a ``dict`` when ``mapping`` (the default), else whatever the file holds
        (``None`` for an empty file).
    """
    name = _name(path)
    if not hasattr(path, "read_text"):
        path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(errno.ENOENT, f"no such {what}", name) from None
    except IsADirectoryError:
        raise ValueError(f"{name}: expected a {what} (YAML), found a directory") from None
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"{name}: expected a {what} (YAML, UTF-8 text), found a binary or non-UTF-8 file "
            f"(byte {exc.start}: {exc.reason})"
        ) from None
    try:
        data = _parsed(text)
    except _DuplicateKey as exc:
        raise ValueError(
            f"{name}: line {exc.mark.line + 1}: duplicate key {exc.key!r} "
            f"(first at line {exc.first.line + 1}); each key may appear once"
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ValueError(f"{name}: {where}expected a {what} (YAML), found invalid YAML ({problem})") from None
    if mapping and not isinstance(data, dict):
        found = "an empty file" if data is None else f"a {type(data).__name__} ({str(data)[:40]!r})"
        raise ValueError(f"{name}: expected a {what} (YAML mapping of key: value lines), found {found}")
    return data


#: parsed YAML documents by their text (at most :data:`_PARSED_MAX`, the oldest dropped first): a batch job reads
#: the same rig and compressor descriptions for every run; each caller gets its own deep copy
_PARSED: dict[str, Any] = {}
_PARSED_MAX = 64


def _parsed(text: str) -> Any:
    """The YAML document ``text`` parsed (raises as ``yaml.load``), from :data:`_PARSED` when read before: a copy."""
    if text not in _PARSED:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader subclass)
        if len(_PARSED) >= _PARSED_MAX:
            del _PARSED[next(iter(_PARSED))]
        _PARSED[text] = data
    return copy.deepcopy(_PARSED[text])


def _load_schema(section: str) -> dict:
    from analysis import resources

    return load_yaml(resources.schema(section), what="JSON schema")


def _has_schema(section) -> bool:
    from analysis import resources

    try:
        return isinstance(section, str) and section != "config" and resources.schema(section).is_file()
    except FileNotFoundError:
        return False


def _key_path(error) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "<top level>"


def _describe(error, section_name: str | None) -> str:
    path = _key_path(error)
    if section_name and path != "<top level>":
        path = f"{section_name}.{path}"
    elif section_name:
        path = section_name
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        allowed = sorted(error.schema.get("properties", {}))
        extra = [k for k in error.instance if k not in allowed]
        hints = []
        for k in extra:
            close = difflib.get_close_matches(str(k), allowed, n=1)
            hints.append(f"{k!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        plural = "s" if len(extra) > 1 else ""
        where = f"unknown top-level section{plural}" if path == "<top level>" else f"key '{path}': unknown key{plural}"
        return f"{where} {', '.join(hints)}; expected one of {', '.join(allowed)}"
    return f"key '{path}': {error.message}"


def _validator_setting_defaults(schema: dict):
    """A jsonschema validator for ``schema`` whose ``properties`` keyword first sets each missing property that has
    a ``default`` (a copy of it), then validates; the defaults of the properties of a defaulted object are set in
    turn. The pattern of Snakemake's ``snakemake.utils.validate(..., set_default=True)`` (jsonschema FAQ), on the
    schema's own draft (2020-12 for ours, as Snakemake uses)."""
    import copy

    import jsonschema

    base = jsonschema.validators.validator_for(schema)
    validate_properties = base.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if isinstance(subschema, dict) and "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(base, {"properties": set_defaults})(schema)


def _check(instance, section: str | None, schema: dict, source) -> None:
    """Validate ``instance`` (setting defaults); raise the first problem (shallowest; an unknown key first)."""
    errors = sorted(
        _validator_setting_defaults(schema).iter_errors(instance),
        key=lambda e: (len(e.absolute_path), e.validator != "additionalProperties", list(map(str, e.absolute_path))),
    )
    if errors:
        more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
        raise ValueError(f"{source}: {_describe(errors[0], section)}{more} [schema {section or 'config'}.schema.yaml]")


#: cached values kept per kind (the newest; older ones are removed when a new one is written)
CACHE_KEEP = 16


def _json_exact(value) -> bool:
    """Whether ``value`` comes back from a JSON round trip as it is: the same types (str keys only), NaN included."""
    if isinstance(value, dict):
        return all(type(k) is str and _json_exact(v) for k, v in value.items())
    if type(value) is list:
        return all(_json_exact(v) for v in value)
    return value is None or type(value) in (str, int, float, bool)


def _stamp(package: str) -> str:
    """An installed package's identity, cheaply (no import, no metadata scan): its ``__init__``'s path, size, mtime."""
    import importlib.util

    spec = importlib.util.find_spec(package)
    origin = getattr(spec, "origin", None)
    if not origin:
        return f"{package}: not installed"
    st = os.stat(origin)
    return f"{origin} {st.st_size} {st.st_mtime_ns}"


def cached_json(folder, kind: str, key, compute, *, code=(), packages=()):
    """The JSON value of ``compute()``, computed once per content of what it depends on.

    The value is kept in ``<folder>/<kind>-<digest>.json``, the digest the SHA-256 of ``key``, of the source of
    the ``code`` files and of the installed ``packages`` (:func:`_stamp`): a change of any of them is a new
    file. A value that would not come back from JSON exactly (:func:`_json_exact`) is returned, not kept; an
    unreadable file is computed again. The workflow's parse uses it for what only its inputs' contents decide
    (the validated config, the campaign plan), so that a dry run skips the schema validator's and pandas's
    imports (~0.6 s of CPU).

    Parameters
    ----------
    folder : str, Path or None
        Where the values are kept; None: no cache (``compute()`` is returned).
    kind : str
        What the value is, the files' prefix (``"config"``, ``"plan"``).
    key : iterable of str or bytes
        Everything the value depends on besides the code (file contents, settings as JSON).
    compute : callable
        ``compute() -> value``.
    code : iterable of path
        Source files of the code computing the value.
    packages : iterable of str
        Installed packages the value depends on (``"pandas"``).

    Returns
    -------
    object
        The value (a fresh copy from JSON when it was kept before).
    """
    if folder is None:
        return compute()
    digest = hashlib.sha256()
    parts = [*key, *(Path(f).read_bytes() for f in code), *(_stamp(p) for p in packages)]
    for part in parts:
        data = part if isinstance(part, bytes) else str(part).encode()
        digest.update(len(data).to_bytes(8, "little") + data)
    path = Path(folder) / f"{kind}-{digest.hexdigest()[:32]}.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        pass
    value = compute()
    if _json_exact(value):
        _keep(path, kind, json.dumps(value))
    return value


def _keep(path: Path, kind: str, text: str) -> None:
    """Write a cached value (atomically) and drop the oldest of its kind beyond :data:`CACHE_KEEP`; a folder that
    cannot be written, or a file another process removed first, only costs the cache."""
    from analysis.report.io import atomic_path

    try:
        with atomic_path(path) as tmp:
            tmp.write_text(text, encoding="utf-8")
        kept = []
        for p in path.parent.glob(f"{kind}-*.json"):
            try:
                kept.append((p.stat().st_mtime_ns, p))
            except FileNotFoundError:
                continue
        for _, old in sorted(kept)[:-CACHE_KEEP]:
            old.unlink(missing_ok=True)
    except OSError:
        pass


def _schema_texts() -> list[bytes]:
    """Every packaged schema file, name and content (what validation depends on besides the code)."""
    from importlib.resources import files

    folder = files("analysis.resources").joinpath("schemas")
    return [p.name.encode() + b"\0" + p.read_bytes() for p in sorted(folder.iterdir(), key=lambda p: p.name)]


def validate_config(cfg: dict, source="config", cache=None) -> dict:
    """Validate a stallscope config with the workflow's schemas, filling in the schemas' defaults; return it.

    The top level is checked against ``config.schema.yaml`` (unknown sections are an error), then each section
    present in ``cfg`` that has a schema (:data:`SECTION_SCHEMAS`, or any packaged ``<section>.schema.yaml``)
    against it. Every optional key missing from ``cfg`` that its schema gives a ``default:`` is set to (a copy of)
    that default, in place, as the workflow's ``snakemake.utils.validate`` does: the CLI and the workflow see the
    same settings. ``source`` (the file) starts the message of the ``ValueError`` raised for the first problem
    found (key path, what was expected and found).

    Parameters
    ----------
    cfg : dict
        The config (sections as in config/config.yaml); completed in place.
    source : str or Path
        Where the config came from, for the messages.
    cache : str or Path, optional
        A folder of :func:`cached_json`: a config validated before (same content, schemas and code) is filled in
        from there, without the validator (the workflow's parse).

    Returns
    -------
    dict
        ``cfg`` itself, with the defaults set.
    """
    if not isinstance(cfg, dict):
        raise ValueError(f"{source}: expected a mapping of config sections, found {type(cfg).__name__}")
    if cache is None or not _json_exact(cfg):
        return _validate(cfg, source)
    key = [json.dumps(cfg), *_schema_texts()]
    done = cached_json(cache, "config", key, lambda: _validate(cfg, source), code=[__file__], packages=["jsonschema"])
    if done is not cfg:  # filled in from the cache: the same object, completed
        cfg.clear()
        cfg.update(done)
    return cfg


def _validate(cfg: dict, source) -> dict:
    """:func:`validate_config` without the cache: the top level, then each section that has a schema."""
    _check(cfg, None, _load_schema("config"), source)
    for section in list(cfg):  # after the top level, whose defaults may add a section
        if _has_schema(section):
            validate_section(section, cfg[section], source)
    return cfg


def validate_section(section: str, settings: dict, source="config") -> dict:
    """Validate one section of a config (e.g. ``"processing"``) with its schema, filling in its defaults in place.

    Parameters
    ----------
    section : str
        The section's name (its schema is ``workflow/schemas/<section>.schema.yaml``).
    settings : dict
        The section's settings; completed in place.
    source : str or Path
        Where the settings came from, for the messages.

    Returns
    -------
    dict
        ``settings`` itself, with the defaults set.

    Raises
    ------
    ValueError
        A key the schema does not know, or a value it refuses (the message names the key).
    """
    _check(settings, section, _load_schema(section), source)
    return settings


def load_config(path) -> dict:
    """Read (:func:`load_yaml`) and validate (:func:`validate_config`) a stallscope config file.

    Parameters
    ----------
    path : str or Path
        The config file (layout of ``config/config.yaml``).

    Returns
    -------
    dict
        The config with the schemas' defaults filled in; relative paths inside it are left as written
        (:func:`analysis.cli.read_config` resolves them).

    Raises
    ------
    FileNotFoundError, ValueError
        As :func:`load_yaml` and :func:`validate_config`.
    """
    return validate_config(load_yaml(path, what="config file"), source=path)
