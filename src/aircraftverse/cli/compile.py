"""``aircraftverse compile``: compile the flight-dynamics kernels now, once per machine, not in the first build."""

from __future__ import annotations

import sys


def register(subparsers) -> None:
    """Add the ``compile`` subcommand."""
    p = subparsers.add_parser(
        "compile",
        help="compile the flight-dynamics kernels once per machine (a build does it otherwise)",
        description="Compile the numba kernels of the flight-dynamics model and trim solver into numba's disk "
                    "cache, two processes at once, so that the first design of a build does not wait for them. "
                    "`make setup` runs it; `build` runs it before its first design when it has not run.",
    )
    p.add_argument("--force", action="store_true", help="compile (or load) them even when the stamp says done")
    p.add_argument("--processes", type=int, choices=(1, 2), default=2, help="processes compiling at once (default 2)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..physics import _kernels
    from ..physics.warmup import compile_kernels, kernels_compiled

    if not _kernels.AVAILABLE:
        print("numba is not available: the flight-dynamics kernels run as plain Python (nothing to compile)",
              file=sys.stderr)
        return 0
    if kernels_compiled() and not args.force:
        print("the flight-dynamics kernels are compiled already (--force to do it again)", file=sys.stderr)
        return 0
    seconds = compile_kernels(processes=args.processes, quiet=False)
    print(f"compiled the flight-dynamics kernels in {seconds:.0f} s", file=sys.stderr)
    return 0
