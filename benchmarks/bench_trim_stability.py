"""Well-posed labels: how far a 1e-12 relative perturbation of a design's flight model moves its metrics.

For generated designs of one seed (k = 1, 2, …) this builds each design's flight model as the pipeline
does (placement, meshes, mass properties, drag areas → :func:`model_from_assembly`), keeps those that
trim at least one speed, and sweeps each twice more: once as it is and once with every input number of
the model (mass, centre of gravity, inertia tensor, drag areas and centre, each rotor's position) scaled
by (1 + 1e-12·u), u uniform in [−1, 1] from a seeded generator. It prints, over the flying designs, the
largest relative change of ``Hover_Time``, ``Max_Distance`` and ``Max_Speed`` and how many designs move
by more than 1e-6 relative (issue #25's target: 0 of ≥ 300), the worst designs, and the median sweep time.

Resumable: every design's result is appended to ``--out`` (JSON lines) as it is measured; a rerun with
the same options skips the designs already there.

Usage: python benchmarks/bench_trim_stability.py [--flying 300] [--seed 0] [--workers 2] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

METRICS = ("Hover_Time", "Max_Distance", "Max_Speed")
EPS = 1e-12
TARGET = 1e-6


def perturbed(model, rng, eps: float = EPS):
    """The model with every input number scaled by (1 + eps·u), u ~ U[−1, 1]."""
    from dataclasses import replace

    import numpy as np

    def f(x):
        x = np.asarray(x, dtype=float)
        return x * (1.0 + eps * rng.uniform(-1.0, 1.0, x.shape))

    inertia = f(model.inertia_kg_m2)
    inertia = 0.5 * (inertia + inertia.T)
    props = [replace(p, position_m=f(p.position_m)) for p in model.propellers]
    centre = None if model.drag_center_m is None else f(model.drag_center_m)
    return replace(model, mass_kg=float(f(model.mass_kg)), cg_m=f(model.cg_m), inertia_kg_m2=inertia,
                   drag_areas_m2=f(model.drag_areas_m2), drag_center_m=centre, propellers=props)


def flight_model(seed: int, k: int):
    """The flight model of generated design k of ``seed``, built as the pipeline builds it."""
    from aircraftverse.catalog import Catalog
    from aircraftverse.design import Generator, compile_netlist
    from aircraftverse.geometry.stage import build_geometry
    from aircraftverse.physics.designs import model_from_assembly

    catalog = Catalog.load()
    netlist = compile_netlist(Generator(catalog=catalog).design(seed, k), catalog)
    geo = build_geometry(netlist, catalog, n_points=0, seed=0)
    d = geo.drag
    return model_from_assembly(geo.assembly, netlist, catalog, mass_kg=geo.mass.mass_kg, cg_m=geo.mass.cg_m,
                               inertia_kg_m2=geo.mass.inertia_kg_m2,
                               drag_areas_m2=(d.X_fuseuu, d.Y_fusevv, d.Z_fuseww), drag_center_m=d.center_m)


def _measure(job) -> dict:
    seed, k = job
    import numpy as np

    from aircraftverse.physics import sweep

    out = {"k": k}
    try:
        model = flight_model(seed, k)
    except Exception as err:  # a design the chain cannot build is no data point here
        out["error"] = f"{type(err).__name__}: {err}"
        return out
    t0 = time.perf_counter()
    base = sweep(model, turns=True)
    out["sweep_s"] = time.perf_counter() - t0
    trims = np.asarray(base.trims_array())
    out["flying"] = bool(np.any(trims != 0.0))
    if not out["flying"]:
        return out
    moved = sweep(perturbed(model, np.random.default_rng([seed, k])), turns=True)
    a, b = base.output_json(), moved.output_json()
    out["base"] = {m: a[m] for m in METRICS}
    out["perturbed"] = {m: b[m] for m in METRICS}
    return out


def _rel(a: float, b: float) -> float:
    if a == b:
        return 0.0
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--flying", type=int, default=300, help="flying designs to measure")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "bench_out" / "trim_stability.jsonl"))
    args = ap.parse_args()

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = {}
    if out.is_file():
        for line in out.read_text().splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by an interrupted run: measured again
            if r.get("seed") == args.seed:
                done[r["k"]] = r

    def flying():
        return sum(1 for r in done.values() if r.get("flying"))

    k = 1
    with mp.get_context("spawn").Pool(args.workers) as pool, out.open("a") as fh:
        while flying() < args.flying:
            batch = []
            while len(batch) < 8 * args.workers:
                if k not in done:
                    batch.append((args.seed, k))
                k += 1
            for r in pool.imap(_measure, batch):
                r["seed"] = args.seed
                done[r["k"]] = r
                fh.write(json.dumps(r) + "\n")
                fh.flush()
            print(f"  {len(done)} designs, {flying()} flying", flush=True)

    rows = sorted((r for r in done.values() if r.get("flying")), key=lambda r: r["k"])[: args.flying]
    import numpy as np

    print(f"seed {args.seed}: {len(rows)} flying designs (of the first {max(r['k'] for r in rows)}), "
          f"perturbation {EPS:g} relative")
    worst = []
    for m in METRICS:
        rel = np.array([_rel(r["base"][m], r["perturbed"][m]) for r in rows])
        print(f"  {m:<13} max rel change {rel.max():.3g}, median {np.median(rel):.3g}, "
              f"designs > {TARGET:g}: {int((rel > TARGET).sum())}")
        worst += [(float(x), m, r["k"], r["base"][m], r["perturbed"][m]) for x, r in zip(rel, rows) if x > TARGET]
    for x, m, kk, a, b in sorted(worst, reverse=True)[:10]:
        print(f"    k={kk}: {m} {a:.6g} -> {b:.6g} ({x:.2g})")
    print(f"  median sweep (turns on) {1e3 * np.median([r['sweep_s'] for r in rows]):.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
