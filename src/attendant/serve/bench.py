"""``attendant bench serve``: the served loop against its targets, as JSON.

Three windows of ``seconds`` wall time each, on one scenario, trials repeating:

1. **bare**: the simulator and the attendant alone in this process (no server), for the
   machine's real-time factor now (the machine may be shared: the served figure is read
   against this one);
2. **flat out** (``speed`` 0): the whole service (web server, websocket pushing at 20 Hz,
   Foxglove view) with one websocket client and one Foxglove client subscribed to every
   channel: the page update rate the client received (target >= 10 Hz), the loop's real-time
   factor (target >= 10), each channel's rate against its nominal one, and ``stops``
   software stops;
3. **real time** (``speed`` 1): the same clients; page rate, channel rates and ``stops``
   software stops.

Stop latency is read from the server's log (logger ``attendant.serve``): from the ``stop``
record the request handler wrote to the ``stop_obeyed`` record the loop wrote when it
commanded zero (target <= 50 ms). ``load_average`` is ``os.getloadavg()`` before and after.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import threading
import time
import urllib.request
from collections.abc import Callable
from typing import Any

import numpy as np
from websockets.sync.client import connect

from attendant.experiments.trial import sim_config_for
from attendant.serve.foxglove_client import FoxgloveClient
from attendant.serve.foxglove_live import RATES_HZ
from attendant.serve.service import Service, ServiceConfig
from attendant.sim.env import SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
from attendant.world.scenario import Scenario

TARGETS = {"page_hz_min": 10.0, "rtf_min": 10.0, "stop_ms_max": 50.0}
"""The targets the result is checked against."""


class StopLogTimes(logging.Handler):
    """Keeps the creation time (s, epoch) of every ``stop`` and ``stop_obeyed`` record."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.stops: list[float] = []
        self.obeyed: list[float] = []

    def emit(self, record: logging.LogRecord) -> None:
        kind = record.args[0] if isinstance(record.args, tuple) and record.args else None
        if kind == "stop":
            self.stops.append(record.created)
        elif kind == "stop_obeyed":
            self.obeyed.append(record.created)

    def latencies_ms(self) -> list[float]:
        """Each stop to the first obeyed record after it (ms)."""
        out = []
        for t in self.stops:
            later = [o for o in self.obeyed if o >= t]
            if later:
                out.append((later[0] - t) * 1000.0)
        return out


class _PageClient:
    """A websocket client of ``/ws`` counting the state messages (and their simulated stamps)."""

    def __init__(self, url: str) -> None:
        self._stack = contextlib.ExitStack()
        self._ws = self._stack.enter_context(connect(url.replace("http://", "ws://") + "/ws", open_timeout=10))
        self.received: list[tuple[float, float | None]] = []  # (monotonic s, stamp_s)
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._quit.is_set():
            try:
                text = self._ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return
            msg = json.loads(text)
            if msg.get("type") == "state":
                self.received.append((time.monotonic(), msg.get("stamp_s")))

    def close(self) -> None:
        self._quit.set()
        self._thread.join(2.0)
        self._stack.close()


def _post(url: str) -> None:
    """POST an empty body (an HTTP error raises)."""
    request = urllib.request.Request(url, data=b"", method="POST")
    with urllib.request.urlopen(request, timeout=5.0) as response:
        response.read()


def bare_rtf(scenario: Scenario, seconds: float, seed: int) -> float:
    """The simulator and the attendant alone for ``seconds`` of wall time: simulated s per wall s."""
    cfg = AttendantConfig()
    sim = 0.0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env = SimEnv(scenario, sim_config_for(cfg))
        obs = env.reset(seed)
        attendant = build_attendant(scenario.grid, scenario.seats, cfg, initial_pose=scenario.robot_start, seed=seed)
        for _ in range(round(scenario.duration_s / env.dt_s)):
            obs, _truth = env.step(attendant.cycle(obs.scans, obs.odometry, obs.stamp_s).cmd)
            sim += env.dt_s
            if time.perf_counter() - t0 >= seconds:
                break
    return sim / (time.perf_counter() - t0)


def _window(service: Service, url: str, seconds: float, stops: int) -> dict[str, Any]:
    """One timed window with both clients connected, then ``stops`` software stops."""
    assert service.foxglove_port is not None
    fox = FoxgloveClient("127.0.0.1", service.foxglove_port)
    page = _PageClient(url)
    time.sleep(1.0)  # both connected and subscribed
    fox.reset()
    page.received.clear()
    first = service.runner.latest()
    t0 = time.monotonic()
    time.sleep(seconds)
    t1 = time.monotonic()
    last = service.runner.latest()
    got = list(page.received)
    channels = fox.by_topic()
    handler = StopLogTimes()
    logger = logging.getLogger("attendant.serve")
    logger.addHandler(handler)
    previous = logger.level
    logger.setLevel(logging.INFO)
    try:
        for _ in range(stops):
            _post(url + "/api/stop")
            time.sleep(0.25)
            _post(url + "/api/resume")
            time.sleep(0.25)
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous)
    page.close()
    fox.close()
    sim_s = 0.0
    if first is not None and last is not None:
        sim_s = last.stamp_s - first.stamp_s
        if last.trial != first.trial:  # trials restarted in the window: count by the page's stamps
            stamps = [s for _, s in got if s is not None]
            sim_s = float(np.sum(np.clip(np.diff(stamps), 0.0, None))) if len(stamps) > 1 else 0.0
    latencies = handler.latencies_ms()
    rates = {}
    for topic, log in sorted(channels.items()):
        nominal = RATES_HZ["/scan"] if topic.startswith("/scan/") else RATES_HZ.get(topic, float("nan"))
        rates[topic] = {"received": len(log.received_s), "hz": round(log.rate_hz(), 2), "nominal_hz": nominal}
    return {
        "page_messages": len(got),
        "page_hz": len(got) / (t1 - t0),
        "rtf": sim_s / (t1 - t0),
        "stop_ms": latencies,
        "stop_ms_max": max(latencies) if latencies else None,
        "stop_ms_median": float(np.median(latencies)) if latencies else None,
        "stops_obeyed": len(latencies),
        "stops_asked": stops,
        "foxglove": rates,
    }


def run_bench(
    scenario: Scenario, seconds: float, stops: int, seed: int, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The three windows of the module docstring, with the targets checked."""
    say = progress or (lambda _m: None)
    load_before = os.getloadavg()
    say(f"bare loop for {seconds:g} s")
    bare = bare_rtf(scenario, seconds, seed)
    out: dict[str, Any] = {"scenario": scenario.name, "seconds": seconds, "bare_rtf": bare}
    for name, speed in (("flat_out", 0.0), ("real_time", 1.0)):
        say(f"served, speed {speed:g} ({name}), {seconds:g} s + {stops} stops")
        cfg = ServiceConfig(port=0, foxglove_port=0, speed=speed, repeat=True, seed=seed)
        service = Service(scenario, cfg)
        try:
            url = service.start_background()
            out[name] = _window(service, url, seconds, stops)
        finally:
            service.close()
    flat, real = out["flat_out"], out["real_time"]
    worst_stop = max(m for m in (flat["stop_ms_max"], real["stop_ms_max"]) if m is not None)
    out["targets"] = {
        **TARGETS,
        "page_hz_met": min(flat["page_hz"], real["page_hz"]) >= TARGETS["page_hz_min"],
        "rtf_met": flat["rtf"] >= TARGETS["rtf_min"],
        "stop_met": worst_stop <= TARGETS["stop_ms_max"],
        "served_rtf_over_bare": flat["rtf"] / bare if bare > 0 else None,
    }
    out["load_average"] = {"before": list(load_before), "after": list(os.getloadavg())}
    out["cpus"] = os.cpu_count()
    return out
