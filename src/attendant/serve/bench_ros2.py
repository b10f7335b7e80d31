"""``attendant bench serve --ros2``: the software stop beside the ROS 2 node, timed over DDS.

The simulator node (``attendant ros2 sim SCENARIO``, real time, a subprocess) and the served
attendant node (:class:`~attendant.serve.ros2_loop.NodeLoop`, the web server on a free port in
this process) share a DDS domain on the loopback; a third node, :class:`BaseEars`, plays the
robot's base: it hears ``cmd_vel`` and the simulator's ``ground_truth/robot``. Whenever the
last command the base heard drives the robot (faster than :data:`DRIVING_MPS`), the bench
sends ``POST /api/stop`` over HTTP, holds the stop :data:`HOLD_S`, resumes, and waits for the
robot to be driven again; up to ``stops`` times or until the simulated trial ends.

Per stop, in wall ms: ``log_ms`` from the server's ``stop`` record (the request handler) to
the loop's ``stop_obeyed`` record (the node has handed zero to DDS; for a stop that came during
an attendant cycle, the zero that cycle's answer is about to be), read from the log
(logger ``attendant.serve``); ``wire_ms`` from the same ``stop`` record to the first zero
``cmd_vel`` the base node received; ``http_ms`` from the client sending the request to that
zero. ``load_average`` is ``os.getloadavg()`` before and after.
"""

from __future__ import annotations

import logging
import math
import os
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Callable
from typing import Any

import numpy as np

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node import AttendantNodeConfig
from attendant.io.ros2.node import Node, NodeConfig
from attendant.serve.bench import StopLogTimes
from attendant.serve.controls import Controls
from attendant.serve.ros2_loop import NodeLoop
from attendant.serve.service import Service, ServiceConfig
from attendant.types import Twist2D
from attendant.world.scenario import Scenario

DRIVING_MPS = 0.1
"""A stop is timed only when the last command heard drives the robot faster than this (m/s)."""

HOLD_S = 0.3
"""How long each stop is held before resuming (wall s)."""


class BaseEars:
    """A node that hears what the robot's base gets: every ``cmd_vel`` and the true robot pose, spun in a thread.

    Times are the wall clock at reception (s since the epoch).
    """

    def __init__(self, domain_id: int, cmd_topic: str = "cmd_vel", truth_topic: str = "ground_truth/robot") -> None:
        self.node = Node(NodeConfig("base_ears", domain_id))
        self._lock = threading.Lock()
        self._cmds: list[tuple[float, Twist2D]] = []
        self._poses: list[tuple[float, float, float]] = []
        self.node.subscribe(cmd_topic, msgs.Twist, self._on_cmd)
        self.node.subscribe(truth_topic, msgs.PoseStamped, self._on_pose)
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._spin, name="base-ears", daemon=True)
        self._thread.start()

    def _on_cmd(self, msg: msgs.Twist) -> None:
        cmd = cv.twist_from_ros(msg)
        with self._lock:
            self._cmds.append((time.time(), cmd))

    def _on_pose(self, msg: msgs.PoseStamped) -> None:
        pose = cv.pose_stamped_from_ros(msg)
        with self._lock:
            self._poses.append((time.time(), pose.x_m, pose.y_m))

    def _spin(self) -> None:
        while not self._quit.is_set():
            self.node.spin_once(0.005)

    def cmds_since(self, wall_s: float) -> list[tuple[float, Twist2D]]:
        """The commands heard at or after ``wall_s`` (s, epoch), oldest first."""
        with self._lock:
            return [c for c in self._cmds if c[0] >= wall_s]

    def last_cmd(self) -> Twist2D | None:
        """The newest command heard (None: none yet)."""
        with self._lock:
            return self._cmds[-1][1] if self._cmds else None

    def moved_since(self, wall_s: float) -> float:
        """How far the true robot went since ``wall_s`` (m, first to last pose heard; 0 with fewer than two)."""
        with self._lock:
            pts = [p for p in self._poses if p[0] >= wall_s]
        return math.hypot(pts[-1][1] - pts[0][1], pts[-1][2] - pts[0][2]) if len(pts) >= 2 else 0.0

    def close(self) -> None:
        """Stop hearing and leave the graph."""
        self._quit.set()
        self._thread.join(2.0)
        self.node.close()


def _driving(cmd: Twist2D | None) -> bool:
    return cmd is not None and math.hypot(cmd.vx_mps, cmd.vy_mps) > DRIVING_MPS


def _post(url: str) -> None:
    request = urllib.request.Request(url, data=b"", method="POST")
    with urllib.request.urlopen(request, timeout=5) as reply:
        reply.read()


def _summary(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "max": None}
    return {"median": round(float(np.median(values)), 2), "max": round(max(values), 2)}


def run_ros2_bench(
    scenario: Scenario,
    stops: int,
    domain_id: int,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Time ``stops`` software stops beside the node over DDS (see the module docstring)."""
    say = progress or (lambda _m: None)
    load_before = os.getloadavg()
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", str(scenario.source), "--domain-id", str(domain_id)]
    cmd += ["--no-map-tf", "--wait-for-subscribers", "30", "--wait-for-attendant", "120", "--json"]
    sim = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ears = BaseEars(domain_id)
    node_config = AttendantNodeConfig(initial_pose=scenario.robot_start)

    def loop(controls: Controls) -> NodeLoop:
        return NodeLoop(NodeConfig("attendant", domain_id), controls, True, scenario, node_config)

    service = Service(None, ServiceConfig(port=0, foxglove_port=None), loop)
    log = StopLogTimes()
    logger = logging.getLogger("attendant.serve")
    logger.addHandler(log)
    old_level = logger.level
    logger.setLevel(logging.INFO)
    timed: list[dict[str, float]] = []
    try:
        url = service.start_background(timeout_s=120.0)
        say(f"served on {url}, the node on DDS domain {domain_id}")
        deadline = time.monotonic() + 60.0 + 30.0 * stops
        while len(timed) < stops and sim.poll() is None and time.monotonic() < deadline:
            if not _driving(ears.last_cmd()):
                time.sleep(0.01)
                continue
            sent = time.time()
            _post(f"{url}/api/stop")
            time.sleep(HOLD_S)
            zeros = [t for t, c in ears.cmds_since(sent) if c == Twist2D()]
            asked = [t for t in log.stops if t >= sent - 0.001]
            obeyed = [t for t in log.obeyed if asked and t >= asked[0]]
            if zeros and asked and obeyed:
                timed.append(
                    {
                        "log_ms": (obeyed[0] - asked[0]) * 1e3,
                        "wire_ms": (zeros[0] - asked[0]) * 1e3,
                        "http_ms": (zeros[0] - sent) * 1e3,
                    }
                )
                say(f"stop {len(timed)}: zero on cmd_vel {timed[-1]['wire_ms']:.1f} ms after the request")
            _post(f"{url}/api/resume")
            time.sleep(1.0)  # let the robot be driven again before the next stop
        frames = service.runner.latest()
        rtf = frames.rtf if frames is not None else math.nan
    finally:
        logger.removeHandler(log)
        logger.setLevel(old_level)
        service.close()
        ears.close()
        if sim.poll() is None:
            sim.terminate()
        try:
            sim.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            sim.kill()
    return {
        "scenario": scenario.name,
        "domain_id": domain_id,
        "stops_timed": len(timed),
        "stops_asked": stops,
        "stop_log_ms": _summary([t["log_ms"] for t in timed]),
        "stop_on_wire_ms": _summary([t["wire_ms"] for t in timed]),
        "stop_http_to_wire_ms": _summary([t["http_ms"] for t in timed]),
        "stops": [{k: round(v, 2) for k, v in t.items()} for t in timed],
        "sensor_time_over_wall": None if math.isnan(rtf) else round(rtf, 3),
        "load_average": {"before": list(load_before), "after": list(os.getloadavg())},
        "cpus": os.cpu_count(),
    }
