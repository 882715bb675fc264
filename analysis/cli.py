"""``stallscope`` command line. Each stage contributes a subcommand module with ``add_parser``.

A subcommand module defines ``add_parser(subparsers)`` which registers its parser and sets
``func`` (a callable taking the parsed ``argparse.Namespace`` and returning an exit code).
"""

from __future__ import annotations

import argparse
import importlib
import sys

# Subcommand modules, imported lazily so that `stallscope --help` stays fast.
SUBCOMMAND_MODULES = [
    "analysis.model.cli",
    "analysis.rig.cli",
    "analysis.sysid.cli",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="stallscope",
        description="Rotating-stall analysis: extended Hynes-Greitzer model, rig simulator, "
        "measurement processing and system identification.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMAND_MODULES:
        module = importlib.import_module(name)
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:  # domain errors: one clear line, non-zero exit
        print(f"stallscope: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
