"""Fault injection over DDS: a relay between the simulator node and the attendant node corrupts inputs.

The simulator runs as its own process and publishes its scans and odometry under ``raw/``;
a relay node of this test forwards them to the attendant node, and during each fault
window of a schedule corrupts or withholds them. The attendant node drives the robot at
0.4 m/s whenever it can; a listener stands for the robot's base and records every
``cmd_vel`` with its arrival time. Each fault must stop the robot within 150 ms of wall time
(zero velocity, repeated at the control rate while the fault lasts), say why in one log
line, and the robot must drive again after the fault.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS, AttendantNode
from attendant.io.ros2.node import Node, NodeConfig
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.stack import StackOutput
from attendant.types import Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"
DRIVE = Twist2D(0.4, 0.0, 0.3)
WARMUP_S = 1.5
FAULT_S = 0.6
HEALTHY_S = 0.6


class _Drive:
    """Drives in a circle whenever it is given a frame."""

    def step(self, scans: Any, odometry: Any, stamp_s: float) -> StackOutput:
        return StackOutput(DRIVE)


def _shift(stamp: Any, seconds: float) -> None:
    total = stamp.sec + stamp.nanosec * 1e-9 + seconds
    stamp.sec = math.floor(total)
    stamp.nanosec = round((total - math.floor(total)) * 1e9) % 1_000_000_000


def _ranges(value: float, n: int | None = None) -> Callable[[Any], Any]:
    def corrupt(msg: Any) -> Any:
        msg.ranges = [value] * (len(msg.ranges) if n is None else n)
        return msg

    return corrupt


def _ten_beams(msg: Any) -> Any:
    msg.ranges = list(msg.ranges[:10])
    return msg


def _empty(msg: Any) -> Any:
    msg.ranges = []
    return msg


def _ahead(seconds: float) -> Callable[[Any], Any]:
    def corrupt(msg: Any) -> Any:
        _shift(msg.header.stamp, seconds)
        return msg

    return corrupt


def _nan_pose(msg: Any) -> Any:
    msg.pose.pose.position.x = math.nan
    return msg


DROP = None
"""A corruption that withholds the message."""


@dataclasses.dataclass(frozen=True)
class Fault:
    """One window of the schedule: what the relay does to scans and to odometry, and the log line expected."""

    name: str
    scans: Callable[[Any], Any] | bool | None  # True: forward unchanged
    odom: Callable[[Any], Any] | bool | None
    log: str
    frozen_odom: bool = False


FAULTS = [
    # withheld odometry is seen on the stamps (its age) or on the wall clock, whichever is first
    Fault("odometry stops", True, DROP, "odometry"),
    Fault("odometry freezes", True, True, "odometry is", frozen_odom=True),
    Fault("odometry is NaN", True, _nan_pose, "odometry rejected: Pose field 'position.x' is not finite"),
    Fault("odometry 1000 s ahead", True, _ahead(1000.0), "s ahead of the scans"),
    Fault("scans jump ahead of odometry", _ahead(5.0), True, "ms old"),
    Fault("scans all NaN", _ranges(math.nan), True, "is blind: 0% valid beams"),
    Fault("scans all inf", _ranges(math.inf), True, "is blind: 0% valid beams"),
    Fault("scans empty", _empty, True, "is empty"),
    Fault("scans of 10 beams", _ten_beams, True, "has 10 beams, its angle range gives 1081"),
    Fault("scans stop", DROP, True, "stopping the robot: no scans for 100 ms"),
    Fault("scans 5 s behind odometry", _ahead(-5.0), True, "time went back"),
]


@dataclasses.dataclass
class _Window:
    fault: Fault
    start_s: float  # wall time of the first faulty (or first withheld) message
    end_s: float
    last_good_s: float = -math.inf  # wall time the last good input was forwarded before the fault


@dataclasses.dataclass
class _Run:
    windows: list[_Window]
    cmds: list[tuple[float, Twist2D]]
    log: list[tuple[float, str]]
    sim_returncode: int
    sim_err: str


class _Relay:
    """Forwards ``raw/<topic>`` to ``<topic>``, corrupting what the current fault window says."""

    def __init__(self, node: Node, schedule: list[_Window]) -> None:
        self.node = node
        self.schedule = schedule
        self._last_odom: Any = None
        self.pubs = {t: node.publisher(t, msgs.LaserScan, QosProfile.SENSOR_DATA) for t in DEFAULT_SCAN_TOPICS}
        self.odom_pub = node.publisher("odom", msgs.Odometry, QosProfile.SENSOR_DATA)
        for topic in DEFAULT_SCAN_TOPICS:
            node.subscribe(f"raw/{topic}", msgs.LaserScan, self._scan(topic), QosProfile.SENSOR_DATA)
        node.subscribe("raw/odom", msgs.Odometry, self._odom, QosProfile.SENSOR_DATA)

    def _window(self, now: float) -> _Window | None:
        return next((w for w in self.schedule if w.start_s <= now < w.end_s), None)

    def _forward(self, pub: Any, msg: Any, action: Any, now: float, window: _Window | None) -> None:
        if window is None or action is True:
            pub.publish(msg)
            for w in self.schedule:
                if now < w.start_s:
                    w.last_good_s = now
                    break
            return
        if action is DROP:
            return
        pub.publish(action(msg))

    def _scan(self, topic: str) -> Callable[[Any], None]:
        def on_scan(msg: Any) -> None:
            now = time.monotonic()
            window = self._window(now)
            self._forward(self.pubs[topic], msg, window.fault.scans if window else True, now, window)

        return on_scan

    def _odom(self, msg: Any) -> None:
        now = time.monotonic()
        window = self._window(now)
        if window is not None and window.fault.frozen_odom:
            if self._last_odom is not None:
                self.odom_pub.publish(self._last_odom)  # the same sample again: its stamp stands still
            return
        self._last_odom = msg
        self._forward(self.odom_pub, msg, window.fault.odom if window else True, now, window)


class _Lines(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.lines: list[tuple[float, str]] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append((time.monotonic(), record.getMessage()))


@pytest.fixture(scope="module")
def run() -> _Run:
    domain = free_domain()
    os.environ["CYCLONEDDS_URI"] = CONFIG.as_uri()
    duration = WARMUP_S + len(FAULTS) * (FAULT_S + HEALTHY_S) + 4.0
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", "scenario1", "--duration", str(duration)]
    cmd += ["--domain-id", str(domain), "--wait-for-subscribers", "20", "--json"]
    for topic in (*DEFAULT_SCAN_TOPICS, "odom"):
        cmd += ["--remap", f"{topic}:=raw/{topic}"]
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    sim = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    scenario = load_scenario(resolve_scenario("scenario1"))
    node = AttendantNode(NodeConfig("attendant", domain), lambda g, s, c: _Drive(), scenario.seats)
    relay_node = Node(NodeConfig("relay", domain))
    base = Node(NodeConfig("base", domain))
    cmds: list[tuple[float, Twist2D]] = []
    base.subscribe("cmd_vel", msgs.Twist, lambda m: cmds.append((time.monotonic(), cv.twist_from_ros(m))))
    windows: list[_Window] = []
    relay = _Relay(relay_node, windows)
    handler = _Lines()
    for name in ("attendant.ros2.attendant", "attendant.health"):
        logging.getLogger(name).addHandler(handler)
        logging.getLogger(name).setLevel(logging.INFO)
    try:
        deadline = time.monotonic() + 60
        started = False
        while sim.poll() is None and time.monotonic() < deadline:
            node.spin(0.005)
            relay_node.spin_once(0.0)
            base.spin_once(0.0)
            if not started and node.summary.frames > 0:
                # the loop runs: lay out the schedule from now on
                t = time.monotonic() + WARMUP_S
                for fault in FAULTS:
                    windows.append(_Window(fault, t, t + FAULT_S))
                    t += FAULT_S + HEALTHY_S
                relay.schedule = windows
                started = True
        out, err = sim.communicate(timeout=10)
    finally:
        if sim.poll() is None:
            sim.kill()
        for name in ("attendant.ros2.attendant", "attendant.health"):
            logging.getLogger(name).removeHandler(handler)
        node.close()
        relay_node.close()
        base.close()
    assert json.loads(out)["steps"] > 0
    return _Run(windows, cmds, handler.lines, sim.returncode, err)


def test_the_schedule_ran_to_its_end(run: _Run) -> None:
    assert run.sim_returncode == 0, run.sim_err
    assert len(run.windows) == len(FAULTS)
    assert run.cmds[-1][0] > run.windows[-1].end_s + HEALTHY_S / 2


@pytest.mark.parametrize("index", range(len(FAULTS)), ids=[f.name for f in FAULTS])
def test_each_fault_stops_the_robot_within_150_ms_for_as_long_as_it_lasts(run: _Run, index: int) -> None:
    w = run.windows[index]
    before = [c for t, c in run.cmds if w.start_s - 0.3 <= t < w.start_s]
    assert before and before[-1] == DRIVE, "the robot was driving when the fault began"
    # the reaction: measured from the last good input (a withheld input) or the first faulty one
    onset = w.start_s if math.isfinite(w.last_good_s) is False else min(w.start_s, w.last_good_s)
    during = [(t, c) for t, c in run.cmds if w.start_s <= t < w.end_s]
    stops = [t for t, c in during if c == Twist2D()]
    assert stops, f"no zero command during '{w.fault.name}'"
    assert stops[0] - onset < 0.15, f"'{w.fault.name}': first stop {1000 * (stops[0] - onset):.0f} ms after onset"
    # nothing but zero from the first stop to the end of the fault, at the control rate
    held = [c for t, c in during if t >= stops[0]]
    assert all(c == Twist2D() for c in held), f"'{w.fault.name}': a moving command during the fault"
    assert len(held) >= 0.5 * (w.end_s - stops[0]) / 0.025, f"'{w.fault.name}': {len(held)} zero commands only"
    # one log line saying why, when it began
    lines = [m for t, m in run.log if w.start_s - 0.2 <= t < w.end_s and m.startswith("stopping the robot")]
    assert len(lines) == 1 and w.fault.log in lines[0], (w.fault.name, lines)


@pytest.mark.parametrize("index", range(len(FAULTS)), ids=[f.name for f in FAULTS])
def test_the_robot_drives_again_after_each_fault(run: _Run, index: int) -> None:
    w = run.windows[index]
    after = [c for t, c in run.cmds if w.end_s + 0.3 <= t < w.end_s + HEALTHY_S]
    assert after and after[-1] == DRIVE, f"'{w.fault.name}': the robot did not drive again"
