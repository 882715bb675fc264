"""``stallscope`` command line. Each stage contributes a subcommand module with ``add_parser``.

A subcommand module defines ``add_parser(subparsers)`` which registers its parser and sets
``func`` (a callable taking the parsed ``argparse.Namespace`` and returning an exit code).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

# Subcommand modules, imported lazily so that `stallscope --help` stays fast.
SUBCOMMAND_MODULES = [
    "analysis.model.cli",
    "analysis.control.cli",
    "analysis.rig.cli",
    "analysis.sysid.cli",
]


#: exit status of a user error (bad file, bad value) -- the same as argparse's usage errors
EXIT_ERROR = 2
#: exit status when the reader of stdout went away (``stallscope ... | head``): 128 + SIGPIPE, as a C tool
EXIT_BROKEN_PIPE = 141


def version() -> str:
    """The installed distribution's version (the package's ``__version__`` when run from a bare checkout)."""
    from importlib.metadata import PackageNotFoundError, version as dist_version

    try:
        return dist_version("stallscope")
    except PackageNotFoundError:
        from analysis import __version__

        return __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="stallscope",
        description="Rotating-stall analysis: extended Hynes-Greitzer model, rig simulator, "
        "measurement processing and system identification.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMAND_MODULES:
        module = importlib.import_module(name)
        module.add_parser(sub)
    return parser


def error_message(exc: BaseException) -> str:
    """One line for an expected error: ``OSError`` as ``<file>: <reason>``, others as their message."""
    if isinstance(exc, OSError) and exc.filename is not None:
        names = f"{exc.filename} -> {exc.filename2}" if exc.filename2 is not None else f"{exc.filename}"
        return f"{names}: {exc.strerror or exc}"
    return str(exc) or type(exc).__name__


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout already closed or not a real file
        pass


def main(argv: list[str] | None = None) -> int:
    """Run one command; user errors print ``stallscope: error: <message>`` on stderr and return 2."""
    import yaml

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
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
