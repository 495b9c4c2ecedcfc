"""The JSON API and the pages over HTTP (FastAPI TestClient): lists, design data, files, stats, missing files."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("fastapi", reason="the viewer extra (fastapi) is not installed")

from aircraftverse.pipeline import Dataset  # noqa: E402
from aircraftverse.pipeline.record import DESIGN_FILES  # noqa: E402

N_DESIGNS = 12  # the built_dataset fixture's size


def _names(client, **params):
    r = client.get("/api/designs", params={"limit": 1000, **params})
    assert r.status_code == 200, r.text
    return [row["name"] for row in r.json()["rows"]]


def test_list_is_the_index(client, built_dataset):
    body = client.get("/api/designs").json()
    df = Dataset(built_dataset).index
    assert body["total"] == N_DESIGNS == len(df)
    first = body["rows"][0]
    ref = df.iloc[0]
    assert first["name"] == ref["id"] and first["folder"] == "design_1" and first["k"] == 1
    assert first["Mass"] == pytest.approx(ref["Mass"]) and first["hub_type"] == ref["hub_type"]
    assert set(first) == {"name", "folder", "k", "status", "hub_type", "n_propellers", "n_wings", "n_batteries",
                          "Mass", "Hover_Time", "Max_Distance", "Max_Speed", "Interferences", "split"}


def test_sort_filter_search_page(client, built_dataset):
    df = Dataset(built_dataset).index
    assert _names(client, sort="Mass", order="desc") == df.sort_values("Mass", ascending=False)["id"].tolist()
    hover = _names(client, Hover_Time_min=0.001, sort="Hover_Time")
    assert hover == df[df["Hover_Time"] > 0].sort_values("Hover_Time")["id"].tolist() and hover
    four = _names(client, n_propellers=4)
    assert four == df[df["n_propellers"] == 4]["id"].tolist()
    assert _names(client, q="DESIGN_1") == [i for i in df["id"] if "design_1" in i]
    page = client.get("/api/designs", params={"limit": 5, "offset": 5}).json()
    assert page["total"] == N_DESIGNS and [r["k"] for r in page["rows"]] == [6, 7, 8, 9, 10]


def test_columns_describe_the_filters(client, built_dataset):
    cols = {c["key"]: c for c in client.get("/api/columns").json()}
    df = Dataset(built_dataset).index
    assert cols["hub_type"]["choices"] == sorted(df["hub_type"].unique())
    assert cols["Mass"]["min"] == pytest.approx(df["Mass"].min()) and cols["Mass"]["unit"] == "kg"
    assert cols["n_propellers"]["choices"] == sorted(int(v) for v in df["n_propellers"].unique())


@pytest.mark.parametrize("query", ["sort=nope", "order=sideways", "limit=0", "limit=abc", "offset=-3", "Mass_min=x",
                                   "Mass_min=5&Mass_max=1", "unknown=1", "Hover_Time_max=NaN", "n_wings=two",
                                   "limit=99999999999999999999999", "sort=Mass&sort=k"])
def test_malformed_parameters_answer_400_with_a_message(client, query):
    r = client.get("/api/designs?" + query)
    assert r.status_code == 400
    detail = r.json()["detail"]
    assert isinstance(detail, str) and detail and "Traceback" not in detail
    name = client.get("/api/designs").json()["rows"][0]["name"]
    assert client.get(f"/api/designs/{name}/neighbours?" + query).status_code == 400


def test_design_data(client, built_dataset):
    df = Dataset(built_dataset).index
    ref = df[df["Hover_Time"] > 0].iloc[0]
    body = client.get(f"/api/designs/{ref['id']}").json()
    assert body["row"]["name"] == ref["id"]
    metrics = {m["key"]: m for m in body["output"]}
    out = json.loads((built_dataset / ref["folder"] / "output.json").read_text())
    assert metrics["Hover_Time"]["value"] == pytest.approx(out["Hover_Time"]) and metrics["Mass"]["unit"] == "kg"
    trims = np.load(built_dataset / ref["folder"] / "trims.npy")
    cols = {c["name"]: c for c in body["trims"]["columns"]}
    assert len(cols) == 12 and cols["flight_time"]["unit"] == "s"
    assert cols["flight_time"]["values"][0] == pytest.approx(trims[0, 1])
    assert body["trims"]["speed_m_s"][:3] == [0.0, 1.0, 2.0] and body["trims"]["trimmed"][0]
    assert body["tree"]["name"] == ref["id"]
    files = {f["name"]: f for f in body["files"]}
    assert list(files) == list(DESIGN_FILES)
    assert files["Geom.stp"]["status"] == "missing"  # this build left STEP out
    assert all(f["status"] == "ok" for n, f in files.items() if n != "Geom.stp")
    by_folder = client.get(f"/api/designs/{ref['folder']}").json()  # the folder name works as well
    assert by_folder["row"] == body["row"]


def test_files_are_the_files(client, built_dataset):
    for name in DESIGN_FILES:
        r = client.get(f"/files/design_2/{name}")
        if name == "Geom.stp":
            assert r.status_code == 404
            continue
        assert r.status_code == 200, name
        assert r.content == (built_dataset / "design_2" / name).read_bytes()
        assert "attachment" in r.headers["content-disposition"]
    assert client.get("/files/design_2/cadfile.stl").headers["content-type"] == "model/stl"
    assert client.get("/files/design_2/index.parquet").status_code == 404


def test_neighbours(client, built_dataset):
    df = Dataset(built_dataset).index.sort_values("Mass")
    ids = df["id"].tolist()
    nb = client.get(f"/api/designs/{ids[3]}/neighbours", params={"sort": "Mass", "offset": 40}).json()
    assert nb == {"total": N_DESIGNS, "position": 3, "prev": ids[2], "next": ids[4]}


def test_parts_split_matches_the_stl(client, built_dataset):
    pytest.importorskip("manifold3d", reason="the part split needs the cad extra")
    body = client.get("/api/designs/design_3/parts").json()
    assert body["known"], body["reason"]
    raw = (built_dataset / "design_3" / "cadfile.stl").read_bytes()
    assert sum(r["triangles"] for r in body["runs"]) == int.from_bytes(raw[80:84], "little")
    assert {"hub", "motor", "propeller"} <= {r["kind"] for r in body["runs"]}


def test_stats(client, built_dataset):
    body = client.get("/api/stats").json()
    df = Dataset(built_dataset).index
    assert body["designs"] == body["shown"] == N_DESIGNS and body["table"].startswith(f"designs: {N_DESIGNS}")
    props = next(c for c in body["counts"] if c["key"] == "n_propellers")
    assert dict(zip(props["values"], props["counts"])) == df["n_propellers"].value_counts().to_dict()
    series = {s["key"]: s["values"] for s in body["series"]}
    assert series["Mass"] == pytest.approx(df["Mass"].tolist()) and body["names"] == df["id"].tolist()
    assert ["Mass", "Hover_Time"] in body["scatters"]


def test_pages_and_assets(client):
    for path in ("/", "/dataset", "/design/design_1"):
        r = client.get(path)
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
        assert "cdn" not in r.text.lower() and "https://" not in r.text
        for src in ("/static/common.js", "/static/viewer.css"):
            assert src in r.text
    js = client.get("/static/plotly.min.js")
    assert js.status_code == 200 and len(js.content) > 1_000_000
    assert client.get("/design/design_999").status_code == 404
    assert client.get("/static/app.py").status_code == 404
    svg = client.get("/thumbs/design_1.svg")
    assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml" and b"<path" in svg.content


def test_missing_and_damaged_files_show_as_missing(damaged_client):
    states = {}
    for k in (2, 3, 4, 5, 6, 7):
        r = damaged_client.get(f"/api/designs/design_{k}")
        assert r.status_code == 200, (k, r.text)
        states[k] = r.json()
    files = {k: {f["name"]: f for f in body["files"]} for k, body in states.items()}
    assert files[2]["output.json"]["status"] == "damaged" and states[2]["output"] is None
    assert states[2]["trims"] is not None  # the rest of the page is there
    assert files[3]["trims.npy"]["status"] == "damaged" and states[3]["trims"] is None
    assert files[3]["pointCloud.npy"]["status"] == "damaged"  # a pickle is never loaded
    assert files[4]["cadfile.stl"]["status"] == "missing"
    assert files[5]["design_tree.json"]["status"] == "missing" and states[5]["tree"] is None  # leaves DIR
    assert files[6]["output.json"]["status"] == "ok"  # a symlink to a file inside DIR is fine
    assert files[7]["Geom.stp"]["status"] == "ok"
    assert damaged_client.get("/files/design_4/cadfile.stl").status_code == 404
    assert damaged_client.get("/thumbs/design_3.svg").status_code == 200  # grey square, no error
    assert damaged_client.get("/api/designs/design_4/parts").json()["known"] is False
    assert damaged_client.get("/api/designs").status_code == 200  # and the app keeps serving


def test_original_layout_without_index(original_layout, make_client):
    with make_client(original_layout, predictions=False) as c:
        body = c.get("/api/designs", params={"sort": "n_propellers", "order": "desc"}).json()
        assert body["total"] == 5
        props = [r["n_propellers"] for r in body["rows"]]
        assert props == sorted(props, reverse=True)
        name = body["rows"][0]["name"]
        detail = c.get(f"/api/designs/{name}").json()
        assert detail["output"] and detail["trims"] and detail["tree"]["name"] == name
        assert c.get(f"/files/{name}/cadfile.stl").content == (
            original_layout / detail["row"]["folder"] / "cadfile.stl").read_bytes()
        assert c.get("/api/stats").json()["designs"] == 5


def test_predictions_when_the_models_are_installed(built_dataset, make_client):
    pytest.importorskip("lightgbm", reason="the surrogate models need the learn extra")
    with make_client(built_dataset) as c:
        body = c.get("/api/designs/design_1/predictions").json()
        assert body["available"], body["reason"]
        by_label = {p["label"]: p for p in body["values"]}
        assert by_label["mass"]["predicted"] > 0 and by_label["mass"]["evaluated"] > 0
    with make_client(built_dataset, predictions=False) as c:
        body = c.get("/api/designs/design_1/predictions").json()
        assert body == {"available": False, "reason": body["reason"], "values": []} and "off" in body["reason"]


def test_original_layout_uses_the_builds_status_rule(built_dataset, original_layout, make_client):
    """A design that trims at no speed is ``no_trim`` in both layouts (the index of the build is the reference)."""
    built = Dataset(built_dataset).index.set_index("folder")["status"]
    with make_client(original_layout, predictions=False) as c:
        rows = c.get("/api/designs").json()["rows"]
    assert {r["folder"]: r["status"] for r in rows} == {f: built[f] for f in (r["folder"] for r in rows)}
    assert {"ok", "no_trim"} <= {r["status"] for r in rows}  # both kinds are there, or the test proves nothing


def test_browsers_get_an_html_error_page_and_the_api_keeps_json(client):
    for url in ("/design/no_such_design", "/no/such/route", "/compare?designs=design_1"):
        r = client.get(url, headers={"Accept": "text/html,application/xhtml+xml"})
        assert r.status_code in (400, 404) and r.headers["content-type"].startswith("text/html"), url
        assert '<a href="/">' in r.text and "viewer.css" in r.text and "<script" not in r.text
    evil = client.get("/design/<img src=x onerror=alert(1)>", headers={"Accept": "text/html"})
    assert evil.status_code == 404 and "<img" not in evil.text and "&lt;img src=x" in evil.text
    api = client.get("/api/designs/no_such_design", headers={"Accept": "text/html"})
    assert api.status_code == 404 and api.json()["detail"].startswith("no design named")
    assert client.get("/nope").json() == {"detail": "Not Found"}  # no Accept: text/html, as curl


def test_downloads_of_the_current_list(client, built_dataset):
    import io

    import pandas as pd

    query = {"sort": "Mass", "order": "desc", "status": "ok"}
    names = _names(client, **query)
    csv = client.get("/api/designs.csv", params={**query, "limit": 2, "offset": 1})  # the page does not matter
    assert csv.status_code == 200 and csv.headers["content-type"].startswith("text/csv")
    assert "attachment" in csv.headers["content-disposition"]
    frame = pd.read_csv(io.StringIO(csv.text))
    assert frame["name"].tolist() == names and set(frame["status"]) == {"ok"}
    parquet = pd.read_parquet(io.BytesIO(client.get("/api/designs.parquet", params=query).content))
    assert parquet["name"].tolist() == names and str(parquet["n_propellers"].dtype) == "Int64"
    assert parquet["Mass"].tolist() == pytest.approx(frame["Mass"].tolist())
    assert client.get("/api/designs.csv", params={"sort": "nope"}).status_code == 400


def test_zip_of_selected_designs(client, built_dataset):
    import io
    import zipfile

    names = _names(client)[:2]
    r = client.get("/api/designs.zip", params={"designs": ",".join(names)})
    assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
        members = sorted(zf.namelist())
        for m in members:
            assert zf.read(m) == (built_dataset / m).read_bytes()
    folders = sorted({m.split("/")[0] for m in members})
    assert folders == sorted(client.get(f"/api/designs/{n}").json()["row"]["folder"] for n in names)
    assert len(members) == sum(len(list((built_dataset / f).iterdir())) for f in folders)
    assert client.get("/api/designs.zip", params={"designs": "nope"}).status_code == 404
    assert client.get("/api/designs.zip").status_code == 400
    assert client.get("/api/designs.zip", params={"designs": ",".join(["design_1"] * 101)}).status_code == 400


def test_compare_page(client):
    names = _names(client)[:3]
    r = client.get("/compare", params={"designs": ",".join(names)})
    assert r.status_code == 200 and "compare.js" in r.text
    assert client.get("/compare", params={"designs": "design_1,nope"}).status_code == 404
    assert client.get("/compare", params={"designs": ",".join(names[:1])}).status_code == 400


def test_search_by_what_a_design_is_made_of(client, built_dataset):
    cols = {c["key"]: c for c in client.get("/api/columns").json()}
    assert cols["motor"]["kind"] == "parts" and not cols["motor"]["listed"] and cols["motor"]["choices"]
    motor = cols["motor"]["choices"][0]
    from aircraftverse.viewer.components import design_parts

    want = sorted(f.parent.name for f in built_dataset.glob("design_*/design_tree.json")
                  if motor in design_parts(json.loads(f.read_text()))["motor"])
    assert want and motor in (built_dataset / want[0] / "design_tree.json").read_text()
    got = client.get("/api/designs", params={"motor": motor, "limit": 1000}).json()["rows"]
    assert sorted(r["folder"] for r in got) == want and "motor" not in got[0]
    lo = cols["arm_max_mm"]["min"]
    shortest = client.get("/api/designs", params={"arm_max_mm_max": lo, "limit": 1000}).json()["total"]
    assert 1 <= shortest < N_DESIGNS
    two = client.get("/api/designs", params={"n_wings": 2, "limit": 1000}).json()["rows"]
    assert all(r["n_wings"] == 2 for r in two)
