"""A scripted Foxglove WebSocket client: subscribes to every advertised channel and counts what arrives.

The protocol (``foxglove.sdk.v1`` / ``foxglove.websocket.v1``): the server sends JSON text
messages (``serverInfo``, ``advertise`` with ``channels: [{id, topic, encoding, schemaName,
...}]``); the client sends ``{"op": "subscribe", "subscriptions": [{id, channelId}]}``; each
message then arrives as a binary frame: opcode ``0x01``, the subscription id (uint32 LE), the
log time (uint64 LE, ns) and the payload. Used by ``attendant bench serve`` and the tests.
"""

from __future__ import annotations

import contextlib
import json
import struct
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
"""The subprotocols offered, newest first."""

MESSAGE_DATA = 0x01
"""The opcode of a binary message-data frame."""


@dataclass
class ChannelLog:
    """What arrived on one channel: ``topic``, ``schema`` name, ``encoding``, the receive times (s, monotonic) and the last payload."""

    topic: str
    schema: str
    encoding: str
    received_s: list[float] = field(default_factory=list)
    last_payload: bytes = b""

    def rate_hz(self) -> float:
        """Messages per second between the first and the last (0 with fewer than two)."""
        if len(self.received_s) < 2:
            return 0.0
        return (len(self.received_s) - 1) / (self.received_s[-1] - self.received_s[0])

    def last_json(self) -> Any:
        """The last payload decoded as JSON (for ``json`` channels)."""
        return json.loads(self.last_payload)


class FoxgloveClient:
    """Connects to ``ws://host:port``, subscribes to every channel, records in a background thread."""

    def __init__(self, host: str, port: int) -> None:
        self._stack = contextlib.ExitStack()
        self._ws = self._stack.enter_context(
            connect(f"ws://{host}:{port}", subprotocols=list(SUBPROTOCOLS), open_timeout=10)  # type: ignore[arg-type]
        )
        self.subprotocol = self._ws.subprotocol
        self.channels: dict[int, ChannelLog] = {}
        self._subscriptions: dict[int, int] = {}  # subscription id -> channel id
        self._lock = threading.Lock()
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._run, name="foxglove-client", daemon=True)
        self._thread.start()

    def _subscribe(self, channels: list[dict[str, Any]]) -> None:
        subs = []
        with self._lock:
            for ch in channels:
                cid = int(ch["id"])
                self.channels[cid] = ChannelLog(str(ch["topic"]), str(ch.get("schemaName", "")), str(ch["encoding"]))
                sid = len(self._subscriptions) + 1
                self._subscriptions[sid] = cid
                subs.append({"id": sid, "channelId": cid})
        if subs:
            self._ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def _run(self) -> None:
        while not self._quit.is_set():
            try:
                data = self._ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except ConnectionClosed:
                return
            if isinstance(data, str):
                msg = json.loads(data)
                if msg.get("op") == "advertise":
                    self._subscribe(list(msg.get("channels", [])))
                continue
            if len(data) >= 13 and data[0] == MESSAGE_DATA:
                sid = struct.unpack_from("<I", data, 1)[0]
                with self._lock:
                    cid = self._subscriptions.get(sid)
                    if cid is not None:
                        log = self.channels[cid]
                        log.received_s.append(time.monotonic())
                        log.last_payload = bytes(data[13:])

    def by_topic(self) -> dict[str, ChannelLog]:
        """The channels so far, by topic."""
        with self._lock:
            return {c.topic: c for c in self.channels.values()}

    def reset(self) -> None:
        """Forget what arrived (the subscriptions stay)."""
        with self._lock:
            for c in self.channels.values():
                c.received_s.clear()

    def close(self) -> None:
        """Disconnect."""
        self._quit.set()
        self._thread.join(2.0)
        self._stack.close()
