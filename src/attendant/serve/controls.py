"""The requests of the pages and the API to the closed loop, thread-safe, each logged and recorded.

The web server's threads call the request methods; the loop's thread reads
:meth:`Controls.view` once per cycle and reports back with :meth:`Controls.stop_obeyed`
and :meth:`Controls.record`. Every change is one log line (logger ``attendant.serve``) and
one :class:`Event` in the record (the last :data:`EVENT_MEMORY` are kept in memory; with a
``sink``, every one is also handed to it, e.g. a JSON-lines file).
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

LOG = logging.getLogger("attendant.serve")

EVENT_MEMORY = 200
"""How many of the latest events :meth:`Controls.events` returns."""


@dataclass(frozen=True)
class Event:
    """One recorded change.

    Attributes:
        wall_s: when it happened (s since the epoch, ``time.time()``).
        kind: what happened (``stop``, ``stop_obeyed``, ``resume``, ``pause``, ``start``,
            ``target``, ``call_staff``, ``cancel_call``, ``go_away``, ``come_back``,
            ``refused``, ``finished``, ``restart``, ``disconnect``).
        source: who asked (``operator``, ``screen``, ``api``, ``websocket``, ``loop``).
        detail: the rest, JSON-ready.
    """

    wall_s: float
    kind: str
    source: str
    detail: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The event as a JSON-ready dict."""
        return {"wall_s": self.wall_s, "kind": self.kind, "source": self.source, **self.detail}


@dataclass(frozen=True)
class ControlView:
    """What the loop must obey in one cycle (a consistent copy of :class:`Controls`).

    Attributes:
        software_stop: the command is forced to zero.
        stop_requested_wall_s: when the pending stop was asked for (s, epoch); None once obeyed.
        paused: the simulation does not advance.
        restart: a finished trial is to start again.
        target_request: a track id the operator chose, to lock from the next cycle (None: none).
        go_away: the seated person asked the robot to move to a respectful distance.
        staff_called: the seated person asked for staff (shown to the operator).
    """

    software_stop: bool
    stop_requested_wall_s: float | None
    paused: bool
    restart: bool
    target_request: int | None
    go_away: bool
    staff_called: bool


class Controls:
    """The requests, guarded by one lock (see the module docstring).

    Args:
        clock: the wall clock (s), ``time.time`` by default.
        sink: called with every event as it is recorded (None: memory only).
    """

    def __init__(self, clock: Callable[[], float] = time.time, sink: Callable[[Event], None] | None = None) -> None:
        self._clock = clock
        self._sink = sink
        self._lock = threading.Lock()
        self._events: deque[Event] = deque(maxlen=EVENT_MEMORY)
        self._stop = False
        self._stop_asked: float | None = None
        self._paused = False
        self._restart = False
        self._target: int | None = None
        self._go_away = False
        self._staff = False
        self._wake = threading.Event()

    def wake(self) -> None:
        """End a :meth:`sleep` now."""
        self._wake.set()

    def sleep(self, timeout_s: float) -> None:
        """Wait ``timeout_s`` (s), or less when :meth:`stop` or :meth:`wake` is called meanwhile."""
        if self._wake.wait(timeout_s):
            self._wake.clear()

    def record(self, kind: str, source: str, **detail: Any) -> Event:
        """Record one event (and log it); returns it."""
        event = Event(self._clock(), kind, source, dict(detail))
        with self._lock:
            self._events.append(event)
        LOG.info("%s from %s at %.6f %s", kind, source, event.wall_s, detail if detail else "")
        if self._sink is not None:
            try:
                self._sink(event)
            except Exception as exc:  # a full disk or a view must not stop the loop
                LOG.warning("event not written: %s", exc)
        return event

    def stop(self, source: str) -> Event:
        """Software stop: from the next cycle the command is zero until :meth:`resume`."""
        event = self.record("stop", source)
        with self._lock:
            if not self._stop:
                self._stop_asked = event.wall_s
            self._stop = True
        self._wake.set()
        return event

    def resume(self, source: str) -> Event:
        """Lift the software stop (and a pause)."""
        with self._lock:
            self._stop, self._stop_asked, self._paused = False, None, False
        return self.record("resume", source)

    def pause(self, source: str) -> Event:
        """Freeze the simulation (the robot is commanded zero when it runs again only if stopped)."""
        with self._lock:
            self._paused = True
        return self.record("pause", source)

    def start(self, source: str, finished: bool) -> Event:
        """Run: lift a pause; a ``finished`` trial starts again."""
        with self._lock:
            self._paused = False
            self._restart = self._restart or finished
        return self.record("start", source, restart=finished)

    def request_target(self, track_id: int, source: str) -> Event:
        """Lock ``track_id`` as the target from the next cycle."""
        with self._lock:
            self._target = track_id
        return self.record("target", source, id=track_id)

    def screen(self, request: str, source: str) -> Event:
        """The robot screen's requests: ``call_staff``, ``cancel_call``, ``go_away``, ``come_back``."""
        with self._lock:
            if request in ("call_staff", "cancel_call"):
                self._staff = request == "call_staff"
            elif request in ("go_away", "come_back"):
                self._go_away = request == "go_away"
            else:
                raise ValueError(f"unknown screen request {request!r}")
        return self.record(request, source)

    def view(self) -> ControlView:
        """A consistent copy of what the loop must obey now."""
        with self._lock:
            return ControlView(
                self._stop, self._stop_asked, self._paused, self._restart, self._target, self._go_away, self._staff
            )

    def consumed(self, target: bool = False, restart: bool = False) -> None:
        """The loop acted on the target request / the restart: clear them."""
        with self._lock:
            if target:
                self._target = None
            if restart:
                self._restart = False

    def end_go_away(self, reason: str) -> None:
        """The loop ended a "go away" (the person stood up): recorded as ``come_back`` from the loop."""
        with self._lock:
            was = self._go_away
            self._go_away = False
        if was:
            self.record("come_back", "loop", reason=reason)

    def stop_obeyed(self, stamp_s: float) -> Event | None:
        """The loop commanded zero for the pending stop at simulated time ``stamp_s`` (s): recorded once."""
        with self._lock:
            asked = self._stop_asked
            self._stop_asked = None
        if asked is None:
            return None
        now = self._clock()
        return self.record("stop_obeyed", "loop", stamp_s=stamp_s, after_ms=(now - asked) * 1000.0)

    def events(self) -> list[dict[str, Any]]:
        """The latest events, oldest first, JSON-ready."""
        with self._lock:
            return [e.to_json() for e in self._events]
