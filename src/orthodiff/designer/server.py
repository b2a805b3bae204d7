"""The designer's local web server: a Bokeh server serving :func:`.app.make_document`.

Security defaults: the server listens on the loopback interface only (``127.0.0.1``, so
other hosts cannot connect), answers only requests addressed to ``localhost:PORT`` or
``127.0.0.1:PORT`` (the ``Host`` header: a page of another site whose name is made to
resolve to this computer, DNS rebinding, gets 403) and accepts the page's websocket only from
those origins.  Uploads are size-limited and read by the
library's readers; no user text is evaluated.  Nothing is printed here: the command line
prints the URL (``on_ready``).
"""

from __future__ import annotations

import errno
import socket
from collections.abc import Callable
from pathlib import Path

__all__ = ["LOOPBACK", "make_server", "serve", "url_of"]

#: The default (and only tested) address: the loopback interface.
LOOPBACK = "127.0.0.1"
#: Attempts at a free port before giving up (another program may take the port chosen
#: between the probe and the bind).
_PORT_ATTEMPTS = 20


def _free_port(host: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def _origins(host: str, port: int) -> list[str]:
    origins = [f"localhost:{port}", f"127.0.0.1:{port}"]
    if host not in ("127.0.0.1", "localhost"):
        origins.append(f"{host}:{port}")
    return origins


def _local_only(origins: list[str]):
    """A Bokeh auth provider letting through only requests whose ``Host`` is one of
    ``origins`` (any other gets 403 with a one-line reason)."""
    from bokeh.server.auth_provider import AuthProvider
    from tornado.web import RequestHandler

    allowed = frozenset(o.lower() for o in origins)

    class Refused(RequestHandler):
        def get(self):
            self.set_status(403)
            self.set_header("Content-Type", "text/plain; charset=utf-8")
            self.finish("orthodiff designer: refused, the page is served only at "
                        + " or ".join(f"http://{o}/" for o in origins) + "\n")

    class LocalOnly(AuthProvider):
        @property
        def get_user(self):
            return lambda handler: ("local" if handler.request.host.lower() in allowed
                                    else None)

        @property
        def login_url(self):
            return "/refused"

        @property
        def login_handler(self):
            return Refused

    return LocalOnly()


def _read_input(input) -> object:
    """The signal of the file ``input``, read by the same parser as an upload."""
    from . import model

    path = Path(input)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise OSError(f"cannot read INPUT {str(path)!r}: {exc.strerror or exc}") from None
    return model.parse_upload(data, path.name)


def make_server(port: int | None = None, host: str = LOOPBACK, input=None, io_loop=None):
    """A Bokeh server of the designer, bound but not started.

    Parameters
    ----------
    port : int, optional
        The port; None (or 0): a free port, chosen by the system.
    host : str, optional
        The address to listen on; the default, the loopback interface, refuses other hosts.
        Another address of this computer serves the page under that address (and
        ``localhost``) only, to whoever can reach it: there is no authentication.
    input : str or path, optional
        A CSV or NPY file every new page shows as its uploaded signal (read once, now, so a
        bad file fails before the server starts).
    io_loop : tornado.ioloop.IOLoop, optional
        The loop to serve on (default: the current one).

    Returns
    -------
    bokeh.server.server.Server
        Call ``start()`` then run its ``io_loop``; :func:`url_of` gives its address.

    Raises
    ------
    OSError
        ``port`` is taken, or ``input`` cannot be read.
    ValueError
        ``input`` is not a signal the readers accept (the reader's message).

    Examples
    --------
    >>> s = make_server()
    >>> url_of(s).startswith("http://127.0.0.1:"), s.address
    (True, '127.0.0.1')
    >>> s.stop()
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    from . import app

    signal = _read_input(input) if input is not None else None

    def modify(doc):
        app.make_document(doc, signal=signal)

    application = Application(FunctionHandler(modify))
    kwargs = dict(address=host, io_loop=io_loop, num_procs=1,
                  websocket_max_message_size=app.WEBSOCKET_MAX_BYTES)
    def bound(p):
        origins = _origins(host, p)
        return Server({"/": application}, port=p, allow_websocket_origin=origins,
                      auth_provider=_local_only(origins), **kwargs)

    if port:
        try:
            return bound(port)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise OSError(exc.errno, f"port {port} is in use: choose another --port, or "
                              "omit it for a free one") from None
            raise
    for _ in range(_PORT_ATTEMPTS):
        p = _free_port(host)
        try:
            return bound(p)
        except OSError as exc:  # pragma: no cover - the port was taken in between
            if exc.errno != errno.EADDRINUSE:
                raise
    raise OSError(errno.EADDRINUSE, f"no free port found on {host} "  # pragma: no cover
                  f"in {_PORT_ATTEMPTS} attempts")


def url_of(server) -> str:
    """The page's address of a server from :func:`make_server`.

    Parameters
    ----------
    server : bokeh.server.server.Server

    Returns
    -------
    str

    Examples
    --------
    >>> s = make_server()
    >>> url_of(s) == f"http://127.0.0.1:{s.port}/"
    True
    >>> s.stop()
    """
    host = server.address or LOOPBACK
    if ":" in host:  # an IPv6 literal
        host = f"[{host}]"
    return f"http://{host}:{server.port}/"


def serve(port: int | None = None, open_browser: bool = True, input=None,
          host: str = LOOPBACK, on_ready: Callable[[str], None] | None = None) -> None:
    """Serve the designer until Ctrl-C (or a stop of the loop).

    Parameters
    ----------
    port : int, optional
        The port; None (or 0): a free port.
    open_browser : bool, optional
        Open the page in the default browser once the server listens.
    input : str or path, optional
        A CSV or NPY file shown as the uploaded signal (see :func:`make_server`).
    host : str, optional
        The address to listen on (default: loopback only).
    on_ready : callable, optional
        Called with the page's URL once the server listens (the command line prints it;
        the library prints nothing).

    Examples
    --------
    Stopped from inside the loop as soon as it is ready:

    >>> from tornado.ioloop import IOLoop
    >>> urls = []
    >>> def ready(url):
    ...     urls.append(url)
    ...     IOLoop.current().add_callback(IOLoop.current().stop)
    >>> serve(open_browser=False, on_ready=ready)
    >>> urls[0].startswith("http://127.0.0.1:")
    True
    """
    server = make_server(port=port, host=host, input=input)
    url = url_of(server)
    server.start()
    try:
        if on_ready is not None:
            on_ready(url)
        if open_browser:
            import webbrowser

            server.io_loop.add_callback(webbrowser.open, url)
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
