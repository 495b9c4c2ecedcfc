"""The ``aircraftverse`` command: a thin front end that finds its subcommands in this package.

Each module ``aircraftverse.cli.<name>`` that defines ``register(subparsers)`` adds one or more
subcommands; ``register`` must set ``func`` (a callable taking the parsed ``argparse.Namespace``
and returning an exit code) on every parser it creates. Modules are imported lazily enough
that a missing optional dependency only breaks its own subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import signal
import sys
import threading

from .. import __version__
from ..errors import AircraftVerseError

EXIT_USER_ERROR = 2
#: the reader of the output went away (128 + SIGPIPE, as a shell reports a process ended by it)
EXIT_BROKEN_PIPE = 141
#: the commands that run worker pools: after a Ctrl-C they exit at once (``os._exit``)
_LEAVE_AT_ONCE = ("build", "optimize")


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit 2), as every other user error."""

    def error(self, message: str):
        self.exit(EXIT_USER_ERROR, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every registered subcommand."""
    parser = OneLineParser(
        prog="aircraftverse",
        description="Generate, evaluate and learn from AircraftVerse electric UAV designs.",
    )
    parser.add_argument("--version", action="version", version=f"aircraftverse {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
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
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed as one line
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USER_ERROR
    from .._io import set_writer

    set_writer(args.command)  # what this command writes carries its name (see _output.check_file)
    try:
        return int(args.func(args) or 0)
    except AircraftVerseError as err:
        design = getattr(args, "design", None)
        if err.file is None and isinstance(design, str):
            err.with_file(design)
        print(f"error: {_one_line(str(err))}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # the reader of our output stopped (`... | head -1`): not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's final flush must not fail again
        return EXIT_BROKEN_PIPE
    except OSError as err:  # a path of the user's that cannot be read or written
        where = f"{err.filename}: " if err.filename else ""
        print(f"error: {where}{err.strerror or err}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        # what was written is whole (atomic files, per-design folders) and the workers are stopped already
        # (pipeline.workers): leave now, without the interpreter's exit handlers, which may wait on a pool's
        # manager thread or a Dask client for a long time after a Ctrl-C
        if args.command in _LEAVE_AT_ONCE and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C now must not escape this handler
        print("interrupted", file=sys.stderr)
        sys.stdout.flush()
        sys.stderr.flush()
        if args.command in _LEAVE_AT_ONCE:
            os._exit(130)
        return 130
    finally:
        set_writer(None)


def _one_line(text: str) -> str:
    """An error message as one line of printable text: bytes of a user's file never reach the terminal raw."""
    text = " ".join(text.split("\n"))
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
