"""Running the app: bind a socket (errors surface as ``OSError``), serve it with uvicorn, loopback checks."""

from __future__ import annotations

import ipaddress
import socket
import threading

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8050
#: the Host header names of this machine's loopback addresses
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")


def is_loopback(host: str) -> bool:
    """Whether ``host`` is only reachable from this machine (127.0.0.0/8, ::1, localhost)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _host_name(host: str) -> str:
    """``host`` as it appears in a Host header (IPv6 literals in brackets), lower case."""
    host = host.strip().lower()
    if ":" in host and not host.startswith("["):
        host = f"[{host}]"
    return host


def allowed_hosts(host: str = DEFAULT_HOST, extra=()) -> list[str]:
    """The Host header names the server answers (any other is refused: DNS rebinding).

    The loopback names, ``host`` itself, and ``extra``; on a wildcard address (0.0.0.0, ::) also
    this machine's host name, its fully qualified name and their addresses.
    """
    names = list(LOOPBACK_NAMES) + [_host_name(host)] + [_host_name(h) for h in extra]
    if host.strip("[]") in ("0.0.0.0", "::", ""):
        for name in {socket.gethostname(), socket.getfqdn()}:
            names.append(_host_name(name))
            try:
                names += [_host_name(info[4][0]) for info in socket.getaddrinfo(name, None)]
            except OSError:  # a name without addresses
                pass
    return list(dict.fromkeys(n for n in names if n and n not in ("0.0.0.0", "[::]")))


def bind(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> socket.socket:
    """A listening TCP socket on ``host:port`` (port 0 picks a free one); raises OSError (in use, bad host)."""
    infos = socket.getaddrinfo(host.strip("[]"), port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    return sock


def url_of(sock: socket.socket) -> str:
    """The http URL a bound socket answers on."""
    host, port = sock.getsockname()[:2]
    if ":" in host:
        host = f"[{host}]"
    return f"http://{host}:{port}/"


def make_server(app, sock: socket.socket, log_level: str = "warning"):
    """A ``uvicorn.Server`` for ``app`` (start it with :func:`run` or :func:`start_in_thread`)."""
    import uvicorn

    config = uvicorn.Config(app, log_level=log_level, access_log=log_level in ("info", "debug"), lifespan="off")
    return uvicorn.Server(config)


def run(app, sock: socket.socket, log_level: str = "warning") -> None:
    """Serve ``app`` on ``sock`` until interrupted."""
    make_server(app, sock, log_level).run(sockets=[sock])


def start_in_thread(app, sock: socket.socket):
    """Serve ``app`` on ``sock`` in a daemon thread; returns ``(server, thread)`` (set ``server.should_exit``)."""
    server = make_server(app, sock)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    return server, thread
