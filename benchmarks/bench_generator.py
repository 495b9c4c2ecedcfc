"""Benchmark: designs generated + compiled per second on one core (issue 3 target ≥ 1,000/s).

Stages, each over the same design indices (seed 0, k = 1 … N), median of 5 repeats:

* ``raw draw``           one raw tree per call (no rejection, no sizing);
* ``design``             accepted design: rejection sampling + fuselage sizing (what ``Generator.design`` does);
* ``design + compile``   the same, plus the netlist (``Generator.draw(compile=True)``) — the target;
* ``+ serialise``        plus the text of the three files the CLI writes (tree, sequence, netlist).

Baseline in the same process: the ``raw draw`` stage with an unbuffered random stream (one numpy
call per random number instead of blocks of 64), which is how a straightforward port would draw.
Ratios against it are stable across machines; the absolute rates are not. (Per accepted design the
fixed costs — seeding from (seed, k), rejection, sizing — and above all compiling dominate.)

Usage: ``.venv/bin/python benchmarks/bench_generator.py [N]`` (N = 2000 by default, ~15 s).
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import numpy as np

from aircraftverse.design import generator as gmod
from aircraftverse.design.generator import Generator
from aircraftverse.design.sequence import dumps_sequence
from aircraftverse.design.tree_io import dumps_tree

TARGET = 1_000.0


def _pin_one_core() -> str:
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}"
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return "not pinned"


def _rate(fn, n: int, repeat: int = 5) -> float:
    rates = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(n)
        rates.append(n / (time.perf_counter() - t0))
    return statistics.median(rates)


class _UnbufferedStream(gmod.RandomStream):
    """Baseline: one numpy call per random number (what a direct port would do)."""

    __slots__ = ()

    def random(self) -> float:
        return float(self.rng.random())


def main(argv: list[str]) -> None:
    n = int(argv[1]) if len(argv) > 1 else 2000
    where = _pin_one_core()
    gen = Generator()

    def raw(count):
        stream = gmod.RandomStream(np.random.default_rng(0))
        for i in range(count):
            gen.draw_tree(stream, "raw")

    def design(count):
        for k in range(1, count + 1):
            gen.draw(0, k)

    def design_compile(count):
        for k in range(1, count + 1):
            gen.draw(0, k, compile=True)

    def serialise(count):
        for k in range(1, count + 1):
            d = gen.draw(0, k, compile=True)
            dumps_tree(d.tree), dumps_sequence(d.tree), d.netlist.dumps()

    def raw_unbuffered(count):
        stream = _UnbufferedStream(np.random.default_rng(0))
        for i in range(count):
            gen.draw_tree(stream, "raw")

    design(50)  # warm the per-class plans and imports
    base = _rate(raw_unbuffered, n)
    rows = [
        ("raw draw, unbuffered stream (baseline)", base),
        ("raw draw", _rate(raw, n)),
        ("design (rejection + sizing)", _rate(design, n)),
        ("design + compile  [target]", _rate(design_compile, n)),
        ("design + compile + serialise 3 files", _rate(serialise, n)),
    ]
    print(f"bench_generator: {n} designs per repeat, median of 5, {where}, numpy {np.__version__}")
    print(f"{'stage':40s} {'designs/s':>10s} {'× baseline':>11s}")
    for label, rate in rows:
        print(f"{label:40s} {rate:10.0f} {rate / base:11.2f}")
    target_rate = rows[3][1]
    verdict = "meets" if target_rate >= TARGET else "MISSES"
    print(f"design + compile: {target_rate:.0f}/s {verdict} the target of {TARGET:.0f}/s on one core")


if __name__ == "__main__":
    main(sys.argv)
