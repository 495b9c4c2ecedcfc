"""Benchmark: the viewer over a 20,000-design index (targets: first list page < 1 s, design page data < 300 ms).

Builds a small dataset (12 designs, no STEP), then synthesises a 20,000-row ``index.parquet`` by
replicating its rows (new ids, k = 1…20,000; design folders 13… are relative symlinks to the 12 real
ones, inside the dataset folder). Serves it with uvicorn in a thread on a free port and times real HTTP
requests (httpx, keep-alive): server start, the list's first page (cold, then warm medians, also sorted,
filtered and searched), a design page's data (row + output.json + trims + tree + file checks, and its
neighbours in a sorted list), the STL download, the part split and the thumbnails of one page. With
Chromium installed (``--browser``, default when /usr/bin/chromium exists) it also times the pages in a
headless browser until their data is drawn.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

TARGET_LIST_S = 1.0
TARGET_DESIGN_S = 0.3
TARGET_SECOND_START_S = 2.0   # an original-layout folder opened again (its scan cached)
TARGET_LIST_PAGE_S = 0.1
TARGET_COMPARE_S = 0.3        # the compare page's data: four designs' details
TARGET_CSV_S = 1.0            # every row of the list as CSV


def synthesise(root: Path, n: int) -> None:
    """Replace the index of a built dataset by ``n`` rows replicated from its designs (folders symlinked)."""
    import pandas as pd

    base = pd.read_parquet(root / "index.parquet")
    m = len(base)
    rows = base.iloc[[i % m for i in range(n)]].reset_index(drop=True)
    rows["k"] = range(1, n + 1)
    rows["id"] = [f"design_{k}_{k:032x}" for k in rows["k"]]
    rows["folder"] = [f"design_{k}" for k in rows["k"]]
    for k in range(m + 1, n + 1):
        (root / f"design_{k}").symlink_to(f"design_{(k - 1) % m + 1}", target_is_directory=True)
    rows.to_parquet(root / "index.parquet", index=False)


def to_original_layout(root: Path) -> None:
    """Leave only the design folders (the original AircraftVerse layout: the index is a scan of them), each a
    real folder as in the released dataset (the replicated ones hold hard links to the built designs' files)."""
    import shutil

    for entry in root.iterdir():
        if not entry.name.startswith("design_"):
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
        elif entry.is_symlink():
            source = entry.resolve()
            entry.unlink()
            entry.mkdir()
            for f in source.iterdir():
                os.link(f, entry / f.name)


def timed(client, path: str) -> tuple[float, int]:
    """Seconds and response bytes of one GET (which must answer 200)."""
    t0 = time.perf_counter()
    r = client.get(path)
    dt = time.perf_counter() - t0
    assert r.status_code == 200, (path, r.status_code, r.text[:200])
    return dt, len(r.content)


def median_ms(client, path: str, repeat: int) -> float:
    """Median milliseconds of ``repeat`` GETs."""
    return statistics.median(timed(client, path)[0] for _ in range(repeat)) * 1e3


def browser_times(url: str, design: str) -> dict:
    """Seconds until the list's rows and a design page's 3D view are drawn in headless Chromium."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import WebDriverWait

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1500,1100",
                f"--user-data-dir={tempfile.mkdtemp()}"):
        opts.add_argument(arg)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    out = {}
    try:
        for label, path, key, value in (("list page", "?sort=Mass&order=desc", "loaded", None),
                                        ("design page (3D view drawn)", f"design/{design}?sort=Mass", "view", "ready"),
                                        ("dataset page (6 plots)", "dataset", "plots", "6")):
            t0 = time.perf_counter()
            driver.get(url + path)
            WebDriverWait(driver, 60, 0.02).until(lambda d: (d.execute_script(
                f"return document.body.dataset.{key} || null") or None) if value is None else d.execute_script(
                f"return document.body.dataset.{key}") == value)
            out[label] = time.perf_counter() - t0
    finally:
        driver.quit()
    return out


def main() -> None:
    """Build, synthesise, serve and print the timings."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=20_000, help="designs in the synthesised index (default 20,000)")
    ap.add_argument("--repeat", type=int, default=20, help="repetitions for the warm medians (default 20)")
    ap.add_argument("--layout", choices=("native", "original"), default="native",
                    help="serve an index.parquet (native, default) or only the design folders (original: the "
                         "index is scanned once, cached, and the second start is timed too)")
    ap.add_argument("--browser", action=argparse.BooleanOptionalAction, default=Path("/usr/bin/chromium").exists(),
                    help="also time the pages in headless Chromium")
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import httpx

    from aircraftverse.pipeline.build import BuildSpec, build
    from aircraftverse.pipeline.record import DESIGN_FILES
    from aircraftverse.viewer.app import create_app
    from aircraftverse.viewer.server import bind, start_in_thread, url_of

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "dataset"
        no_step = tuple(f for f in DESIGN_FILES if f != "Geom.stp")
        build(BuildSpec(n=12, seed=6, points=1000, turns=False, artifacts=no_step),
              root, workers=2, quiet=True)
        t0 = time.perf_counter()
        synthesise(root, args.n)
        synth_s = time.perf_counter() - t0
        first_start_s = None
        if args.layout == "original":
            to_original_layout(root)
            os.environ["AIRCRAFTVERSE_CACHE"] = str(Path(tmp) / "cache")
            t0 = time.perf_counter()
            create_app(root, predictions=False)
            first_start_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        app = create_app(root, predictions=False)
        start_s = time.perf_counter() - t0
        sock = bind("127.0.0.1", 0)
        server, thread = start_in_thread(app, sock)
        while not server.started:
            time.sleep(0.01)
        url = url_of(sock)
        results = []
        with httpx.Client(base_url=url, timeout=30) as c:
            cold, size = timed(c, "/api/designs?limit=50")
            html, _ = timed(c, "/")
            cols, _ = timed(c, "/api/columns")
            results.append(("list: first page, cold (50 rows of %d)" % args.n, cold * 1e3, f"{size / 1024:.1f} KiB"))
            results.append(("list: page HTML + /api/columns (cold)", (html + cols) * 1e3, ""))
            for label, q in (("list: first page, warm", "limit=50"),
                             ("list: sorted by mass, desc", "sort=Mass&order=desc&limit=50"),
                             ("list: sorted by name", "sort=name&limit=50"),
                             ("list: range filter + sort", "Hover_Time_min=1&Mass_max=10&sort=Max_Distance&order=desc"),
                             ("list: free-text search", "q=design_19&limit=50"),
                             ("list: choice filter, page 100", "hub_type=ConnectedHub4_Sym&offset=4950&limit=50")):
                results.append((label, median_ms(c, "/api/designs?" + q, args.repeat), ""))
            # folder names: they address a design in both layouts (in the original one the replicated trees
            # repeat their ids, so the folder is the name)
            names = [f"design_{k}" for k in range(1, args.n + 1, max(1, args.n // 50))]
            cold_design = [timed(c, f"/api/designs/{name}")[0] for name in names]
            results.append(("design: page data, first visit (median of %d)" % len(names),
                            statistics.median(cold_design) * 1e3, f"max {max(cold_design) * 1e3:.1f} ms"))
            results.append(("design: page data, warm", median_ms(c, f"/api/designs/{names[3]}", args.repeat), ""))
            results.append(("design: neighbours in a sorted list", median_ms(
                c, f"/api/designs/{names[3]}/neighbours?sort=Mass&order=desc", args.repeat), ""))
            real = [f"design_{k}" for k in range(1, 13)]  # the 12 distinct designs
            stl = [timed(c, f"/files/{name}/cadfile.stl") for name in real]
            results.append(("design: cadfile.stl download (binary)", statistics.median(s[0] for s in stl) * 1e3,
                            f"median {statistics.median(s[1] for s in stl) / 1024:.0f} KiB"))
            parts = [timed(c, f"/api/designs/{name}/parts")[0] for name in real]
            results.append(("design: part split, first (parts re-placed, median of 12)", statistics.median(parts) * 1e3,
                            f"max {max(parts) * 1e3:.0f} ms"))
            thumbs = [timed(c, f"/thumbs/design_{k}.svg")[0] for k in range(1, 51)]
            results.append(("list: 50 thumbnails, first time (sum)", sum(thumbs) * 1e3, ""))
            compare = []
            for i in range(5):
                t0 = time.perf_counter()
                for name in names[4 * i:4 * i + 4]:
                    timed(c, f"/api/designs/{name}")
                compare.append(time.perf_counter() - t0)
            results.append(("compare: four designs' data (median of 5 sets)", statistics.median(compare) * 1e3, ""))
            csv_s, csv_size = timed(c, "/api/designs.csv?sort=Mass&order=desc")
            results.append(("download: every row as CSV, sorted", csv_s * 1e3, f"{csv_size / 1024:.0f} KiB"))
            results.append(("download: every row as Parquet", timed(c, "/api/designs.parquet")[0] * 1e3, ""))
            stats_cold, stats_size = timed(c, "/api/stats")
            results.append(("dataset: /api/stats, first (summary of %d)" % args.n, stats_cold * 1e3,
                            f"{stats_size / 1024:.0f} KiB"))
        browser = browser_times(url, names[3]) if args.browser else {}
        server.should_exit = True
        thread.join(10)
    print(f"viewer over a synthesised {args.n:,}-design {args.layout}-layout dataset (replicated from 12 built "
          f"designs; synthesis {synth_s:.1f} s)")
    if first_start_s is not None:
        print(f"{'server start, first (scan every design folder)':<58} {first_start_s * 1e3:9.1f} ms")
        print(f"{'server start, second (the cached scan)':<58} {start_s * 1e3:9.1f} ms")
    else:
        print(f"{'server start (read index.parquet, build the table)':<58} {start_s * 1e3:9.1f} ms")
    for label, ms, note in results:
        print(f"{label:<58} {ms:9.1f} ms  {note}")
    for label, s in browser.items():
        print(f"{'browser: ' + label:<58} {s * 1e3:9.1f} ms")
    ms_of = {label: ms for label, ms, _ in results}
    first_page = results[0][1] + results[1][1]
    design_ms = max(ms_of[label] for label in ms_of if label.startswith("design: page data, first visit"))
    print(f"targets: list first page {first_page:.0f} ms (< {TARGET_LIST_S * 1e3:.0f}: "
          f"{'met' if first_page < TARGET_LIST_S * 1e3 else 'MISSED'}); design page data {design_ms:.0f} ms "
          f"(< {TARGET_DESIGN_S * 1e3:.0f}: {'met' if design_ms < TARGET_DESIGN_S * 1e3 else 'MISSED'})")
    checks = [("list page (sorted)", ms_of["list: sorted by mass, desc"], TARGET_LIST_PAGE_S),
              ("compare data", ms_of["compare: four designs' data (median of 5 sets)"], TARGET_COMPARE_S),
              ("CSV of every row", ms_of["download: every row as CSV, sorted"], TARGET_CSV_S)]
    if first_start_s is not None:
        checks.insert(0, ("second start", start_s * 1e3, TARGET_SECOND_START_S))
    verdict = {True: "met", False: "MISSED"}
    print("targets: " + "; ".join(f"{what} {ms:.0f} ms (<= {limit * 1e3:.0f}: {verdict[ms <= limit * 1e3]})"
                                  for what, ms, limit in checks))


if __name__ == "__main__":
    main()
