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


def raw_request(base: str, path: str, headers: dict) -> tuple[int, bytes, dict]:
    """GET ``path`` with exactly these headers (a Host header of one's own included)."""
    parts = urlsplit(base)
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=10)
    try:
        conn.putrequest("GET", path, skip_host=True, skip_accept_encoding=True)
        for key, value in headers.items():
            conn.putheader(key, value)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read(), {k.lower(): v for k, v in response.getheaders()}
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


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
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


# ---------------------------------------------------------------- issue #27: links out of DIR, Host, paths

#: an output.json value that only the outside design holds
OUTSIDE_MASS = 4242.4242


@pytest.fixture(scope="module")
def linked_original(built_dataset, tmp_path_factory) -> Path:
    """An original-layout folder with links: a design folder and a file that leave it, a link to /etc, and a
    file link that stays inside."""
    import json
    import shutil

    base = tmp_path_factory.mktemp("linked")
    outside_design = base / "elsewhere" / "design_77"
    shutil.copytree(built_dataset / "design_1", outside_design)
    out = json.loads((outside_design / "output.json").read_text())
    out["Mass"] = OUTSIDE_MASS
    (outside_design / "output.json").write_text(json.dumps(out))
    (base / "elsewhere" / "x.json").write_text(json.dumps(out))
    root = base / "aircraftverse"
    for k in (1, 2, 3):
        shutil.copytree(built_dataset / f"design_{k}", root / f"design_{k}")
    (root / "design_50").symlink_to(outside_design, target_is_directory=True)   # a folder link out of DIR
    (root / "design_2" / "output.json").unlink()
    (root / "design_2" / "output.json").symlink_to(base / "elsewhere" / "x.json")  # a file link out of DIR
    (root / "design_3" / "output.json").unlink()
    (root / "design_3" / "output.json").symlink_to("../design_1/output.json")     # a link that stays inside
    (root / "design_60").symlink_to("/etc", target_is_directory=True)
    (root / "design_61").symlink_to("/", target_is_directory=True)
    return root


def test_links_out_of_dir_are_not_read_by_the_scan(linked_original, make_client):
    """The original layout's startup scan follows no link out of DIR: neither a linked design folder nor a
    linked file shows up in the list, the design page or the dataset plots (links to /etc and / are no
    designs); a link that stays inside is read."""
    import json

    with make_client(linked_original, predictions=False) as c:
        rows = {r["name"]: r for r in c.get("/api/designs?limit=100").json()["rows"]}
        folders = {r["folder"] for r in rows.values()}
        assert folders == {"design_1", "design_2", "design_3"}, folders
        text = json.dumps(rows) + c.get("/api/stats").text
        for name in rows:
            text += c.get(f"/api/designs/{name}").text
        assert str(OUTSIDE_MASS) not in text
        by_folder = {r["folder"]: r for r in rows.values()}
        assert by_folder["design_2"]["Mass"] is None                           # its output.json leaves DIR
        assert by_folder["design_3"]["Mass"] == by_folder["design_1"]["Mass"]  # the inside link is read
        for name in ("design_50", "design_60", "design_61"):
            assert c.get(f"/api/designs/{name}").status_code == 404


@pytest.mark.parametrize("host, status", [("evil.example", 400), ("evil.example:8050", 400), ("127.0.0.1.nip.io", 400),
                                          ("127.0.0.1", 200), ("localhost", 200), ("[::1]", 200), ("LOCALHOST", 200)])
def test_only_the_servers_own_host_names_are_answered(live_url, host, status):
    """DNS rebinding: a request whose Host header names another host gets 400 (no data, no redirect)."""
    port = urlsplit(live_url).port
    name = host if ":" in host and not host.startswith("[") else f"{host}:{port}"
    for path in ("/api/designs?limit=1", "/dataset/", "/"):
        got, body, headers = raw_request(live_url, path, {"Host": name})
        assert (got == 400) == (status == 400), (host, path, got)
        if status == 400:
            assert b"design" not in body and "location" not in headers, (host, path)


def test_allowed_hosts_follow_the_bound_address():
    import socket

    from aircraftverse.viewer.server import allowed_hosts

    assert allowed_hosts() == ["127.0.0.1", "localhost", "[::1]"]
    assert "10.1.2.3" in allowed_hosts("10.1.2.3") and "[fe80::1]" in allowed_hosts("fe80::1")
    assert "proxy.example" in allowed_hosts("127.0.0.1", ["Proxy.Example"])
    wildcard = allowed_hosts("0.0.0.0")
    assert socket.gethostname().lower() in wildcard and "0.0.0.0" not in wildcard


def test_pages_show_no_absolute_paths(built_dataset, tmp_path, make_client):
    """Messages about damaged files (the predictions card included) name files relative to DIR."""
    import shutil

    root = tmp_path / "dataset"
    shutil.copytree(built_dataset, root)
    (root / "design_3" / "design_tree.json").write_text('{"name": "x", "hub": ')    # damaged
    (root / "design_4" / "output.json").write_bytes(b"\xff\xfe{")                   # not UTF-8
    with make_client(root, predictions=True) as c:
        names = [r["name"] for r in c.get("/api/designs?limit=100").json()["rows"]]
        text = "".join(c.get(f"/api/designs/{n}{suffix}").text for n in names for suffix in ("", "/predictions"))
    assert str(root) not in text and str(root.resolve()) not in text
    assert "damaged" in text


def test_without_root():
    from aircraftverse.viewer.files import without_root

    root = Path("/data/av")
    assert without_root("cannot read /data/av/design_3/output.json", root) == "cannot read design_3/output.json"
    assert without_root("not a dataset folder: /data/av", root) == "not a dataset folder: ."
