"""The web application: the operator page, the robot's screen, the REST API and the websocket.

Routes:

- ``GET /`` (to ``/operator``), ``GET /operator``, ``GET /screen``, ``GET /static/...``: the pages;
- ``GET /api/state``: :func:`attendant.serve.snapshot.snapshot`; ``GET /api/events``: the record;
- ``GET /api/map``: ``{extent_m: [x_min, x_max, y_min, y_max], resolution_m, seats: [{id,
  corners_m}]}``; ``GET /api/map.png``: the map as an image (north up, one pixel a cell);
- ``GET /api/scoremap.png``: the waiting position's total score map as an image (404 without one);
- ``POST /api/stop``, ``/api/resume``, ``/api/pause``, ``/api/start``, ``/api/target`` (``{id}`` or
  ``{x_m, y_m}``), ``/api/screen`` (``{request}``): :func:`attendant.serve.operations.apply`;
  they need the token when the server has one (401 without it);
- ``WS /ws``: the state pushed ``page_hz`` times a second as ``{"type": "state", ...}``; a client
  sends ``{"action": A, "token": T, ...body}`` and gets ``{"type": "reply", "action": A, "ok":
  ..., "error": ...}``; a malformed message gets ``{"type": "error", "error": ...}`` and the
  connection stays open.

Nothing a client sends reaches the loop unchecked; every refusal is logged with its reason.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, RedirectResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from attendant.serve.access import Access, bearer
from attendant.serve.controls import Controls
from attendant.serve.loop import ServedLoop
from attendant.serve.operations import ACTIONS, apply, refuse
from attendant.serve.snapshot import snapshot
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.serve")

STATIC = Path(__file__).resolve().parent / "static"
"""The pages, scripts, style and the Foxglove layout (package data)."""

MAX_MESSAGE_BYTES = 4096
"""A websocket message or request body longer than this is refused (bytes)."""


@dataclass(frozen=True)
class ServeConfig:
    """The web side's settings: ``page_hz``, how often the websocket pushes the state (Hz)."""

    page_hz: float = 20.0

    def __post_init__(self) -> None:
        if not 0.0 < self.page_hz <= 100.0:
            raise ValueError(f"page_hz must be in (0, 100], got {self.page_hz}")


def map_png(grid: OccupancyGrid) -> bytes:
    """The map as a greyscale PNG, north up: free white, occupied dark, unknown grey."""
    img = np.full(grid.data.shape, 200, dtype=np.uint8)
    img[grid.data == 0] = 255
    img[grid.occupied] = 60
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(img[::-1])).save(out, format="PNG")
    return out.getvalue()


def score_png(total: np.ndarray[Any, Any]) -> bytes:
    """A score map ``(H, W)`` in ``[0, 1]`` as an RGBA PNG, north up: zero clear, best opaque red-yellow."""
    v = np.nan_to_num(np.asarray(total, dtype=np.float64), nan=0.0)
    peak = float(v.max()) if v.size else 0.0
    v = v / peak if peak > 0.0 else v
    rgba = np.zeros((*v.shape, 4), dtype=np.uint8)
    rgba[..., 0] = 255
    rgba[..., 1] = (255.0 * v).astype(np.uint8)
    rgba[..., 3] = np.where(v > 0.0, 60 + 170 * v, 0).astype(np.uint8)
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba[::-1]), mode="RGBA").save(out, format="PNG")
    return out.getvalue()


def _token(request: Request) -> str | None:
    return (
        request.headers.get("x-attendant-token")
        or bearer(request.headers.get("authorization"))
        or request.query_params.get("token")
    )


def create_app(runner: ServedLoop, controls: Controls, access: Access, config: ServeConfig | None = None) -> Starlette:
    """The application over a running (or about to run) loop; see the module docstring."""
    cfg = config or ServeConfig()
    grid = runner.scenario.grid
    png = map_png(grid)
    seats = [
        {
            "id": s.seat_id,
            "corners_m": [[float(x), float(y)] for x, y in s.corners_xy()],
        }
        for s in runner.scenario.seats
    ]

    async def page(request: Request) -> Response:
        name = request.url.path.strip("/") or "operator"
        return FileResponse(STATIC / f"{name}.html", media_type="text/html")

    async def home(_: Request) -> Response:
        return RedirectResponse("/operator")

    async def state(_: Request) -> Response:
        return JSONResponse(snapshot(runner, controls))

    async def events(_: Request) -> Response:
        return JSONResponse({"events": controls.events()})

    async def map_info(_: Request) -> Response:
        return JSONResponse(
            {
                "extent_m": list(grid.extent_m),
                "resolution_m": grid.resolution_m,
                "width": grid.width,
                "height": grid.height,
                "seats": seats,
                "scenario": runner.scenario.name,
                "token_required": access.required,
            }
        )

    async def map_image(_: Request) -> Response:
        return Response(png, media_type="image/png", headers={"Cache-Control": "max-age=3600"})

    async def score_image(_: Request) -> Response:
        frame = runner.latest()
        waiting = frame.report.waiting if frame is not None else None
        if waiting is None or waiting.maps is None:
            return JSONResponse({"ok": False, "error": "no waiting-position score map now"}, status_code=404)
        return Response(score_png(waiting.maps.total), media_type="image/png")

    async def control(request: Request) -> Response:
        action = request.path_params["action"]
        source = request.query_params.get("source", "api")[:20]
        if action not in ACTIONS:
            return JSONResponse(refuse(controls, 404, f"unknown action {action!r}", source).body, status_code=404)
        if not access.allows(_token(request)):
            out = refuse(controls, 401, f"{action}: a control action needs the server's token", source)
            return JSONResponse(out.body, status_code=out.status)
        raw = await request.body()
        body: Any = {}
        if len(raw) > MAX_MESSAGE_BYTES:
            out = refuse(controls, 413, f"{action}: body over {MAX_MESSAGE_BYTES} bytes", source)
            return JSONResponse(out.body, status_code=out.status)
        if raw.strip():
            try:
                body = json.loads(raw)
            except (ValueError, UnicodeDecodeError) as exc:
                out = refuse(controls, 400, f"{action}: the body is not JSON ({exc})", source)
                return JSONResponse(out.body, status_code=out.status)
        if not isinstance(body, dict):
            out = refuse(controls, 400, f"{action}: the body must be a JSON object", source)
            return JSONResponse(out.body, status_code=out.status)
        out = apply(runner, controls, action, body, source)
        return JSONResponse(out.body, status_code=out.status)

    async def websocket(ws: WebSocket) -> None:
        await ws.accept()
        peer = f"{ws.client.host}:{ws.client.port}" if ws.client is not None else "?"
        LOG.info("websocket %s connected", peer)

        async def push() -> None:
            period = 1.0 / cfg.page_hz
            loop = asyncio.get_running_loop()
            due = loop.time()
            while True:
                await ws.send_text(json.dumps({"type": "state", **snapshot(runner, controls)}))
                now = loop.time()
                due = due + period if now - due < period else now + period  # on schedule, restarted when behind
                await asyncio.sleep(max(0.0, due - now))

        sender = asyncio.create_task(push())
        try:
            while True:
                text = await ws.receive_text()
                await ws.send_text(json.dumps(_ws_message(runner, controls, access, text)))
        except WebSocketDisconnect as exc:
            controls.record("disconnect", "websocket", peer=peer, code=exc.code)
        except (RuntimeError, KeyError) as exc:  # binary frames, a client gone mid-send
            controls.record("disconnect", "websocket", peer=peer, reason=str(exc))
        finally:
            sender.cancel()
            with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
                await sender

    routes = [
        Route("/", home),
        Route("/operator", page),
        Route("/screen", page),
        Route("/api/state", state),
        Route("/api/events", events),
        Route("/api/map", map_info),
        Route("/api/map.png", map_image),
        Route("/api/scoremap.png", score_image),
        Route("/api/{action}", control, methods=["POST"]),
        WebSocketRoute("/ws", websocket),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes)


def _ws_message(runner: ServedLoop, controls: Controls, access: Access, text: str) -> dict[str, Any]:
    """The reply to one websocket message (a malformed one is refused with its reason)."""
    if len(text) > MAX_MESSAGE_BYTES:
        return {"type": "error", "error": refuse(controls, 413, "message too long", "websocket").body["error"]}
    try:
        message = json.loads(text)
    except ValueError as exc:
        return {"type": "error", "error": refuse(controls, 400, f"not JSON: {exc}", "websocket").body["error"]}
    if not isinstance(message, dict) or not isinstance(message.get("action"), str):
        reason = "a message is a JSON object with an 'action' string"
        return {"type": "error", "error": refuse(controls, 400, reason, "websocket").body["error"]}
    action = message["action"]
    token = message.get("token")
    if not access.allows(token if isinstance(token, str) else None):
        out = refuse(controls, 401, f"{action}: a control action needs the server's token", "websocket")
    else:
        source = message.get("source") if message.get("source") in ("operator", "screen") else "websocket"
        body = {k: v for k, v in message.items() if k not in ("action", "token", "source")}
        out = apply(runner, controls, action, body, str(source))
    return {"type": "reply", "action": action, "status": out.status, **out.body}
