"""The explorer's web server: a small ASGI app (starlette, served by uvicorn) with the page,
its script and plotly.js from the installed plotly package (no CDN: the page works offline), and
the JSON API of api.py.

    GET  /               the page (and /favicon.ico, its icon)
    GET  /api/robot      the robot and the controls' ranges
    POST /api/solve      {pose, wrench, method, nu, t_min, t_max, map} -> tensions, geometry, polygon
"""

from __future__ import annotations

import json
import socket
from pathlib import Path
from typing import Any

from cdpr.explore.api import ApiError, Explorer
from cdpr.model.robot import Robot

__all__ = ["listening_socket", "make_app", "serve", "plotly_js"]

STATIC = Path(__file__).parent / "static"


def plotly_js() -> Path:
    """plotly.min.js as the plotly package installs it."""
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    if not path.is_file():  # pragma: no cover - every plotly release since 4 ships it there
        raise ImportError(f"plotly.min.js not found in the plotly package ({path})")
    return path


def make_app(robot: Robot) -> Any:
    """The ASGI application for ``robot``.

    Raises
    ------
    ImportError
        Without the explore extra (``pip install 'cdpr[explore]'``).
    """
    try:
        from starlette.applications import Starlette
        from starlette.requests import Request
        from starlette.responses import FileResponse, JSONResponse, Response
        from starlette.routing import Route
    except ImportError as e:
        raise ImportError("cdpr explore needs starlette, uvicorn and plotly: pip install 'cdpr[explore]'") from e
    explorer = Explorer(robot)
    script = plotly_js()

    def json_response(data: dict, status: int = 200) -> Response:
        return JSONResponse(data, status_code=status)

    async def page(request: Request) -> Response:
        return FileResponse(STATIC / "index.html", media_type="text/html")

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name == "plotly.min.js":
            return FileResponse(script, media_type="text/javascript")
        path = STATIC / name
        if name not in {p.name for p in STATIC.iterdir()} or not path.is_file():
            return json_response({"error": f"not found: {name}"}, 404)
        media = {".js": "text/javascript", ".css": "text/css", ".html": "text/html",
                 ".svg": "image/svg+xml"}.get(path.suffix, "text/plain")
        return FileResponse(path, media_type=media)

    async def favicon(request: Request) -> Response:  # (browsers ask for it whatever the page says)
        return FileResponse(STATIC / "favicon.svg", media_type="image/svg+xml")

    async def info(request: Request) -> Response:
        return json_response(explorer.info())

    async def solve(request: Request) -> Response:
        try:
            body = json.loads(await request.body() or b"{}")
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            return json_response({"error": f"request: not valid JSON ({e})"}, 400)
        try:
            return json_response(explorer.solve(body))
        except ApiError as e:
            return json_response({"error": str(e)}, 400)
        except ValueError as e:  # the library's own checks (an option out of range ...)
            return json_response({"error": str(e)}, 400)

    routes = [Route("/", page), Route("/favicon.ico", favicon), Route("/static/{name}", static), Route("/api/robot", info),
              Route("/api/solve", solve, methods=["POST"])]
    return Starlette(routes=routes)


def listening_socket(host: str = "127.0.0.1", port: int = 8050) -> socket.socket:
    """A socket bound to ``host``:``port`` and listening (port 0: a free port the system picks).

    Parameters
    ----------
    host : str
        An address of this machine (IPv4 or IPv6) or a host name.
    port : int
        0 to 65535.

    Returns
    -------
    socket.socket

    Raises
    ------
    OSError
        When the address cannot be had (in use, not this machine's, no permission).

    Examples
    --------
    >>> from cdpr.explore.server import listening_socket
    >>> sock = listening_socket("127.0.0.1", 0)
    >>> sock.getsockname()[1] > 0
    True
    >>> sock.close()
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    return socket.create_server((host, port), family=family)


def serve(robot: Robot, host: str = "127.0.0.1", port: int = 8050, *, open_browser: bool = False,
          sock: socket.socket | None = None) -> None:
    """Serves the explorer until interrupted, printing its URL first: the address is bound
    before the URL is printed, so the URL is one that answers (with port 0, the port picked).

    ``sock`` (from :func:`listening_socket`) serves on a socket already bound; ``host`` and
    ``port`` then only name it."""
    import uvicorn

    sock = listening_socket(host, port) if sock is None else sock
    port = sock.getsockname()[1]
    app = make_app(robot)
    config = uvicorn.Config(app, host=host, port=port, log_level="warning")
    server = uvicorn.Server(config)
    shown = host if host not in ("0.0.0.0", "::") else "127.0.0.1"
    url = f"http://{f'[{shown}]' if ':' in shown else shown}:{port}/"
    print(f"cdpr explore: {robot.name} at {url} (Ctrl-C stops)", flush=True)
    if open_browser:
        import threading
        import webbrowser

        threading.Timer(0.8, lambda: webbrowser.open(url)).start()
    server.run(sockets=[sock])
