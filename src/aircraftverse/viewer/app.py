"""The FastAPI app: three static pages, the JSON API behind them, and the design files (confined to DIR)."""

from __future__ import annotations

import dataclasses
import importlib.util
import logging
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from starlette.exceptions import HTTPException as StarletteHTTPException

from ..pipeline.dataset import Dataset
from .columns import COLUMNS, ColumnKind
from .detail import read_detail
from .files import MEDIA_TYPES, design_file
from .parts import part_split
from .predictions import Predictor
from .query import QueryError, matching, neighbours, parse_query, run_query
from .summary import dataset_summary
from .table import DesignTable
from .thumbs import read_points, thumbnail_svg

log = logging.getLogger(__name__)
log.addHandler(logging.NullHandler())

STATIC = Path(__file__).parent / "static"
_ASSET_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
                ".css": "text/css; charset=utf-8", ".svg": "image/svg+xml"}
#: the browser may load only what this server sends; no inline or remote scripts
SECURITY_HEADERS = {
    "Content-Security-Policy": "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
                               "img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; "
                               "base-uri 'none'; form-action 'self'; frame-ancestors 'none'",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
    "Cross-Origin-Resource-Policy": "same-origin",
}


def plotly_js() -> Path | None:
    """``plotly.min.js`` from the installed plotly package (served locally, no CDN), or None."""
    spec = importlib.util.find_spec("plotly")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "package_data" / "plotly.min.js"
    return path if path.is_file() else None


def static_assets() -> dict[str, Path]:
    """The files the server hands out under ``/static/``: the package's static folder and plotly.js."""
    assets = {p.name: p for p in STATIC.iterdir() if p.is_file() and p.suffix in _ASSET_TYPES}
    js = plotly_js()
    if js is not None:
        assets["plotly.min.js"] = js
    return assets


@dataclass(frozen=True)
class ColumnInfo:
    """A list column for the filter controls: its choices (choice and count columns) and value range."""

    key: str
    label: str
    kind: ColumnKind
    unit: str
    choices: list
    min: float | None
    max: float | None
    listed: bool = True


@dataclass(eq=False)
class ViewerState:
    """What the app serves: the resolved dataset folder and its index, read once."""

    root: Path
    dataset: Dataset
    table: DesignTable
    predictor: Predictor

    @cached_property
    def columns(self) -> list[ColumnInfo]:
        """The filter controls' data, computed once."""
        out = []
        for c in COLUMNS:
            v = self.table.values[c.key]
            lo = hi = None
            if c.is_numeric and (v == v).any():
                lo, hi = float(min(x for x in v if x == x)), float(max(x for x in v if x == x))
            out.append(ColumnInfo(c.key, c.label, c.kind, c.unit,
                                  self.table.choices(c.key) if c.kind in ("choice", "count", "parts") else [], lo, hi,
                                  c.listed))
        return out

    @cached_property
    def summary(self):
        """The dataset page's data (the ``aircraftverse stats`` table and the plots), computed once."""
        from ..pipeline.stats import summary_table

        return dataset_summary(self.table, summary_table(self.dataset.index))

    def position(self, name: str) -> int:
        """Row of the design ``name`` (its name or folder); 404 when there is none."""
        r = self.table.find(name)
        if r is None:
            raise HTTPException(404, f"no design named {name[:80]!r} in this dataset")
        return r


def with_components(root: Path, index, folders=()):
    """The index with what each design is made of (:mod:`~aircraftverse.viewer.components`) joined by folder
    (``folders``: the dataset's design folder paths, where known)."""
    from .components import component_frame
    from .table import _folder

    names = [_folder(f) for f in (index["folder"].tolist() if "folder" in index else [])]
    parts = component_frame(root, [f for f in names if f], {p.name: p for p in folders})
    if not len(parts):
        return index
    index = index.drop(columns=[c for c in parts.columns if c != "folder" and c in index])
    return index.merge(parts, on="folder", how="left") if "folder" in index else index


def _clean(value):
    """JSON-ready data: NaN and infinities become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def _json(record, status: int = 200) -> JSONResponse:
    data = dataclasses.asdict(record) if dataclasses.is_dataclass(record) else record
    return JSONResponse(_clean(data), status_code=status)


def design_zip(root: Path, rows) -> bytes:
    """A zip archive of the design folders of ``rows`` (``<folder>/<file>``, files inside ``root`` only)."""
    import io
    import zipfile

    from ..pipeline.record import DESIGN_FILES

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
        for row in rows:
            for file in DESIGN_FILES:
                path = design_file(root, row.folder, file)
                if path is not None:
                    zf.write(path, f"{row.folder}/{file}")
    return buf.getvalue()


@lru_cache(maxsize=4096)
def _thumbnail(path: str, stamp: int) -> str:
    return thumbnail_svg(read_points(Path(path)))


def create_app(root, *, predictions: bool = True, hosts=None) -> FastAPI:
    """The viewer app over a dataset folder (this project's layout or the original AircraftVerse one).

    ``hosts``: the Host header names it answers (default the loopback names; see
    :func:`~aircraftverse.viewer.server.allowed_hosts`); a request naming another host gets 400, so
    that a web page on another origin cannot read the dataset through DNS rebinding. Nothing outside
    ``root`` is read: design folders and files that are links out of it are left out.

    Raises
    ------
    AircraftVerseError
        When ``root`` is not a dataset folder or its index cannot be read.
    """
    from starlette.middleware.trustedhost import TrustedHostMiddleware

    from .server import allowed_hosts

    root = Path(root).resolve()
    dataset = Dataset(root, confined=True)
    state = ViewerState(root, dataset, DesignTable.from_index(with_components(root, dataset.index, dataset.folders)),
                        Predictor(predictions))
    assets = static_assets()
    app = FastAPI(title="AircraftVerse viewer", docs_url=None, redoc_url=None, openapi_url=None)
    app.state.viewer = state
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=list(hosts or allowed_hosts()), www_redirect=False)
    _add_handlers(app)
    _add_pages(app, state, assets)
    _add_api(app, state)
    return app


#: the routes whose answers are data (JSON, files, pictures) even for a browser
_DATA_PREFIXES = ("/api/", "/files/", "/thumbs/", "/static/")
#: at most this many designs in one zip download, and side by side on the compare page
MAX_SELECTED = 100
MAX_COMPARED = 4


def _wants_html(request: Request) -> bool:
    """Whether an error answer should be a page: a browser asking for a page, not the API or a file."""
    return not request.url.path.startswith(_DATA_PREFIXES) and "text/html" in request.headers.get("accept", "")


def error_page(status: int, detail: str) -> str:
    """An HTML error page in the viewer's layout, with the way back (the message is escaped text)."""
    import html
    from http import HTTPStatus

    try:
        title = f"{status} {HTTPStatus(status).phrase}"
    except ValueError:
        title = str(status)
    return (
        '<!doctype html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)} · AircraftVerse viewer</title>"
        '<link rel="icon" href="/static/favicon.svg" type="image/svg+xml">'
        '<link rel="stylesheet" href="/static/viewer.css"></head><body>'
        '<header class="top"><span class="brand">AircraftVerse viewer</span><a href="/">Designs</a>'
        '<a href="/dataset">Dataset</a></header><main>'
        f'<h1>{html.escape(title)}</h1><div class="error" role="alert">{html.escape(str(detail))}</div>'
        '<p><a href="/">Back to the designs list</a></p></main></body></html>\n')


def _add_handlers(app: FastAPI) -> None:
    """Security headers on every answer; HTTP errors → an HTML page for browsers, JSON for the API; bad
    queries → 400; anything else → 500 with a log entry."""

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, err: StarletteHTTPException):
        headers = getattr(err, "headers", None)
        if _wants_html(request):
            return HTMLResponse(error_page(err.status_code, err.detail), status_code=err.status_code, headers=headers)
        return JSONResponse({"detail": err.detail}, status_code=err.status_code, headers=headers)

    @app.middleware("http")
    async def security_headers(request: Request, call_next):
        response = await call_next(request)
        for key, value in SECURITY_HEADERS.items():
            response.headers.setdefault(key, value)
        return response

    @app.exception_handler(QueryError)
    async def bad_query(request: Request, err: QueryError):
        if _wants_html(request):
            return HTMLResponse(error_page(400, str(err)), status_code=400)
        return JSONResponse({"detail": str(err)}, status_code=400)

    @app.exception_handler(Exception)
    async def internal_error(request: Request, err: Exception):
        log.exception("error answering %s", request.url.path)
        return JSONResponse({"detail": "internal error (see the server log)"}, status_code=500)


def _add_pages(app: FastAPI, state: ViewerState, assets: dict) -> None:
    """The three HTML pages and their static assets."""

    def page(name: str) -> FileResponse:
        return FileResponse(assets[name], media_type=_ASSET_TYPES[".html"], headers={"Cache-Control": "no-cache"})

    @app.get("/", include_in_schema=False)
    def designs_page():
        return page("designs.html")

    @app.get("/design/{name}", include_in_schema=False)
    def design_page(name: str):
        state.position(name)
        return page("design.html")

    @app.get("/dataset", include_in_schema=False)
    def dataset_page():
        return page("dataset.html")

    @app.get("/compare", include_in_schema=False)
    def compare_page(designs: str = ""):
        names = [n for n in designs.split(",") if n]
        if not 2 <= len(names) <= MAX_COMPARED:
            raise HTTPException(400, f"give 2 to {MAX_COMPARED} designs to compare, separated by commas "
                                     f"(e.g. /compare?designs=design_1,design_2); got {len(names)}")
        for n in names:
            state.position(n)
        return page("compare.html")

    @app.get("/static/{asset}", include_in_schema=False)
    def static(asset: str):
        path = assets.get(asset)
        if path is None:
            raise HTTPException(404, "no such asset")
        cache = "max-age=86400" if asset == "plotly.min.js" else "no-cache"
        return FileResponse(path, media_type=_ASSET_TYPES[path.suffix], headers={"Cache-Control": cache})


def _add_api(app: FastAPI, state: ViewerState) -> None:
    """The JSON API, the design files and the thumbnails."""

    @app.get("/api/columns")
    def columns():
        return _json([dataclasses.asdict(c) for c in state.columns])

    @app.get("/api/designs")
    def designs(request: Request):
        return _json(run_query(state.table, parse_query(request.query_params.multi_items())))

    def listed(request: Request):
        """The positions of every design the list's query selects (its page left out), in its order."""
        items = [(k, v) for k, v in request.query_params.multi_items() if k not in ("limit", "offset")]
        return matching(state.table, parse_query(items))

    @app.get("/api/designs.csv")
    def designs_csv(request: Request):
        text = state.table.frame(listed(request)).to_csv(index=False, float_format="%.10g")
        return Response(text, media_type="text/csv; charset=utf-8",
                        headers={"Content-Disposition": 'attachment; filename="designs.csv"'})

    @app.get("/api/designs.parquet")
    def designs_parquet(request: Request):
        import io

        buf = io.BytesIO()
        state.table.frame(listed(request)).to_parquet(buf, index=False)
        return Response(buf.getvalue(), media_type="application/vnd.apache.parquet",
                        headers={"Content-Disposition": 'attachment; filename="designs.parquet"'})

    @app.get("/api/designs.zip")
    def designs_zip(designs: str = ""):
        rows = [state.table.row(r) for r in selected(designs)]
        return Response(design_zip(state.root, rows), media_type="application/zip",
                        headers={"Content-Disposition": 'attachment; filename="designs.zip"'})

    def selected(text: str) -> list[int]:
        names = [n for n in text.split(",") if n]
        if not names:
            raise HTTPException(400, "designs: give one or more design names, separated by commas")
        if len(names) > MAX_SELECTED:
            raise HTTPException(400, f"designs: at most {MAX_SELECTED} designs at once, got {len(names)}")
        return list(dict.fromkeys(state.position(n) for n in names))

    @app.get("/api/designs/{name}")
    def design(name: str):
        return _json(read_detail(state.root, state.table.row(state.position(name))))

    @app.get("/api/designs/{name}/neighbours")
    def design_neighbours(name: str, request: Request):
        r = state.position(name)  # the list's whole query is checked; its page (limit, offset) does not matter
        return _json(neighbours(state.table, parse_query(request.query_params.multi_items()), r))

    @app.get("/api/designs/{name}/parts")
    def design_parts(name: str):
        return _json(part_split(state.root, state.table.row(state.position(name)).folder))

    @app.get("/api/designs/{name}/predictions")
    def design_predictions(name: str):
        row = state.table.row(state.position(name))
        folder = design_file(state.root, row.folder, "design_tree.json")
        return _json(state.predictor.predict(folder.parent if folder else None, row, state.root))

    @app.get("/api/stats")
    def stats():
        return _json(state.summary)

    @app.get("/files/{name}/{file}")
    def design_file_route(name: str, file: str):
        row = state.table.row(state.position(name))
        path = design_file(state.root, row.folder, file)
        if path is None:
            raise HTTPException(404, f"no file {file[:80]!r} for this design")
        return FileResponse(path, media_type=MEDIA_TYPES[file], filename=file)

    @app.get("/thumbs/{name}.svg", include_in_schema=False)
    def thumbnail(name: str):
        row = state.table.row(state.position(name))
        path = design_file(state.root, row.folder, "pointCloud.npy")
        svg = _thumbnail(str(path), path.stat().st_mtime_ns) if path else thumbnail_svg(None)
        return Response(svg, media_type="image/svg+xml", headers={"Cache-Control": "max-age=3600"})

