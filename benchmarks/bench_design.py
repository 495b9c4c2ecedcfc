"""Benchmark: design trees parsed + validated + compiled per second on one core (issue 2 target ≥ 2,000/s).

Uses the seven reference trees when ``../shared`` is present (30–70-token designs), plus random
trees from the grammar strategies otherwise. Prints per-stage rates and their ratio to the
JSON-parse-only baseline measured in the same run (machines are noisy; ratios are stable).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

from aircraftverse.catalog import Catalog
from aircraftverse.design import compile_netlist, dumps_tree, to_sequence, tree_from_dict, validate

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO.parent / "shared" / "reference" / "aircraftverse"


def _texts() -> list[str]:
    texts = [p.read_text() for p in sorted(REFERENCE.glob("design_*/design_tree.json"))]
    if texts:
        return texts
    sys.path.insert(0, str(REPO / "tests" / "design"))
    from hypothesis import HealthCheck, given, settings

    from strategies import trees

    out: list[str] = []

    @given(trees)
    @settings(max_examples=50, database=None, suppress_health_check=list(HealthCheck))
    def collect(tree):
        out.append(dumps_tree(tree))

    collect()
    return out


def _rate(fn, items, repeat=5, min_time=0.3) -> float:
    rates = []
    for _ in range(repeat):
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < min_time:
            for x in items:
                fn(x)
            n += len(items)
        rates.append(n / (time.perf_counter() - t0))
    return statistics.median(rates)


def main() -> None:
    catalog = Catalog.load()
    texts = _texts()
    tokens = statistics.median(len(to_sequence(tree_from_dict(json.loads(t)))) for t in texts)
    base = _rate(json.loads, texts)
    parse = _rate(lambda t: tree_from_dict(json.loads(t)), texts)
    def pipeline(text):
        tree = tree_from_dict(json.loads(text))
        if validate(tree, catalog):
            raise SystemExit("benchmark designs must be valid")
        return compile_netlist(tree)

    full = _rate(pipeline, texts)
    print(f"designs: {len(texts)} (median {tokens:.0f} sequence entries)")
    print(f"json.loads only           {base:10.0f} designs/s  (baseline)")
    print(f"parse to typed tree       {parse:10.0f} designs/s  ratio {parse / base:.3f}")
    print(f"parse+validate+compile    {full:10.0f} designs/s  ratio {full / base:.3f}  (target >= 2000/s)")


if __name__ == "__main__":
    main()
