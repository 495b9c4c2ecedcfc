"""Security of the viewer: only files under DIR, traversal in every spelling answers 404, no 500s, safe defaults."""

from __future__ import annotations

import http.client
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import urlsplit

import pytest

pytest.importorskip("fastapi", reason="the viewer extra (fastapi) is not installed")

SECRET = '{"secret": "do not serve"}'  # what the outside fixture's files hold
STATIC = Path(__file__).resolve().parents[2] / "src" / "aircraftverse" / "viewer" / "static"


def raw_get(base: str, path: str) -> tuple[int, bytes]:
    """GET ``path`` exactly as written (no client-side normalisation of ``..`` or escapes)."""
    parts = urlsplit(base)
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=10)
    try:
        conn.putrequest("GET", path, skip_accept_encoding=True)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


TRAVERSALS = [
    "/files/design_1/../../../../../../etc/passwd",
    "/files/design_1/..%2F..%2F..%2F..%2F..%2Fetc%2Fpasswd",
    "/files/design_1/%2e%2e%2f%2e%2e%2f%2e%2e%2fsecret.json",
    "/files/design_1/%252e%252e%252fsecret.json",
    "/files/..%2F..%2Foutside/secret.json",
    "/files/design_1/%2Fetc%2Fpasswd",
    "/files//etc/passwd",
    "/files/design_1//etc/passwd",
    "/files/design_1/..",
    "/files/design_1/.",
    "/files/design_1/output.json%00.png",
    "/files/design_1/C:%5Cwindows%5Cwin.ini",
    "/files/design_1/..%5C..%5Csecret.json",
    "/static/..%2F..%2Fapp.py",
    "/static/../app.py",
    "/static/%2e%2e/app.py",
    "/design/..%2F..%2F..%2Fetc%2Fpasswd",
    "/thumbs/..%2F..%2Fsecret.svg",
    "/api/designs/..%2F..%2Fsecret",
    "//etc/passwd",
    "/../../etc/passwd",
]


@pytest.mark.parametrize("path", TRAVERSALS)
def test_traversal_answers_404(live_url, path):
    status, body = raw_get(live_url, path)
    assert status == 404, (path, status, body[:200])
    assert b"root:" not in body and SECRET.encode() not in body


def test_symlinks_and_tampered_index_rows_that_leave_dir(live_url, damaged_dataset):
    import pandas as pd

    df = pd.read_parquet(damaged_dataset / "index.parquet").set_index("k")
    cases = [("design_5", "design_tree.json"),       # a file symlinked to outside DIR
             (df.loc[8, "id"], "output.json"),      # an index row whose folder is ../outside
             (df.loc[9, "id"], "output.json"),      # an index row naming a folder symlinked outside
             ("design_99", "output.json")]
    for name, file in cases:
        status, body = raw_get(live_url, f"/files/{name}/{file}")
        assert status == 404, (name, file, status)
        assert SECRET.encode() not in body
    status, body = raw_get(live_url, "/files/design_6/output.json")  # a symlink inside DIR is served
    assert status == 200 and body == (damaged_dataset / "design_1" / "output.json").read_bytes()
    status, body = raw_get(live_url, f"/api/designs/{df.loc[9, 'id']}")
    assert status == 200 and SECRET.encode() not in body and b'"output":null' in body


@pytest.mark.parametrize("query", ["q=%00", "q=%ff%fe", "sort=%3Cscript%3E", "Mass_min=1e999", "limit=1.5",
                                   "offset=%20", "q=" + "%F0%9F%9B%A9" * 10, "hub_type=%00", "n_wings=1e400",
                                   "order=", "sort=", "Mass_min=0x10", "&&&", "=1", "q"])
def test_odd_queries_never_fail_on_the_server(damaged_client, query):
    r = damaged_client.get("/api/designs?" + query)
    assert r.status_code in (200, 400), (query, r.status_code, r.text[:200])
    assert "Traceback" not in r.text


def test_every_design_of_a_damaged_dataset_answers(damaged_client):
    names = [r["name"] for r in damaged_client.get("/api/designs?limit=1000").json()["rows"]]
    for name in names:
        for suffix in ("", "/neighbours", "/parts"):
            r = damaged_client.get(f"/api/designs/{name}{suffix}")
            assert r.status_code == 200, (name, suffix, r.text[:200])
        assert damaged_client.get(f"/thumbs/{name}.svg").status_code == 200


def test_security_headers(client):
    r = client.get("/")
    csp = r.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "unsafe-eval" not in csp and "object-src 'none'" in csp
    assert r.headers["x-content-type-options"] == "nosniff" and r.headers["x-frame-options"] == "DENY"
    assert client.get("/api/designs?sort=bad").headers["x-content-type-options"] == "nosniff"


def test_front_end_never_parses_data_as_code_or_markup():
    sources = {p.name: p.read_text() for p in STATIC.iterdir() if p.suffix in (".js", ".html")}
    assert {"common.js", "designs.js", "design.js", "dataset.js", "formats.js"} <= set(sources)
    for name, text in sources.items():
        for pattern in (r"\beval\s*\(", r"new\s+Function", r"innerHTML", r"outerHTML", r"insertAdjacentHTML",
                        r"document\.write", r"https?://", r"<script>"):
            assert not re.search(pattern, text), (name, pattern)
    for name, text in sources.items():
        if name.endswith(".html"):  # scripts only from this server
            assert re.findall(r'<script src="([^"]+)"', text) and all(
                s.startswith("/static/") for s in re.findall(r'<script src="([^"]+)"', text))


def _serve(args, timeout=60):
    return subprocess.Popen([sys.executable, "-m", "aircraftverse", "serve", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _first_line(stream, proc, timeout=60):
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(stream, selectors.EVENT_READ)
    if not sel.select(timeout):
        proc.kill()
        pytest.fail("aircraftverse serve printed nothing")
    return stream.readline()


def test_serve_binds_loopback_by_default_and_warns_otherwise(built_dataset):
    proc = _serve([str(built_dataset), "--port", "0"])
    try:
        line = _first_line(proc.stdout, proc)
        assert "http://127.0.0.1:" in line and "12 designs" in line, line
        url = re.search(r"http://\S+/", line).group(0)
        status, body = raw_get(url, "/api/designs?limit=1")
        assert status == 200 and b'"total":12' in body
    finally:
        proc.terminate()
        proc.wait(20)
    assert "warning" not in proc.stderr.read()
    proc = _serve([str(built_dataset), "--host", "0.0.0.0", "--port", "0"])
    try:
        warning = _first_line(proc.stderr, proc)
        assert warning.startswith("warning: serving on 0.0.0.0") and "no login" in warning
        assert "http://0.0.0.0:" in _first_line(proc.stdout, proc)
    finally:
        proc.terminate()
        proc.wait(20)


@pytest.mark.parametrize("argv, words", [
    (["NOPE"], "not a dataset folder"),
    (["{root}", "--port", "70000"], "expected an integer in 0..65,535"),
    (["{root}", "--port", "{busy}"], "cannot listen on 127.0.0.1:"),
    (["{root}", "--host", "no.such.host.invalid"], "cannot listen on no.such.host.invalid"),
])
def test_serve_user_errors_are_one_line(built_dataset, tmp_path, capsys, argv, words):
    import socket

    from aircraftverse.cli import main

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        args = [a.format(root=built_dataset, busy=busy.getsockname()[1]) for a in argv]
        if args[0] == "NOPE":
            args[0] = str(tmp_path / "nope")
        assert main(["serve", *args]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1, err
