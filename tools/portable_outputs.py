"""Same design, same bytes on every CPU: evaluate a fixed set of designs under several CPU kernel choices.

Each *variant* is this machine with one library told to use other code paths than it would pick for this
CPU: ``OPENBLAS_CORETYPE`` (numpy's and scipy's OpenBLAS kernels: Prescott, Sandybridge, Haswell, Zen, and
the AVX-512 ones where the CPU has AVX-512), ``NPY_DISABLE_CPU_FEATURES`` (numpy's own SIMD loops) and
``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX`` (glibc's libm without its FMA variants, as on a CPU
without FMA). Every variant evaluates the same designs in a fresh process — generated designs of seed 0 with
all eight files, the over-actuated flying ones among them, and, when ``../shared`` is there, reference
designs and the SwRI example namelist on the ``fly`` path — and the file bytes are compared with the default
run's.

Usage::

    python tools/portable_outputs.py                  # every variant this CPU can run; exit 1 on a difference
    python tools/portable_outputs.py --variant blas:Sandybridge --variant libm:nofma
    python tools/portable_outputs.py --worker > hashes.json   # one run in this process's environment

The test ``tests/test_portable_outputs.py`` runs the BLAS variants (bytes must be equal) and the libm
variant (values within a stated tolerance: glibc's FMA and non-FMA routines differ in the last bit).
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import io
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
SEED = 0
#: generated designs of seed 0: the first 12, and flying ones (175 and 177 are over-actuated: their trim
#: family left the choice of trim to rounding before issue #25; 175's hover time moved 5 % with the kernel)
GENERATED_K = tuple(range(1, 13)) + (56, 57, 62, 64, 71, 175, 177)
REFERENCE_DESIGNS = ("design_1", "design_12")
#: generated designs of seed 0 whose tabular features are compared (k = 126 is one whose trim-root slack moved
#: with the BLAS kernel while the features used numpy's BLAS products)
FEATURE_K = tuple(range(1, 301))
POINTS = 1000

#: OpenBLAS kernels and the /proc/cpuinfo flags a CPU needs to run them
BLAS_KERNELS = {
    "Prescott": (), "Sandybridge": ("avx",), "Haswell": ("avx2", "fma"), "Zen": ("avx2", "fma"),
    "SkylakeX": ("avx512f", "avx512bw", "avx512dq", "avx512vl"),
    "Cooperlake": ("avx512f", "avx512bw", "avx512dq", "avx512vl", "avx512_bf16"),
    "SapphireRapids": ("avx512f", "avx512bw", "avx512dq", "avx512vl", "avx512_bf16", "amx_tile"),
}
LIBM_NO_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX"


def cpu_flags() -> set[str]:
    """The CPU's feature flags (Linux /proc/cpuinfo; empty elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def variants(flags: set[str] | None = None) -> dict[str, dict[str, str]]:
    """Every variant this CPU can run: name → environment overrides."""
    flags = cpu_flags() if flags is None else flags
    out = {f"blas:{name}": {"OPENBLAS_CORETYPE": name} for name, need in BLAS_KERNELS.items()
           if all(f in flags for f in need)}
    out["numpy:baseline"] = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"}
    if "fma" in flags:
        out["libm:nofma"] = {"GLIBC_TUNABLES": LIBM_NO_FMA}
    return out


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def worker(with_bytes: bool = False) -> dict:
    """Evaluate the fixed designs in this process: {"blas": kernel, "cases": {case: {file: sha256 or b64}}}."""
    import threadpoolctl

    from aircraftverse._io import npy_bytes
    from aircraftverse.catalog import Catalog
    from aircraftverse.design import Generator
    from aircraftverse.pipeline import EvaluateOptions, evaluate
    from aircraftverse.pipeline.record import DESIGN_FILES

    def keep(data: bytes) -> str:
        return base64.b64encode(data).decode() if with_bytes else _sha(data)

    catalog = Catalog.load()
    gen = Generator(catalog=catalog)
    options = EvaluateOptions(points=POINTS, turns=True, artifacts=DESIGN_FILES)
    cases = {}
    for k in GENERATED_K:
        rec = evaluate(gen.design(SEED, k), catalog, options, k=k, seed=SEED)
        cases[f"seed{SEED}_k{k}"] = {"status": str(rec.status), **{n: keep(b) for n, b in sorted(rec.files.items())}}
    ref = SHARED / "reference" / "aircraftverse"
    if ref.is_dir():
        from aircraftverse.design.load import read_tree
        from aircraftverse.physics import model_from_namelist_file, sweep
        from aircraftverse.pipeline.reference import design_model

        for name in REFERENCE_DESIGNS:
            rec = evaluate(read_tree(ref / name / "design_tree.json"), catalog, options, k=1, seed=SEED)
            cases[name] = {"status": str(rec.status), **{n: keep(b) for n, b in sorted(rec.files.items())}}
            dm = design_model(ref / name, catalog=catalog, count_interferences=True, fit_reference_drag=True)
            report = sweep(dm.model, turns=True, interferences=int(dm.interferences or 0))
            cases[f"{name}_fly"] = {"trims.npy": keep(npy_bytes(report.trims_array())),
                                    "output.json": keep(json.dumps(report.output_json()).encode())}
        report = sweep(model_from_namelist_file(SHARED / "reference" / "swri_fdm_example" / "fdm_input_8prop.inp"),
                       turns=True)
        cases["swri_8prop_fly"] = {"trims.npy": keep(npy_bytes(report.trims_array())),
                                   "output.json": keep(json.dumps(report.output_json()).encode())}
    # the surrogate's inputs and outputs: the feature rows of more generated designs (the trim-root features once
    # moved with the kernel), and with ../shared the shipped predictors' values for the reference designs
    from aircraftverse.learn.features import feature_matrix

    rows = feature_matrix([(gen.design(SEED, k), None) for k in FEATURE_K], catalog)
    cases["features"] = {"features.npy": keep(npy_bytes(rows))}
    if ref.is_dir():
        from aircraftverse.learn.data import read_design_inputs
        from aircraftverse.learn.predict import predict_designs

        folders = [ref / name for name in REFERENCE_DESIGNS]
        cases["features_reference"] = {"features.npy": keep(npy_bytes(
            read_design_inputs(folders, catalog, tokens=False).features))}
        frame = predict_designs(folders)
        values = {c: [float(v) for v in frame[c]] for c in frame.columns if c != "design"}
        cases["predictions_reference"] = {"predictions.json": keep(json.dumps(values, sort_keys=True).encode())}
    blas = sorted({str(i.get("architecture")) for i in threadpoolctl.threadpool_info() if i.get("user_api") == "blas"})
    return {"blas": ",".join(blas), "cases": cases}


def run_variant(env_overrides: dict[str, str], with_bytes: bool = False, timeout_s: float = 900) -> dict:
    """Run :func:`worker` in a fresh process with the environment overrides."""
    env = dict(os.environ)
    env.update(env_overrides)
    env.pop("AIRCRAFTVERSE_NO_NUMBA", None)
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker"] + (["--bytes"] if with_bytes else [])
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout_s, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"worker with {env_overrides} failed (exit {done.returncode}):\n{done.stderr[-3000:]}")
    return json.loads(done.stdout)


def differences(base: dict, other: dict) -> list[tuple[str, str]]:
    """(case, file) pairs whose bytes differ between two worker results (missing ones count)."""
    out = []
    for case in sorted(set(base["cases"]) | set(other["cases"])):
        a, b = base["cases"].get(case, {}), other["cases"].get(case, {})
        out += [(case, name) for name in sorted(set(a) | set(b)) if a.get(name) != b.get(name)]
    return out


def decoded_difference(name: str, a: bytes, b: bytes) -> float:
    """The largest difference between the numbers of two versions of one file, relative to max(|x|, |y|, 1)
    (inf: not comparable, e.g. another count of numbers)."""
    import numpy as np

    def numbers(data: bytes):
        if name.endswith(".npy"):
            return np.load(io.BytesIO(data), allow_pickle=False).astype(float).ravel()
        if name.endswith(".json"):
            found = []

            def walk(v):
                if isinstance(v, bool) or v is None or isinstance(v, str):
                    return
                if isinstance(v, (int, float)):
                    found.append(float(v))
                elif isinstance(v, dict):
                    for key in sorted(v):
                        walk(v[key])
                else:
                    for x in v:
                        walk(x)
            walk(json.loads(data))
            return np.array(found)
        if name.endswith(".stl") and not data.startswith(b"solid"):
            return np.frombuffer(data[84:], dtype=np.dtype([("v", "<f4", 12), ("a", "<u2")]))["v"].astype(float).ravel()
        # text (STEP, ASCII STL): every number in it, in order
        return np.array([float(t) for t in re.findall(rb"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?", data)])

    x, y = numbers(a), numbers(b)
    if x is None or y is None or x.shape != y.shape:
        return float("inf")
    scale = np.maximum(np.maximum(np.abs(x), np.abs(y)), 1.0)  # relative, absolute below 1
    return float(np.max(np.abs(x - y) / scale, initial=0.0))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", action="store_true", help="evaluate in this process and print JSON")
    ap.add_argument("--bytes", action="store_true", help="with --worker: the files' bytes (base64), not hashes")
    ap.add_argument("--variant", action="append", help="a variant name (default: all this CPU can run)")
    args = ap.parse_args()
    if args.worker:
        json.dump(worker(args.bytes), sys.stdout)
        return 0
    table = variants()
    names = args.variant or list(table)
    unknown = [n for n in names if n not in table]
    if unknown:
        print(f"error: unknown or unsupported variant {unknown[0]!r}; this CPU runs: {', '.join(table)}",
              file=sys.stderr)
        return 2
    with ThreadPoolExecutor(2) as pool:
        base_f = pool.submit(run_variant, {}, True)
        results = {n: pool.submit(run_variant, table[n], True) for n in names}
        base = base_f.result()
        results = {n: f.result() for n, f in results.items()}
    files = sum(len(c) - 1 for c in base["cases"].values())
    print(f"default (BLAS {base['blas']}): {len(base['cases'])} designs, {files} files")
    bad = 0
    for n in names:
        diff = differences(base, results[n])
        worst = max((decoded_difference(f, base64.b64decode(base["cases"][c][f]),
                                        base64.b64decode(results[n]["cases"][c][f]))
                     for c, f in diff if f != "status"), default=0.0)
        print(f"{n:<22} BLAS {results[n]['blas']:<12} files differing: {len(diff):>3}"
              + (f"  largest relative difference of a value: {worst:.3g}" if diff else ""))
        for c, f in diff[:8]:
            print(f"    {c}/{f}")
        bad += bool(diff)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
