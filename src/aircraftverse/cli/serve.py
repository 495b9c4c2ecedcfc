"""``aircraftverse serve``: browse a dataset folder in a web browser (the viewer)."""

from __future__ import annotations

import sys

from ..errors import AircraftVerseError
from ._options import positive_int


def _cmd_serve(args) -> int:
    try:
        from ..viewer.app import create_app
        from ..viewer.server import allowed_hosts, bind, is_loopback, run, url_of
    except ImportError as err:
        raise AircraftVerseError(f"the viewer needs the viewer extra ({err.name} is not installed): "
                                 "pip install 'aircraftverse[viewer]'") from None
    app = create_app(args.dir, predictions=not args.no_predictions, hosts=allowed_hosts(args.host, args.allow_host))
    state = app.state.viewer
    try:
        sock = bind(args.host, args.port)
    except OSError as err:
        raise AircraftVerseError(f"cannot listen on {args.host}:{args.port} ({err.strerror or err}); "
                                 "choose another --port or --host") from None
    if not is_loopback(args.host):
        print(f"warning: serving on {args.host}: anyone who can reach this machine on port "
              f"{sock.getsockname()[1]} can browse and download the dataset (there is no login)", file=sys.stderr)
    print(f"serving {state.root} ({len(state.table)} designs) at {url_of(sock)}  (Ctrl+C stops)", flush=True)
    try:
        run(app, sock, log_level=args.log_level)
    finally:
        sock.close()
    return 0


def register(sub) -> None:
    """Add the ``serve`` subcommand."""
    from ..viewer.server import DEFAULT_HOST, DEFAULT_PORT

    p = sub.add_parser("serve", help="browse a dataset in a web browser (designs, 3D views, trims, plots)",
                       description="Serve a dataset folder (this project's layout or the original AircraftVerse "
                                   "one) as web pages and a JSON API: a sortable, filterable designs list, a page "
                                   "per design (3D view, tree, metrics, trims, files) and the dataset plots. "
                                   "Everything is served locally; only files inside DIR are ever sent.")
    p.add_argument("dir", help="dataset folder")
    p.add_argument("--host", default=DEFAULT_HOST,
                   help=f"address to listen on (default {DEFAULT_HOST}: this machine only; another address "
                        "makes the dataset readable from the network and prints a warning)")
    p.add_argument("--port", type=positive_int(65535, minimum=0), default=DEFAULT_PORT,
                   help=f"port (default {DEFAULT_PORT}; 0 picks a free one)")
    p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="also answer requests for this host name (repeatable; e.g. the name a proxy or other "
                        "machines use). By default only the loopback names, --host itself and, on 0.0.0.0 or "
                        "::, this machine's names are answered: a request for any other host gets 400, so that "
                        "a web page elsewhere cannot read the dataset through DNS rebinding")
    p.add_argument("--no-predictions", action="store_true",
                   help="do not show the surrogate models' predictions on design pages")
    p.add_argument("--log-level", default="warning", choices=("critical", "error", "warning", "info", "debug"),
                   help="server log level (default warning; info logs every request)")
    p.set_defaults(func=_cmd_serve)
