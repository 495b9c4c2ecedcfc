"""Benchmark: ``aircraftverse export`` / ``import`` and reading the shards against the folder layout, in one run.

On a dataset folder (default: a 2,000-design build of seed 0, made with ``build --resume`` when absent) it
measures, for both formats and for all files and the learning files (``--files learning``):

* export wall time and throughput from a warm page cache (the command, in a subprocess, and its peak memory),
  bytes on disk and file count against the folder layout, and the import back (checked byte for byte);
* the read rate (designs/s) of labels + point clouds: the folder layout (``output.json`` + ``pointCloud.npy``
  per design), ``datasets`` streaming of the Parquet export, ``webdataset`` over the tar export, and the
  project's ``DataLoader`` (``ShardDesigns`` vs ``FolderDesigns``, 2 workers) — each warm, and cold (the files
  dropped from the page cache with ``posix_fadvise(DONTNEED)`` first).

Targets (issue 30): export >= 2,000 designs/s warm; <= 1 file per 500 designs; streaming read of labels + point
clouds >= 5x the folder layout's rate. Prints one table and the ratios; ``--json`` writes them.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os

import shutil
import subprocess
import sys
import time
from pathlib import Path

TARGET_EXPORT_PER_S = 2000
TARGET_DESIGNS_PER_FILE = 500
TARGET_STREAM_RATIO = 5.0
REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "aircraftverse"]


def files_under(root: Path) -> list[Path]:
    return [p for p in root.rglob("*") if p.is_file()]


def drop_cache(root: Path) -> None:
    """Evict a folder's files from the page cache (clean pages: what a cold read would find)."""
    for p in files_under(root):
        fd = os.open(p, os.O_RDONLY)
        try:
            os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
        finally:
            os.close(fd)


def warm(root: Path) -> None:
    for p in files_under(root):
        with open(p, "rb") as f:
            while f.read(1 << 22):
                pass


def digests(root: Path, prefix: str = "design_") -> dict[str, str]:
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.glob(f"{prefix}*/*"))}


_MEASURED = ("import resource, sys\nfrom aircraftverse.cli import main\nrc = main(sys.argv[1:])\n"
             "print('peak_kib', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\nsys.exit(rc)")


def run_cli(args: list[str]) -> tuple[float, float, str]:
    """(wall s, peak RSS MiB, stdout) of one command in a subprocess of its own."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", _MEASURED, *args], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode:
        raise SystemExit(f"{' '.join(args)} failed: {proc.stderr[-500:]}")
    peak = next(int(line.split()[1]) for line in proc.stderr.splitlines() if line.startswith("peak_kib")) / 1024
    return wall, peak, proc.stdout


def read_folder(root: Path, folders: list[str]) -> int:
    """Labels + point clouds from the folder layout: what a hand-written loader reads per design."""
    import numpy as np

    for name in folders:
        json.loads((root / name / "output.json").read_bytes())
        np.load(root / name / "pointCloud.npy")
    return len(folders)


def read_datasets_stream(export: Path) -> int:
    import datasets
    import numpy as np

    from aircraftverse.learn.data import LABEL_COLUMNS
    from aircraftverse.pipeline.shards import cloud_arrays

    datasets.disable_progress_bars()
    n = 0
    # data_dir= names the splits from the file names (val-* becomes "validation"): read every split it finds.
    # Arrow batches, made numpy here: with_format("numpy") costs ~70 ms a design (nested lists through Python)
    for stream in datasets.load_dataset("parquet", data_dir=str(export / "data"), streaming=True).values():
        stream = stream.select_columns(["point_cloud", *LABEL_COLUMNS]).with_format("arrow")
        for batch in stream.iter(batch_size=64):
            n += len(cloud_arrays(batch["point_cloud"]))
            np.stack([batch[c].to_numpy(zero_copy_only=False) for c in LABEL_COLUMNS], axis=1)
    return n


def read_webdataset(export: Path) -> int:
    import io

    import numpy as np
    import webdataset as wds

    from aircraftverse.pipeline.export import ExportManifest

    shards = [str(export / s.name) for s in ExportManifest.read(export / "export.json").shards]
    n = 0
    # only the two members are decoded (.decode() would parse every JSON member, the netlist too)
    for cloud, output in wds.WebDataset(shards, shardshuffle=False).to_tuple("pointcloud.npy", "output.json"):
        np.load(io.BytesIO(cloud))
        json.loads(output)
        n += 1
    return n


def read_loader(dataset) -> int:
    from torch.utils.data import DataLoader

    from aircraftverse.learn.torchdata import collate_designs

    return sum(len(b) for b in DataLoader(dataset, batch_size=64, num_workers=2, collate_fn=collate_designs))


def timed(fn, *args) -> tuple[float, int]:
    t0 = time.perf_counter()
    n = fn(*args)
    return time.perf_counter() - t0, n


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dataset", type=Path, default=Path("/work/data/av2k"), help="dataset folder (built if absent)")
    p.add_argument("--n", type=int, default=2000, help="designs to build when --dataset is absent")
    p.add_argument("--work", type=Path, default=None, help="scratch folder for the exports (default: a temp dir)")
    p.add_argument("--json", type=Path, help="write the figures here")
    args = p.parse_args(argv)

    import tempfile

    import pandas as pd

    from aircraftverse.learn.torchdata import FolderDesigns, ShardDesigns

    root = args.dataset
    if not (root / "index.parquet").is_file():
        subprocess.run(CLI + ["build", "--n", str(args.n), "--seed", "0", "--out", str(root), "--resume", "-q"],
                       check=True)
    index = pd.read_parquet(root / "index.parquet")
    index = index[index["folder"].notna() & ~index["status"].astype(str).str.startswith("failed")]
    folders = sorted(index["folder"])
    n = len(folders)
    layout_files = len(files_under(root))
    layout_bytes = sum(p.stat().st_size for p in files_under(root))
    work = Path(args.work or tempfile.mkdtemp(prefix="bench_export_"))
    work.mkdir(parents=True, exist_ok=True)
    results: dict = {"designs": n, "folder_layout": {"files": layout_files, "bytes": layout_bytes}, "exports": {}}
    print(f"{root}: {n:,} designs, {layout_files:,} files, {layout_bytes / 1e6:,.0f} MB")
    print(f"{'export':28s} {'wall s':>7s} {'designs/s':>9s} {'(in export)':>11s} {'peak MiB':>8s} {'MB':>7s} "
          f"{'vs folder':>9s} {'files':>5s} {'designs/file':>12s} {'import s':>8s}")
    for files in ("all", "learning"):
        for fmt in ("hf", "webdataset"):
            out = work / f"{fmt}-{files}"
            shutil.rmtree(out, ignore_errors=True)
            warm(root)
            wall, peak, said = run_cli(["export", str(root), "--out", str(out), "--format", fmt, "--files", files,
                                        "-q"])
            inner = float(said.split(" in ", 2)[-1].split(" s")[0].replace(",", ""))  # "... wrote N in X s"
            back = work / f"back-{fmt}-{files}"
            shutil.rmtree(back, ignore_errors=True)
            import_wall, _, _ = run_cli(["import", str(out), "--out", str(back), "-q"])
            want = {k: v for k, v in digests(root).items() if files == "all" or
                    not k.endswith(("Geom.stp", "cadfile.stl"))}
            assert digests(back) == want, f"{fmt}/{files}: import differs from the folder layout"
            for entry in ("records", "index.parquet", "splits.json", "build.json"):
                a, b = root / entry, back / entry
                assert (digests(root, entry) == digests(back, entry)) if a.is_dir() else \
                    a.read_bytes() == b.read_bytes(), entry
            shutil.rmtree(back)
            size = sum(p.stat().st_size for p in files_under(out))
            count = len(files_under(out))
            row = {"wall_s": wall, "export_s": inner, "designs_per_s": n / wall, "export_per_s": n / inner,
                   "peak_mib": peak, "bytes": size, "files": count,
                   "designs_per_file": n / count, "import_s": import_wall}
            results["exports"][f"{fmt}-{files}"] = row
            print(f"{fmt + ' --files ' + files:28s} {wall:7.2f} {n / wall:9,.0f} {n / inner:11,.0f} {peak:8,.0f} "
                  f"{size / 1e6:7,.0f} {size / layout_bytes:9.2f} {count:5d} {n / count:12,.0f} {import_wall:8.2f}")

    hf, tar = work / "hf-learning", work / "webdataset-learning"
    readers = {
        "folder layout (output.json + pointCloud.npy)": (root, lambda: read_folder(root, folders)),
        "datasets streaming (Parquet)": (hf, lambda: read_datasets_stream(hf)),
        "webdataset (tar)": (tar, lambda: read_webdataset(tar)),
        "DataLoader FolderDesigns": (root, lambda: sum(read_loader(FolderDesigns(root, s, points=2048))
                                                       for s in ("train", "val", "test"))),
        "DataLoader ShardDesigns (Parquet)": (hf, lambda: sum(read_loader(ShardDesigns(hf, s, points=2048))
                                                              for s in ("train", "val", "test"))),
        "DataLoader ShardDesigns (tar)": (tar, lambda: sum(read_loader(ShardDesigns(tar, s, points=2048))
                                                           for s in ("train", "val", "test"))),
    }
    print(f"\n{'read labels + point clouds':46s} {'warm /s':>9s} {'cold /s':>9s}")
    rates = {}
    for name, (where, fn) in readers.items():
        warm(where)
        fn()  # imports and first-touch costs out of the measurement
        w_s, got = timed(fn)
        drop_cache(where)
        c_s, _ = timed(fn)
        assert got == n, f"{name} read {got} designs, expected {n}"
        rates[name] = {"warm_per_s": n / w_s, "cold_per_s": n / c_s}
        print(f"{name:46s} {n / w_s:9,.0f} {n / c_s:9,.0f}")
    results["reads"] = rates
    base = rates["folder layout (output.json + pointCloud.npy)"]
    loader_base = rates["DataLoader FolderDesigns"]
    print("\nratios against the folder layout (warm, cold):")
    for name, r in rates.items():
        ref = loader_base if name.startswith("DataLoader") else base
        print(f"  {name:46s} {r['warm_per_s'] / ref['warm_per_s']:6.2f}x {r['cold_per_s'] / ref['cold_per_s']:6.2f}x")
    best = max(results["exports"].values(), key=lambda r: r["designs_per_s"])
    print(f"\ntargets: export >= {TARGET_EXPORT_PER_S:,}/s: best {best['designs_per_s']:,.0f}/s; "
          f"<= 1 file per {TARGET_DESIGNS_PER_FILE} designs: "
          f"{min(r['designs_per_file'] for r in results['exports'].values()):,.0f}..."
          f"{max(r['designs_per_file'] for r in results['exports'].values()):,.0f} designs per file; "
          f"streaming >= {TARGET_STREAM_RATIO}x folder: datasets "
          f"{rates['datasets streaming (Parquet)']['cold_per_s'] / base['cold_per_s']:.1f}x cold")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
