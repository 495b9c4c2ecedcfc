"""The viewer over the original AircraftVerse layout in ``../shared/reference/aircraftverse`` (skips when absent)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared

pytest.importorskip("fastapi", reason="the viewer extra (fastapi) is not installed")


@pytest.fixture(scope="module")
def reference():
    return require_shared(REFERENCE)


@pytest.fixture(scope="module")
def ref_client(reference, make_client):
    with make_client(reference, predictions=False) as c:
        yield c


def test_lists_the_seven_designs(ref_client, reference):
    body = ref_client.get("/api/designs", params={"sort": "Hover_Time", "order": "desc"}).json()
    assert body["total"] == len(REFERENCE_DESIGNS)
    assert sorted(r["folder"] for r in body["rows"]) == sorted(REFERENCE_DESIGNS)
    hover = [r["Hover_Time"] for r in body["rows"]]
    assert hover == sorted(hover, reverse=True)
    d1 = next(r for r in body["rows"] if r["folder"] == "design_1")
    assert d1["n_propellers"] == 4 and d1["hub_type"] == "ConnectedHub4_Sym"
    assert d1["Mass"] == pytest.approx(3.433, abs=1e-3)


def test_design_page_data_of_the_original_files(ref_client, reference):
    body = ref_client.get("/api/designs/design_1").json()
    assert all(f["status"] == "ok" for f in body["files"])  # all eight, the ASCII STL and Creo STEP included
    out = json.loads((reference / "design_1" / "output.json").read_text())
    assert {m["key"]: m["value"] for m in body["output"]}["Max_Distance"] == pytest.approx(out["Max_Distance"])
    trims = np.load(reference / "design_1" / "trims.npy")
    distance = next(c for c in body["trims"]["columns"] if c["name"] == "distance")["values"]
    assert distance[10] == pytest.approx(trims[10, 0])
    split = ref_client.get("/api/designs/design_1/parts").json()
    assert split["known"] is False and split["reason"]  # a Creo STL: one colour
    stl = ref_client.get("/files/design_1/cadfile.stl")
    assert stl.status_code == 200 and stl.content.startswith(b"solid")


@pytest.mark.slow  # headless Chromium
def test_reference_in_the_browser(reference, serve_folder, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    url = serve_folder(reference)
    browser.get(url + "design/design_1")
    WebDriverWait(browser, 40, 0.1).until(lambda d: d.execute_script("return document.body.dataset.parts"))
    note = browser.find_element(By.ID, "view-note").text
    assert "triangles" in note and "one colour" in note
    n = browser.execute_script("return document.getElementById('view3d').data[0].i.length")
    assert n > 1000  # the ASCII STL parsed in the browser
    browser.get(url + "dataset")
    WebDriverWait(browser, 40, 0.1).until(lambda d: d.execute_script("return document.body.dataset.plots") == "6")
