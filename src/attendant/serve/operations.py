"""One control request checked and applied, the same for the REST API and the websocket.

A request is an action name and a JSON object. :func:`apply` returns an :class:`Outcome`:
an HTTP status and a JSON body (``{"ok": true, ...}`` or ``{"ok": false, "error": ...}``).
Refusals are logged (logger ``attendant.serve``) and recorded as ``refused`` events; none
of them touches the loop.

| action | body | does |
| --- | --- | --- |
| ``stop`` | | software stop: the command is zero from the next cycle |
| ``resume`` | | lifts the stop and a pause |
| ``pause`` / ``start`` | | freezes / runs the simulation (``start`` after the end: a new trial) |
| ``target`` | ``{"id": N}`` or ``{"x_m": X, "y_m": Y}`` | locks that track, or the nearest within :data:`TAP_RADIUS_M` of the tap |
| ``screen`` | ``{"request": R}`` | the robot screen: ``call_staff``, ``cancel_call``, ``go_away``, ``come_back`` |
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from attendant.serve.controls import Controls
from attendant.serve.loop import ServedLoop

TAP_RADIUS_M = 0.7
"""A tap selects the nearest tracked person within this distance of it (m); farther is empty floor."""

ACTIONS = ("stop", "resume", "pause", "start", "target", "screen")
"""The actions :func:`apply` knows."""

SCREEN_REQUESTS = ("call_staff", "cancel_call", "go_away", "come_back")
"""What the robot's screen may ask for."""


@dataclass(frozen=True)
class Outcome:
    """An HTTP status and a JSON-ready body."""

    status: int
    body: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether the request was applied."""
        return self.status < 400


def refuse(controls: Controls, status: int, reason: str, source: str) -> Outcome:
    """A refusal: logged and recorded with its reason."""
    controls.record("refused", source, status=status, reason=reason)
    return Outcome(status, {"ok": False, "error": reason})


def _number(body: dict[str, Any], key: str) -> float | None:
    value = body.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    return float(value)


def _target(runner: ServedLoop, controls: Controls, body: dict[str, Any], source: str) -> Outcome:
    frame = runner.latest()
    if frame is None:
        return refuse(controls, 409, "the loop has not produced a frame yet", source)
    tracks = {t.track_id: t for t in frame.report.tracks}
    if "id" in body:
        track_id = body["id"]
        if isinstance(track_id, bool) or not isinstance(track_id, int):
            return refuse(controls, 400, f"'id' must be an integer track id, got {track_id!r}", source)
        if track_id not in tracks:
            return refuse(controls, 404, f"no tracked person with id {track_id} (tracked: {sorted(tracks)})", source)
    else:
        x, y = _number(body, "x_m"), _number(body, "y_m")
        if x is None or y is None:
            return refuse(controls, 400, "give 'id' (a track id) or finite 'x_m' and 'y_m' (map frame, m)", source)
        near = sorted((math.hypot(t.x_m - x, t.y_m - y), i) for i, t in tracks.items() if math.isfinite(t.x_m + t.y_m))
        if not near or near[0][0] > TAP_RADIUS_M:
            return refuse(
                controls, 404, f"no tracked person within {TAP_RADIUS_M} m of ({x:.2f}, {y:.2f}): empty floor", source
            )
        track_id = near[0][1]
    controls.request_target(track_id, source)
    return Outcome(200, {"ok": True, "target_id": track_id})


def apply(runner: ServedLoop, controls: Controls, action: str, body: dict[str, Any], source: str) -> Outcome:
    """Check and apply one request (see the module docstring); never raises for bad input."""
    if action == "stop":
        controls.stop(source)
    elif action == "resume":
        controls.resume(source)
    elif action == "pause":
        controls.pause(source)
    elif action == "start":
        controls.start(source, finished=runner.phase == "finished")
    elif action == "target":
        return _target(runner, controls, body, source)
    elif action == "screen":
        request = body.get("request")
        if request not in SCREEN_REQUESTS:
            return refuse(
                controls, 400, f"'request' must be one of {', '.join(SCREEN_REQUESTS)}, got {request!r}", source
            )
        controls.screen(str(request), source)
    else:
        return refuse(controls, 404, f"unknown action {action!r}; known: {', '.join(ACTIONS)}", source)
    return Outcome(200, {"ok": True, "action": action})
