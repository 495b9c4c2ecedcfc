"""Fixtures of the viewer tests: a small built dataset, a damaged copy, an HTTP client, a live server, a browser."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from aircraftverse.pipeline.record import DESIGN_FILES

#: a dataset of 12 designs (seed 6: five trim, three hover) without Geom.stp (the slow STEP writer)
N_DESIGNS, SEED = 12, 6
CHROMIUM = os.environ.get("AIRCRAFTVERSE_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("AIRCRAFTVERSE_CHROMEDRIVER", "/usr/bin/chromedriver")


@pytest.fixture(scope="session")
def built_dataset(tmp_path_factory) -> Path:
    """A dataset folder written by ``build`` (this project's layout); tests must not change it."""
    from aircraftverse.pipeline.build import BuildSpec, build

    root = tmp_path_factory.mktemp("viewer") / "dataset"
    spec = BuildSpec(n=N_DESIGNS, seed=SEED, points=1000, turns=False,
                     artifacts=tuple(n for n in DESIGN_FILES if n != "Geom.stp"))
    result = build(spec, root, workers=2, quiet=True)
    assert result.failed == 0 and result.built == N_DESIGNS
    return root


SECRET = '{"secret": "do not serve"}'


@pytest.fixture(scope="session")
def outside(tmp_path_factory) -> Path:
    """A folder outside every dataset folder, holding ``secret.json`` and an ``output.json`` (both secret)."""
    path = tmp_path_factory.mktemp("outside")
    (path / "secret.json").write_text(SECRET)
    (path / "output.json").write_text(SECRET)
    return path


@pytest.fixture(scope="session")
def damaged_dataset(built_dataset, outside, tmp_path_factory) -> Path:
    """A copy of the built dataset with missing, damaged and escaping files (see the comments)."""
    import pandas as pd

    root = tmp_path_factory.mktemp("damaged") / "dataset"
    shutil.copytree(built_dataset, root)
    (root / "design_2" / "output.json").write_text('{"Mass": 1.0,')               # damaged JSON
    (root / "design_3" / "trims.npy").write_bytes(b"\x93NUMPY garbage")          # damaged array
    np.save(root / "design_3" / "pointCloud.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)  # a pickle
    (root / "design_4" / "cadfile.stl").unlink()                                 # missing
    (root / "design_5" / "design_tree.json").unlink()
    (root / "design_5" / "design_tree.json").symlink_to(outside / "secret.json")  # a symlink that leaves DIR
    (root / "design_6" / "output.json").unlink()
    (root / "design_6" / "output.json").symlink_to("../design_1/output.json")    # a symlink inside DIR: fine
    (root / "design_7" / "Geom.stp").write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nEND-ISO-10303-21;\n")
    df = pd.read_parquet(root / "index.parquet")
    df.loc[df["k"] == 8, "folder"] = "../" + outside.name                         # a tampered index row
    (root / "design_99").symlink_to(outside, target_is_directory=True)           # a folder that leaves DIR
    df.loc[df["k"] == 9, "folder"] = "design_99"
    df.to_parquet(root / "index.parquet", index=False)
    return root


@pytest.fixture(scope="session")
def original_layout(built_dataset, tmp_path_factory) -> Path:
    """The built designs in the original AircraftVerse layout: design folders only, no index.parquet."""
    root = tmp_path_factory.mktemp("original") / "aircraftverse"
    for k in range(1, 6):
        shutil.copytree(built_dataset / f"design_{k}", root / f"design_{k}")
    return root


def viewer_client(root, **kwargs):
    """A FastAPI ``TestClient`` of the viewer over ``root`` (use it as a context manager)."""
    import warnings

    with warnings.catch_warnings():  # starlette's notice that it would rather have httpx2
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient
    from aircraftverse.viewer.app import create_app

    raise_errors = kwargs.pop("raise_server_exceptions", True)
    return TestClient(create_app(root, **kwargs), raise_server_exceptions=raise_errors, base_url="http://127.0.0.1")


@pytest.fixture(scope="session")
def client(built_dataset):
    """A FastAPI test client of the app over the built dataset."""
    with viewer_client(built_dataset, predictions=False) as c:
        yield c


@pytest.fixture(scope="session")
def damaged_client(damaged_dataset):
    """A FastAPI test client of the app over the damaged copy (server errors surface as 500 responses)."""
    with viewer_client(damaged_dataset, predictions=False, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="session")
def make_client():
    """``make_client(root, **create_app options)``: a test client over another folder."""
    return viewer_client


def _start_server(root, **kwargs):
    """The app over ``root`` served by uvicorn in a thread on a free port: ``(url, stop)``."""
    from aircraftverse.viewer.app import create_app
    from aircraftverse.viewer.server import bind, start_in_thread, url_of

    sock = bind("127.0.0.1", 0)
    server, thread = start_in_thread(create_app(root, **kwargs), sock)
    deadline = time.monotonic() + 20
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.02)
    assert server.started, "the viewer did not start within 20 s"

    def stop():
        server.should_exit = True
        thread.join(10)
        sock.close()

    return url_of(sock), stop


@pytest.fixture(scope="session")
def live_url(damaged_dataset):
    """Base URL of a live server over the damaged copy (its good designs behave as in any dataset)."""
    url, stop = _start_server(damaged_dataset, predictions=False)
    yield url
    stop()


def _browser_problem() -> str:
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (the dev extra)"
    for path in (CHROMIUM, CHROMEDRIVER):
        if not Path(path).is_file():
            return f"{path} is absent: install Debian's chromium and chromium-driver to run the browser tests"
    return ""


@pytest.fixture(scope="session")
def browser():
    """A headless Chromium driven by Selenium (WebGL through SwiftShader); skips when there is none."""
    problem = _browser_problem()
    if problem:
        pytest.skip(problem)
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="av-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--window-size=1500,1100", "--hide-scrollbars", f"--user-data-dir={profile}"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    except WebDriverException as err:
        shutil.rmtree(profile, ignore_errors=True)
        pytest.skip(f"headless Chromium does not start here: {str(err).splitlines()[0][:200]}")
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="session")
def browser_url(built_dataset):
    """Base URL of a live server over the intact built dataset (for the browser; surrogate predictions on)."""
    url, stop = _start_server(built_dataset, predictions=True)
    yield url
    stop()


@pytest.fixture(scope="session")
def serve_folder():
    """``serve_folder(root)``: the base URL of a live server over another folder (stopped at the end)."""
    stops = []

    def serve(root, **kwargs):
        url, stop = _start_server(root, **{"predictions": False, **kwargs})
        stops.append(stop)
        return url

    yield serve
    for stop in stops:
        stop()


def read_json(path: Path):
    """A JSON file's content."""
    return json.loads(Path(path).read_text())
