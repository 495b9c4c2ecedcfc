"""The ``aircraftverse`` command: a thin front end that finds its subcommands in this package.

Each module ``aircraftverse.cli.<name>`` that defines ``register(subparsers)`` adds one or more
subcommands; ``register`` must set ``func`` (a callable taking the parsed ``argparse.Namespace``
and returning an exit code) on every parser it creates. Modules are imported lazily enough
that a missing optional dependency only breaks its own subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from ..errors import AircraftVerseError

EXIT_USER_ERROR = 2


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="aircraftverse",
        description="Generate, evaluate and learn from AircraftVerse electric UAV designs.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code (0 ok, 1 problems found, 2 user error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USER_ERROR
    try:
        return int(args.func(args) or 0)
    except AircraftVerseError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
