"""``stallscope`` command line. Each stage contributes a subcommand module with ``add_parser``.

A subcommand module defines ``add_parser(subparsers)`` which registers its parser and sets
``func`` (a callable taking the parsed ``argparse.Namespace`` and returning an exit code).

Shared conventions (``docs/cli.md``), defined here once:

* exit status: 0 success, :data:`EXIT_ERROR` (1) a user error or a runtime failure, :data:`EXIT_USAGE` (2) a usage
  error found by argparse, :data:`EXIT_BROKEN_PIPE` (141) stdout closed by its reader;
* ``--json [FILE]`` (:func:`add_json_option`, :func:`emit`): no value or ``-`` prints JSON on stdout instead of
  the text; ``FILE`` writes the JSON there (atomically) and prints the text;
* config files (:func:`read_config`): relative paths inside a config resolve against the config's folder
  (:func:`config_base`), never against the working directory.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from pathlib import Path

#: the subcommands: name -> (the module whose ``add_parser(subparsers)`` registers it, the one-line help of
#: ``stallscope --help``). Only the named command's module is imported (the others cost seconds of imports: scipy,
#: python-control, the model); ``stallscope --help`` lists them from this table.
SUBCOMMANDS = {
    "model": ("analysis.model.cli", "extended Hynes-Greitzer model: stall point, modes, transfer functions"),
    "control": ("analysis.control.cli", "model closed loop: stall point with a controller, eigenvalues, root locus"),
    "simulate": ("analysis.rig.cli", "rig simulator: raw instrument logs for the thesis programme"),
    "fit": ("analysis.sysid.cli", "fit a common-denominator rational model to frequency-response data (thesis App. D)"),
    "process": ("analysis.processing.cli", "process one run folder: ingest, calibrate, harmonics, spectra, run report"),
}


#: exit status of a user error (bad file, bad value) or a failure at run time
EXIT_ERROR = 1
#: exit status of a usage error (unknown option, missing argument): argparse's own
EXIT_USAGE = 2
#: exit status when the reader of stdout went away (``stallscope ... | head``): 128 + SIGPIPE, as a C tool
EXIT_BROKEN_PIPE = 141

#: keys of a config (dotted paths; ``*`` = every value of a mapping) holding a file or folder path
CONFIG_PATH_KEYS = (
    "reports_dir",
    "logs_dir",
    "data_dir",
    "simulated_dir",
    "campaign.path",
    "model.compressor",
    "model.thesis_reference",
    "simulation.campaigns_dir",
    "simulation.rig",
    "processing.interim_dir",
    "processing.processed_dir",
    "processing.compressor",
    "processing.rig",
    "control.rig",
    "control.thesis_reference",
    "sysid.measured.*",
)


def version() -> str:
    """The installed distribution's version (the package's ``__version__`` when run from a bare checkout).

    Returns
    -------
    str
        PEP 440 version text, e.g. ``"0.1.0"``.
    """
    from importlib.metadata import PackageNotFoundError, version as dist_version

    try:
        return dist_version("stallscope")
    except PackageNotFoundError:
        from analysis import __version__

        return __version__


def build_parser(commands=None) -> argparse.ArgumentParser:
    """The ``stallscope`` parser.

    Parameters
    ----------
    commands : iterable of str, optional
        The subcommands registered in full (their modules imported); the others are listed with their help only.
        Default: all of them (the whole command tree, for documentation and tests).

    Returns
    -------
    argparse.ArgumentParser
        The parser; each registered subcommand sets ``func`` (``Namespace -> exit code``).
    """
    parser = argparse.ArgumentParser(
        prog="stallscope",
        description="Rotating-stall analysis: extended Hynes-Greitzer model, rig simulator, "
        "measurement processing and system identification.",
        epilog="Exit status: 0 success, 1 error (one line on stderr), 2 usage error, 141 stdout closed by its reader.",
    )
    parser.add_argument(
        "--version", action="version", version=f"%(prog)s {version()}", help="print the installed version and exit"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    full = set(SUBCOMMANDS) if commands is None else set(commands)
    for name, (module, help_text) in SUBCOMMANDS.items():
        if name in full:
            importlib.import_module(module).add_parser(sub)
        else:  # listed by --help; a command line naming it builds it in full
            sub.add_parser(name, help=help_text, add_help=False)
    return parser


def requested_command(argv: list[str]) -> set[str]:
    """The subcommand a command line names (``{"fit"}`` for ``stallscope fit g.csv``), or none (``--help``).

    Parameters
    ----------
    argv : list of str
        The arguments after the program name.

    Returns
    -------
    set of str
        The first non-option token if it is a key of :data:`SUBCOMMANDS`, else the empty set.
    """
    for token in argv:
        if not token.startswith("-"):
            return {token} if token in SUBCOMMANDS else set()
    return set()


# ---------------------------------------------------------------------------- --json [FILE]
def add_json_option(parser, what: str = "the results") -> None:
    """Add ``--json [FILE]``: no value or ``-`` = JSON on stdout instead of the text; FILE = JSON written there.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A subcommand's parser; gets the option ``args.json`` (``None``, ``"-"`` or the file name).
    what : str
        What the JSON holds, for the help text.
    """
    parser.add_argument(
        "--json",
        nargs="?",
        const="-",
        default=None,
        metavar="FILE",
        help=f"write {what} as JSON to FILE (atomically; the text still goes to stdout), "
        "or to stdout instead of the text when FILE is '-' or left out",
    )


def check_json_target(args) -> None:
    """Refuse a ``--json FILE`` that cannot be written, before any work is done (a directory, a missing folder).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line; its ``json`` attribute is read if present.

    Raises
    ------
    ValueError
        If ``FILE`` is a directory or its folder does not exist.
    """
    target = getattr(args, "json", None)
    if target in (None, "-"):
        return
    path = Path(target)
    if path.is_dir():
        raise ValueError(f"--json {target}: expected a file to write the JSON to, found a directory")
    if not path.parent.is_dir():
        raise ValueError(
            f"--json {target}: expected a file in an existing folder, found no folder {str(path.parent)!r}"
        )


def to_json(obj) -> str:
    """``obj`` as indented JSON text; numpy scalars/arrays become numbers/lists, complex numbers ``[re, im]``.

    Parameters
    ----------
    obj : JSON-like
        Dicts, lists, numbers, strings; also numpy arrays and scalars, ``complex`` and ``Path`` values.

    Returns
    -------
    str
        JSON, indented by 2, without a final newline.

    Raises
    ------
    TypeError
        For any other type.
    """
    import numpy as np

    def default(o):
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, (np.floating, np.integer, np.bool_)):
            return o.item()
        if isinstance(o, complex):
            return [o.real, o.imag]
        if isinstance(o, Path):
            return str(o)
        raise TypeError(f"not JSON serialisable: {type(o).__name__}")

    return json.dumps(obj, indent=2, default=default)


def write_stdout(text: str, chunk: int = 1 << 16) -> None:
    """Write to stdout in pieces of ``chunk`` characters, flushed one by one.

    A reader that goes away early (``| head``) then shows as a ``BrokenPipeError`` on the next piece: one huge write
    into a pipe can report success for the part the pipe took (seen on Linux sandboxes), so ``main`` would not know.

    Parameters
    ----------
    text : str
        What to print (written as is, no newline added).
    chunk : int
        Characters per write.
    """
    for start in range(0, len(text), chunk):
        sys.stdout.write(text[start : start + chunk])
        sys.stdout.flush()


def emit(args, obj, text: str) -> int:
    """Print the result: JSON on stdout (``--json`` / ``--json -``), or the text (and the JSON into ``--json FILE``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (its ``json`` attribute, :func:`add_json_option`).
    obj : JSON-like
        The result as :func:`to_json` writes it.
    text : str
        The result as text for people (a newline is added).

    Returns
    -------
    int
        0, the exit status of a command that succeeded.
    """
    target = getattr(args, "json", None)
    if target == "-":
        write_stdout(to_json(obj) + "\n")
        return 0
    if target is not None:
        from analysis.report.io import atomic_path

        with atomic_path(Path(target)) as tmp:
            tmp.write_text(to_json(obj) + "\n")
    write_stdout(text + "\n")
    return 0


# ---------------------------------------------------------------------------- config files
def config_base(config_path) -> Path:
    """The folder relative paths in a config file resolve against (absolute).

    The config file's own folder; for a workflow's ``config/`` folder (a ``Snakefile`` beside it, as
    ``config/config.yaml`` of this repository), the workflow's folder, which is where Snakemake resolves the same
    paths -- so the committed config means the same files on the command line and in the workflow, from any
    working directory.

    Parameters
    ----------
    config_path : str or Path
        The config file.

    Returns
    -------
    Path
        The folder, absolute.
    """
    folder = Path(config_path).resolve().parent
    if (folder.parent / "Snakefile").is_file():
        return folder.parent
    return folder


def resolve_config_paths(cfg: dict, base) -> dict:
    """A copy of ``cfg`` with the relative paths of :data:`CONFIG_PATH_KEYS` made absolute against ``base``.

    Parameters
    ----------
    cfg : dict
        A config (sections as in ``config/config.yaml``); not changed. Keys of :data:`CONFIG_PATH_KEYS` that it
        lacks are skipped; non-string and empty values are left as they are.
    base : str or Path
        The folder the relative paths resolve against (:func:`config_base`).

    Returns
    -------
    dict
        A deep copy with those paths as absolute strings.
    """
    import copy

    out = copy.deepcopy(cfg)
    base = Path(base)
    for dotted in CONFIG_PATH_KEYS:
        *parents, leaf = dotted.split(".")
        node = out
        for key in parents:
            node = node.get(key) if isinstance(node, dict) else None
            if node is None:
                break
        if not isinstance(node, dict):
            continue
        for key in list(node) if leaf == "*" else [leaf]:
            value = node.get(key)
            if isinstance(value, str) and value and not Path(value).is_absolute():
                node[key] = str(base / value)
    return out


def read_config(path) -> dict:
    """Read and validate a config file (:func:`analysis.config.load_config`), paths resolved (:func:`config_base`).

    Parameters
    ----------
    path : str or Path
        The config file.

    Returns
    -------
    dict
        The validated config (schema defaults filled in) with the paths of :data:`CONFIG_PATH_KEYS` absolute.
    """
    from analysis.config import load_config

    return resolve_config_paths(load_config(path), config_base(path))


# ---------------------------------------------------------------------------- errors
def error_message(exc: BaseException) -> str:
    """One line for an expected error: ``OSError`` as ``<file>: <reason>``, others as their message.

    Parameters
    ----------
    exc : BaseException
        The error caught by :func:`main`.

    Returns
    -------
    str
        The message on one line (runs of whitespace, newlines included, as one space).
    """
    if isinstance(exc, OSError) and exc.filename is not None:
        names = f"{exc.filename} -> {exc.filename2}" if exc.filename2 is not None else f"{exc.filename}"
        return f"{names}: {exc.strerror or exc}"
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())  # one line, even for a message with newlines (pandas, h5py)


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout already closed or not a real file
        pass


def main(argv: list[str] | None = None) -> int:
    """Run one command and return its exit status.

    User errors print ``stallscope: error: <message>`` (one line) on stderr and return :data:`EXIT_ERROR`;
    argparse's usage errors exit with :data:`EXIT_USAGE`; a closed stdout returns :data:`EXIT_BROKEN_PIPE` quietly.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: the command's own, :data:`EXIT_ERROR`, :data:`EXIT_BROKEN_PIPE` or 130 (interrupted).

    Raises
    ------
    SystemExit
        From argparse: ``--help``, ``--version`` (status 0) and usage errors (:data:`EXIT_USAGE`).
    """
    import yaml

    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(requested_command(argv))
    args = parser.parse_args(argv)
    try:
        check_json_target(args)
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a broken pipe shows here, not at interpreter exit
        return code
    except BrokenPipeError:  # `stallscope ... | head`: the reader has what it wanted
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt:
        print("stallscope: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, yaml.YAMLError) as exc:  # expected errors: one line, no traceback
        print(f"stallscope: error: {error_message(exc)}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
