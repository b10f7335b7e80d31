"""uvicorn around the application: in the foreground (the command) or in a background thread (tests, bench).

:class:`BackgroundServer` binds first (port 0: any free port) and says which port it got.
"""

from __future__ import annotations

import threading
import time

import uvicorn
from starlette.applications import Starlette


def _config(app: Starlette, host: str, port: int) -> uvicorn.Config:
    return uvicorn.Config(app, host=host, port=port, log_level="warning", ws="websockets-sansio", lifespan="off")


def serve_forever(app: Starlette, host: str, port: int) -> None:
    """Serve ``app`` on ``host:port`` until interrupted (Ctrl-C)."""
    uvicorn.Server(_config(app, host, port)).run()


class BackgroundServer:
    """``app`` served in a daemon thread; :attr:`port` is the bound port once :meth:`start` returns."""

    def __init__(self, app: Starlette, host: str = "127.0.0.1", port: int = 0) -> None:
        self.host = host
        self._server = uvicorn.Server(_config(app, host, port))
        self._thread = threading.Thread(target=self._server.run, name="attendant-web", daemon=True)
        self.port = port

    def start(self, timeout_s: float = 10.0) -> BackgroundServer:
        """Start and wait until it listens (RuntimeError after ``timeout_s`` s)."""
        self._thread.start()
        deadline = time.monotonic() + timeout_s
        while not self._server.started:
            if time.monotonic() > deadline or not self._thread.is_alive():
                raise RuntimeError(f"the web server did not start on {self.host}:{self.port}")
            time.sleep(0.01)
        sockets = [s for server in self._server.servers for s in server.sockets]
        if sockets:
            self.port = int(sockets[0].getsockname()[1])
        return self

    @property
    def url(self) -> str:
        """``http://host:port``."""
        return f"http://{self.host}:{self.port}"

    def stop(self, timeout_s: float = 5.0) -> None:
        """Ask it to exit and wait up to ``timeout_s`` (s)."""
        self._server.should_exit = True
        self._thread.join(timeout_s)
