"""End to end in a real headless Chromium (Selenium): list, filter, sort, design page with a drawn 3D view and
trims, dataset plots with a click that opens a design, missing files, a refused traversal, escaped names.

Skips with the reason when Chromium, chromedriver or selenium is absent. With AIRCRAFTVERSE_VIEWER_FIGURES set to
a folder, the three page screenshots are also written there (``viewer_designs.png`` …, as in docs/figures).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import time
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import pytest

pytest.importorskip("fastapi", reason="the viewer extra (fastapi) is not installed")
pytest.importorskip("selenium", reason="selenium is not installed (the dev extra)")

from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

pytestmark = pytest.mark.slow  # drives headless Chromium (left out by make test-fast)

EVIL = '<img src=x onerror="window.__pwned=1">design_"&\'<b>x'


def wait(driver, condition, timeout=40, what="the page"):
    """Wait until ``condition(driver)`` is truthy; fail with what was awaited."""
    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: condition(d))
    except Exception:
        logs = [e["message"] for e in driver.get_log("browser")][-5:]
        pytest.fail(f"timed out waiting for {what}; browser log: {logs}")


def data(driver, key):
    return driver.execute_script("return document.body.dataset[arguments[0]] || null", key)


def figure(driver, element, name, tmp_path):
    """Screenshot of an element as a PIL image (``viewer_*`` also copied where AIRCRAFTVERSE_VIEWER_FIGURES says)."""
    from PIL import Image

    png = element.screenshot_as_png
    (tmp_path / name).write_bytes(png)
    out = os.environ.get("AIRCRAFTVERSE_VIEWER_FIGURES")
    if out and name.startswith("viewer_"):
        Path(out).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(tmp_path / name, Path(out) / name)
    return Image.open(io.BytesIO(png)).convert("RGB")


def painted(image, background=(255, 255, 255)):
    """Share of pixels that differ from the background, and the number of distinct hues among them."""
    import numpy as np

    pixels = np.asarray(image, dtype=int).reshape(-1, 3)
    drawn = pixels[np.abs(pixels - np.array(background)).max(axis=1) > 24]
    hues = {tuple(p) for p in (drawn // 48).tolist()}
    return len(drawn) / max(1, len(pixels)), len(hues)


def rows(driver):
    return driver.execute_script(
        "return [...document.querySelectorAll('#designs tbody tr')].map(tr => Object.fromEntries("
        "[...tr.querySelectorAll('td[data-key]')].map(td => [td.dataset.key, td.textContent]).concat("
        "[['name', tr.dataset.name]])))")


def list_ready(driver, url_part=""):
    return lambda d: (data(d, "loaded") and url_part in d.current_url
                      and d.find_elements(By.CSS_SELECTOR, "#designs tbody tr"))


def test_list_loads_filters_and_sorts(browser, browser_url, tmp_path):
    browser.get(browser_url)
    wait(browser, list_ready(browser), what="the designs list")
    assert len(rows(browser)) == 12
    figure(browser, browser.find_element(By.TAG_NAME, "body"), "viewer_designs.png", tmp_path)
    box = browser.find_element(By.ID, "f-n_propellers-min")
    box.send_keys("6")
    browser.execute_script("arguments[0].dispatchEvent(new Event('change'))", box)
    wait(browser, lambda d: "n_propellers_min=6" in d.current_url and all(
        int(r["n_propellers"]) >= 6 for r in rows(d)), what="the propeller filter")
    narrowed = rows(browser)
    assert 0 < len(narrowed) < 12
    assert "of " + str(len(narrowed)) in browser.find_element(By.ID, "count").text
    header = browser.find_element(By.CSS_SELECTOR, "th[data-key=Mass]")
    header.click()
    wait(browser, lambda d: "sort=Mass" in d.current_url and "order=asc" in d.current_url, what="sorting")
    wait(browser, lambda d: [float(r["Mass"]) for r in rows(d)] == sorted(float(r["Mass"]) for r in rows(d)),
         what="ascending masses")
    browser.find_element(By.CSS_SELECTOR, "th[data-key=Mass]").click()
    wait(browser, lambda d: "order=desc" in d.current_url, what="descending order")
    wait(browser, lambda d: [float(r["Mass"]) for r in rows(d)] == sorted((float(r["Mass"]) for r in rows(d)),
                                                                          reverse=True), what="descending masses")
    assert len(rows(browser)) == len(narrowed)  # the filter stays while sorting
    shared = browser.current_url  # the view is a link: a fresh load shows the same rows
    before = rows(browser)
    browser.get(shared)
    wait(browser, list_ready(browser), what="the shared view")
    assert rows(browser) == before


def test_design_page_draws_the_aircraft_and_its_trims(browser, browser_url, client, tmp_path):
    hovering = client.get("/api/designs", params={"Hover_Time_min": 0.001, "sort": "Hover_Time",
                                                  "order": "desc"}).json()["rows"]
    assert hovering, "the fixture dataset has hovering designs"
    browser.get(browser_url + "?Hover_Time_min=0.001&sort=Hover_Time&order=desc")
    wait(browser, list_ready(browser), what="the hovering designs")
    browser.find_element(By.LINK_TEXT, hovering[0]["name"]).click()
    wait(browser, lambda d: data(d, "view") == "ready" and data(d, "parts") and data(d, "trims"),
         what="the 3D view, its part split and the trims plot")
    assert parse_qs(urlsplit(browser.current_url).query)["sort"] == ["Hover_Time"]  # the list goes along
    assert browser.find_element(By.ID, "name").text == hovering[0]["name"]
    assert int(data(browser, "trims")) > 0
    trims = browser.execute_script("const t = document.getElementById('trims').data[0];"
                                   "return [t.x.length, t.y.filter(v => v !== null).length]")
    assert trims[0] == 51 and trims[1] > 0
    wait(browser, lambda d: d.find_element(By.ID, "predictions-card").is_displayed(), what="the predictions card")
    time.sleep(0.5)  # let WebGL present the frame
    view = figure(browser, browser.find_element(By.ID, "view3d"), "view3d.png", tmp_path)
    share, hues = painted(view.crop((200, 40, view.width, view.height)))  # right of the legend
    assert share > 0.02 and hues >= 3, (share, hues)  # the mesh, in several part colours
    kinds = browser.execute_script("return document.getElementById('view3d').data.map(t => t.name)")
    assert {"hub", "propeller", "motor"} <= set(kinds) and data(browser, "parts") == "known"
    figure(browser, browser.find_element(By.TAG_NAME, "body"), "viewer_design.png", tmp_path)
    if len(hovering) > 1:
        assert browser.find_element(By.ID, "next").get_attribute("title") == hovering[1]["name"]
    assert browser.find_element(By.ID, "position").text == f"1 of {len(hovering)}"
    assert browser.find_elements(By.CSS_SELECTOR, "#tree details summary")
    links = [a.text for a in browser.find_elements(By.CSS_SELECTOR, "#files a")]
    assert "cadfile.stl" in links and "trims.npy" in links
    assert "missing" in browser.find_element(By.CSS_SELECTOR, "[data-missing='Geom.stp']").text
    browser.find_element(By.ID, "show-points").click()
    wait(browser, lambda d: d.execute_script(
        "return document.getElementById('view3d').data.some(t => t.type === 'scatter3d' && t.x.length > 0)"),
        what="the point cloud")
    select = browser.find_element(By.ID, "trim-column")
    browser.execute_script("arguments[0].value = '8'; arguments[0].dispatchEvent(new Event('change'))", select)
    wait(browser, lambda d: d.execute_script("return document.getElementById('trims').data[0].name") == "total_power",
         what="another trims column")


def test_dataset_page_plots_and_a_click_opens_the_design(browser, browser_url, tmp_path):
    browser.get(browser_url + "dataset")
    wait(browser, lambda d: data(d, "plots") == "6", what="the six dataset plots")
    counts = browser.execute_script("return document.getElementById('count-n_propellers').data[0].y")
    assert sum(counts) == 12
    figure(browser, browser.find_element(By.TAG_NAME, "body"), "viewer_dataset.png", tmp_path)
    div = browser.find_element(By.ID, "scatter-Mass-Hover_Time")
    x, y, name = browser.execute_script(
        "const gd = document.getElementById('scatter-Mass-Hover_Time'), t = gd.data[0], L = gd._fullLayout;"
        "const i = t.y.findIndex(v => v > 0);"
        "return [L._size.l + L.xaxis.l2p(t.x[i]), L._size.t + L.yaxis.l2p(t.y[i]), t.customdata[i]]")
    rect = div.rect
    ActionChains(browser).move_to_element_with_offset(div, int(x - rect["width"] / 2), int(y - rect["height"] / 2)) \
        .pause(0.3).click().perform()
    wait(browser, lambda d: "/design/" in d.current_url, what="the click to open a design")
    wait(browser, lambda d: d.find_element(By.ID, "name").text == name, what="the clicked design's page")


def test_missing_files_show_as_missing(browser, live_url):
    browser.get(live_url + "design/design_4")
    wait(browser, lambda d: data(d, "view"), what="the design without cadfile.stl")
    assert "cadfile.stl: missing" in browser.find_element(By.ID, "view-note").text
    assert browser.execute_script("return document.getElementById('view3d').data[0].type") == "scatter3d"
    browser.get(live_url + "design/design_2")
    wait(browser, lambda d: data(d, "view"), what="the design with a damaged output.json")
    assert "output.json: missing (damaged" in browser.find_element(By.ID, "metrics").text
    assert int(data(browser, "trims")) >= 0


def test_traversal_url_is_refused(browser, live_url):
    for path in ("files/design_1/..%2F..%2F..%2F..%2Fetc%2Fpasswd", "files/design_5/design_tree.json",
                 "static/..%2Fapp.py"):
        browser.get(live_url + path)
        text = browser.find_element(By.TAG_NAME, "body").text
        assert "Not Found" in text or "no file" in text, (path, text[:200])
        assert "root:" not in text and "do not serve" not in text


@pytest.fixture(scope="module")
def evil_url(built_dataset, serve_folder, tmp_path_factory):
    """A live server over an original-layout dataset whose design name carries HTML and quotes."""
    root = tmp_path_factory.mktemp("evil") / "aircraftverse"
    shutil.copytree(built_dataset / "design_1", root / "design_1")
    tree = json.loads((root / "design_1" / "design_tree.json").read_text())
    tree["name"] = EVIL
    (root / "design_1" / "design_tree.json").write_text(json.dumps(tree))
    return serve_folder(root)


def test_names_are_shown_as_text_never_as_markup(browser, evil_url):
    browser.get(evil_url)
    wait(browser, list_ready(browser), what="the list with a hostile name")
    assert browser.find_element(By.CSS_SELECTOR, "#designs tbody a").text == EVIL
    link = browser.find_element(By.CSS_SELECTOR, "#designs tbody a")
    link.click()
    wait(browser, lambda d: data(d, "view"), what="the design page of the hostile name")
    assert browser.find_element(By.ID, "name").text == EVIL
    assert browser.execute_script("return window.__pwned === undefined && !document.querySelector('main img[src=x]')")


def _severe(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def test_list_page_logs_no_error_and_past_the_end_shows_the_last_page(browser, browser_url):
    browser.get_log("browser")  # drop what earlier pages logged
    browser.get(browser_url + "?limit=25&offset=100000000")
    wait(browser, list_ready(browser), what="the list past its end")
    assert browser.find_element(By.ID, "count").text == "designs 1\u201312 of 12"
    assert "offset" not in browser.current_url  # the link now says where the page starts
    assert not _severe(browser), _severe(browser)


def test_select_compare_download_and_the_flying_toggle(browser, browser_url, client):
    browser.get(browser_url)
    wait(browser, list_ready(browser), what="the designs list")
    browser.execute_script("sessionStorage.clear()")
    browser.get(browser_url)
    wait(browser, list_ready(browser), what="the designs list")
    flying = client.get("/api/designs", params={"status": "ok", "limit": 1000}).json()["total"]
    browser.find_element(By.ID, "flying").click()
    wait(browser, lambda d: "status=ok" in d.current_url and len(rows(d)) == flying, what="only the designs that fly")
    csv = browser.find_element(By.ID, "csv").get_attribute("href")
    assert "/api/designs.csv?" in csv and "status=ok" in csv
    assert browser.find_element(By.ID, "compare").get_attribute("disabled")
    picks = browser.find_elements(By.CSS_SELECTOR, "input.pick")[:3]
    for box in picks:
        box.click()
    assert browser.find_element(By.ID, "selected").text == "3 selected"
    assert not browser.find_element(By.ID, "compare").get_attribute("disabled")
    chosen = [b.get_attribute("data-name") for b in picks]
    browser.find_element(By.ID, "compare").click()
    wait(browser, lambda d: "/compare?" in d.current_url and data(d, "loaded") == "all", what="the compare page")
    heads = [a.text for a in browser.find_elements(By.CSS_SELECTOR, "#metrics th a")]
    assert heads == chosen
    mass = browser.find_elements(By.CSS_SELECTOR, "#metrics td[data-key=Mass]")
    assert len(mass) == 3 and all(m.text for m in mass)
    assert int(data(browser, "views")) == 3 and int(data(browser, "trims")) >= 1
    assert "status=ok" in browser.find_element(By.ID, "back").get_attribute("href")  # the list goes along
    browser.back()
    wait(browser, list_ready(browser), what="the list again")
    assert browser.find_element(By.ID, "selected").text == "3 selected"  # the selection is kept in the tab
    browser.find_element(By.ID, "clear-selection").click()
    assert not browser.find_elements(By.CSS_SELECTOR, "input.pick:checked")


def test_design_page_keys_views_and_words_for_what_is_missing(browser, browser_url, client):
    listing = client.get("/api/designs", params={"limit": 1000}).json()["rows"]
    no_trim = next(r["name"] for r in listing if r["status"] == "no_trim")
    browser.get(browser_url + "design/" + listing[0]["name"])
    wait(browser, lambda d: data(d, "view") == "ready", what="the first design")
    browser.find_element(By.CSS_SELECTOR, "#views button[data-view=top]").click()
    wait(browser, lambda d: data(d, "camera") == "top", what="the top view")
    eye = browser.execute_script("return document.getElementById('view3d').layout.scene.camera.eye")
    assert eye["x"] == 0 and eye["y"] == 0 and eye["z"] > 1
    browser.find_element(By.TAG_NAME, "body").send_keys(Keys.ARROW_RIGHT)
    wait(browser, lambda d: d.find_element(By.ID, "name").text == listing[1]["name"], what="the next design (→)")
    browser.find_element(By.TAG_NAME, "body").send_keys(Keys.ARROW_LEFT)
    wait(browser, lambda d: d.find_element(By.ID, "name").text == listing[0]["name"], what="the previous design (←)")
    browser.get(browser_url + "design/" + no_trim)
    wait(browser, lambda d: data(d, "trims") == "0", what="a design without trims")
    assert "no curve to show" in browser.find_element(By.ID, "trims").text
    browser.find_element(By.ID, "show-mesh").click()
    wait(browser, lambda d: data(d, "view") == "empty", what="both layers off")
    assert "tick mesh or point cloud" in browser.find_element(By.ID, "view-empty").text


def test_dataset_colour_and_box_selection(browser, browser_url, client):
    browser.get(browser_url + "dataset?colour=Max_Speed&flying=1")
    wait(browser, lambda d: data(d, "plots") == "6", what="the dataset plots")
    marker = browser.execute_script("return document.getElementById('scatter-Mass-Hover_Time').data[0].marker")
    flying = client.get("/api/designs", params={"status": "ok"}).json()["total"]
    assert isinstance(marker["color"], list) and len(marker["color"]) == flying
    browser.execute_script(
        "const gd = document.getElementById('scatter-Mass-Max_Speed');"
        "gd.emit('plotly_selected', {range: {x: [0, 1e6], y: [-1, 1e6]}, points: gd.data[0].x.map((v, i) => ({}))})")
    link = wait(browser, lambda d: d.find_elements(By.ID, "picked-link"), what="the selection link")[0]
    assert link.text == f"list the {flying} selected designs"
    link.click()
    wait(browser, list_ready(browser, "Mass_min=0"), what="the list of the selection")
    assert len(rows(browser)) == flying


def test_unknown_design_is_an_html_page_with_the_way_back(browser, browser_url):
    browser.get(browser_url + "design/no_such_design")
    assert "no design named" in browser.find_element(By.CSS_SELECTOR, ".error").text
    browser.find_element(By.LINK_TEXT, "Back to the designs list").click()
    wait(browser, list_ready(browser), what="the list")


def test_component_and_exact_count_filters_in_the_form(browser, browser_url, client):
    cols = {c["key"]: c for c in client.get("/api/columns").json()}
    motor = cols["motor"]["choices"][0]
    expected = client.get("/api/designs", params={"motor": motor, "limit": 1000}).json()["total"]
    browser.get(browser_url)
    wait(browser, list_ready(browser), what="the designs list")
    assert not browser.find_elements(By.CSS_SELECTOR, "th[data-key=motor]")  # a filter, not a column
    browser.execute_script(
        "const s = document.getElementById('f-motor'); s.options[0].selected = true;"
        "s.dispatchEvent(new Event('change'))")
    wait(browser, lambda d: "motor=" in d.current_url and len(rows(d)) == expected, what="the motor filter")
    wings = cols["n_wings"]["choices"][-1]
    browser.execute_script(
        "const s = document.getElementById('f-n_wings-eq'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('change'))", str(wings))
    wait(browser, lambda d: f"n_wings={wings}" in d.current_url and all(
        r["n_wings"] == str(wings) for r in rows(d)), what="the exact wing count")


def test_design_page_view_is_kept_in_the_link(browser, browser_url, client):
    listing = client.get("/api/designs", params={"limit": 1000}).json()["rows"]
    name = next(r["name"] for r in listing if r["status"] == "ok")
    browser.get(browser_url + "design/" + name)
    wait(browser, lambda d: data(d, "view") == "ready" and data(d, "trims"), what="a design that trims")
    browser.find_element(By.CSS_SELECTOR, "#views button[data-view=side]").click()
    wait(browser, lambda d: data(d, "camera") == "side", what="the side view")
    select = browser.find_element(By.ID, "trim-column")
    browser.execute_script("arguments[0].value = '8'; arguments[0].dispatchEvent(new Event('change'))", select)
    browser.find_element(By.ID, "show-points").click()
    wait(browser, lambda d: "points=1" in d.current_url and "view=side" in d.current_url, what="the view in the URL")
    shared = browser.current_url
    assert "trims=total_power" in shared
    browser.get("about:blank")
    browser.get(shared)
    wait(browser, lambda d: data(d, "view") == "ready", what="the shared view")
    eye = browser.execute_script("return document.getElementById('view3d').layout.scene.camera.eye")
    assert eye["x"] == 0 and eye["y"] < -1
    assert browser.execute_script("return document.getElementById('trims').data[0].name") == "total_power"
    assert browser.find_element(By.ID, "show-points").is_selected()


def test_dataset_lasso_becomes_a_list_filter(browser, browser_url, client):
    browser.get(browser_url + "dataset")
    wait(browser, lambda d: data(d, "plots") == "6", what="the dataset plots")
    # a lasso around every design (a big square, drawn as many points as a hand would)
    browser.execute_script(
        "const gd = document.getElementById('scatter-Mass-Max_Speed'), xs = [], ys = [];"
        "for (let i = 0; i < 200; i++) { const t = i / 200 * 4; const s = t % 1;"
        "  const c = [[-1 + 1e3 * s, -1], [1e3, -1 + 1e3 * s], [1e3 - 1e3 * s, 1e3],"
        "             [-1, 1e3 - 1e3 * s]][Math.floor(t)];"
        "  xs.push(c[0]); ys.push(c[1]); }"
        "gd.emit('plotly_selected', {lassoPoints: {x: xs, y: ys}, points: gd.data[0].x.map(() => ({}))})")
    link = wait(browser, lambda d: d.find_elements(By.ID, "picked-link"), what="the lasso link")[0]
    href = link.get_attribute("href")
    assert "lasso=Mass%2CMax_Speed%2C" in href and len(parse_qs(urlsplit(href).query)["lasso"][0].split(",")) <= 2 + 128
    link.click()
    shown = client.get("/api/stats").json()["shown"]
    wait(browser, list_ready(browser, "lasso="), what="the list inside the lasso")
    assert browser.find_element(By.ID, "lasso-chip").text.startswith("inside a lasso on mass")
    assert len(rows(browser)) == shown
    browser.find_element(By.CSS_SELECTOR, "#lasso-chip button").click()
    wait(browser, lambda d: "lasso" not in d.current_url, what="the lasso removed")
