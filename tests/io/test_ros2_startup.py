"""Starting the ROS 2 pair as a user does: in any order, without --scenario; seats on the wire; the stack built
off the node's thread; why no target is locked, once a second."""

import itertools
import json
import logging
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.seats import seats_from_json, seats_to_json, seats_to_ros
from attendant.io.ros2.stack import StackOutput
from attendant.io.ros2.stack_builder import StackBuilder
from attendant.types import Twist2D
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import load_scenario, resolve_scenario

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


def test_seats_survive_the_wire_and_bad_seats_are_refused() -> None:
    seats = load_scenario(resolve_scenario("scenario2")).seats
    assert seats_from_json(seats_to_json(seats)) == seats
    msg = seats_to_ros(seats, cv.rosbags_family())
    assert msg.data == seats_to_json(seats)
    good = json.loads(seats_to_json(seats))
    item = good["seats"][0]
    bad = [
        ("not json", "not JSON"),
        (json.dumps({"seats": 3}), "a list 'seats'"),
        (json.dumps({**good, "frame_id": "odom"}), "frame 'odom'"),
        (json.dumps({"seats": [{**item, "kind": "sofa"}]}), "'chair' or 'bench'"),
        (json.dumps({"seats": [{**item, "width_m": -1.0}]}), "width_m"),
        (json.dumps({"seats": [{**item, "pose": [1.0, math.nan, 0.0]}]}), "finite"),
        (json.dumps({"seats": [item, item]}), "not unique"),
        (json.dumps({"seats": [{**item, "colour": "red"}]}), "unknown fields ['colour']"),
        (json.dumps({"seats": [item] * 101}), "more than 100"),
    ]
    for text, message in bad:
        with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("(", r"\(")):
            seats_from_json(text)


def test_the_builder_builds_the_newest_request_in_the_background_and_reports_a_failing_factory() -> None:
    release = threading.Event()
    built: list[int] = []

    def factory(grid, seats, config_path):
        release.wait(5.0)
        if grid.width == 3:
            raise ValueError("no such stack")
        built.append(grid.width)
        return _Quiet()

    builder = StackBuilder(factory, None)
    grids = [OccupancyGrid(np.zeros((2, w), dtype=np.int8), 0.1) for w in (5, 6, 7)]
    for g in grids:
        builder.request(g, ())
    assert builder.building and builder.poll() is None  # the first build waits; 6 is superseded by 7
    release.set()
    deadline = time.monotonic() + 5.0
    done = None
    while done is None and time.monotonic() < deadline:
        done = builder.poll()
        time.sleep(0.01)
    assert done is not None and done.request.grid.width == 7 and done.stack is not None
    assert built == [5, 7] and not builder.building
    builder.request(OccupancyGrid(np.zeros((2, 3), dtype=np.int8), 0.1), ())
    while (done := builder.poll()) is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert done is not None and done.stack is None and done.error == "ValueError: no such stack"


class _Quiet:
    def step(self, scans, odometry, stamp_s):
        return StackOutput(Twist2D())


SEEKING_MPS = 0.137
"""The speed of :class:`_Seeking` (m/s): no other test's stack drives at it."""


class _Seeking:
    """Drives at :data:`SEEKING_MPS`; has no target until told it has one."""

    def __init__(self) -> None:
        self.problem: str | None = "nobody in front"

    def step(self, scans, odometry, stamp_s):
        return StackOutput(Twist2D(SEEKING_MPS, 0.0, 0.0))

    def target_problem(self) -> str | None:
        return self.problem


@pytest.fixture()
def dds(monkeypatch: pytest.MonkeyPatch) -> int:
    pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")
    from dds_domain import free_domain

    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    return free_domain()


def test_a_slow_stack_build_does_not_stop_the_node_and_it_says_why_no_target_is_locked(
    dds: int, caplog: pytest.LogCaptureFixture
) -> None:
    from attendant.io.ros2 import msgs
    from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
    from attendant.io.ros2.node import Node, NodeConfig
    from attendant.io.ros2.qos import QosProfile
    from attendant.types import LaserScan, Odometry, Pose2D

    stack = _Seeking()
    seats = load_scenario(resolve_scenario("scenario1")).seats
    given: list[tuple] = []

    def slow_factory(grid, seats, config_path):
        given.append(seats)
        time.sleep(0.6)  # a loaded host building the default stack
        return stack

    config = AttendantNodeConfig(scan_topics=("scan/a",), stale_after_s=0.5)
    node = AttendantNode(NodeConfig("attendant", dds), slow_factory, config=config)  # seats from /seats
    robot = Node(NodeConfig("robot", dds))
    f = msgs.idl_family()
    answers: list[tuple[float, int, Twist2D]] = []
    robot.subscribe(
        "cmd_vel",
        msgs.Twist,
        lambda m: answers.append((time.monotonic(), int(m.sample_info.source_timestamp), cv.twist_from_ros(m))),
    )
    scan_pub = robot.publisher("scan/a", msgs.LaserScan, QosProfile.SENSOR_DATA)
    odom_pub = robot.publisher("odom", msgs.Odometry, QosProfile.SENSOR_DATA)
    robot.publisher("seats", msgs.String, QosProfile.LATCHED).publish(seats_to_ros(seats, f))
    robot.publisher("map", msgs.OccupancyGrid, QosProfile.LATCHED).publish(
        cv.occupancy_grid_to_ros(OccupancyGrid(np.zeros((20, 20), dtype=np.int8), 0.1), 0.0, f)
    )
    tf = cv.FrameTransform(0.0, "base_link", "a", Pose2D(0.2, 0.0, 0.0), 0.3)
    robot.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED).publish(cv.tf_message_to_ros([tf], f))
    try:
        with caplog.at_level(logging.INFO):
            start = time.monotonic()
            k = 0
            while time.monotonic() - start < 3.5:  # frames at 40 Hz, as the simulator sends them
                t = 0.025 * k
                odom_pub.publish(cv.odometry_to_ros(Odometry(t, Pose2D(0.0, 0.0, 0.0)), f))
                scan_pub.publish(cv.laser_scan_to_ros(LaserScan(t, "a", -1.0, 0.01, 0.1, 30.0, np.full(201, 2.0)), f))
                k += 1
                node.spin(0.025)
                robot.spin_once(0.0)
                if time.monotonic() - start > 2.5:
                    stack.problem = None
            node.spin(0.1)
            robot.spin_once(0.05)
    finally:
        node.close()
        robot.close()
    assert given and given[-1] == seats  # the seats came over the wire before the build began
    built_at = min(t for t, _, c in answers if c.vx_mps == SEEKING_MPS)  # the first command from the stack
    waiting = [(t, ns) for t, ns, c in answers if t < built_at]
    assert built_at - start >= 0.5 and len(waiting) >= 10  # the node kept answering during the 0.6 s build
    # zero while building, and none of those zeros claims to answer a frame (a held simulator waits on)
    frame_ns = {round(0.025 * i * 1e9) for i in range(k)}
    assert all(ns not in frame_ns for _, ns in waiting)
    assert sum(1 for _, ns, c in answers if c.vx_mps == SEEKING_MPS and ns in frame_ns) >= 40
    summary = node.summary.as_dict()
    assert summary["stack_builds"] == 1 and summary["stack_build_s"] >= 0.55 and summary["seats"] == 1
    target = [r for r in caplog.records if r.name == "attendant.ros2.target"]
    warned = [r.created for r in target if r.levelno == logging.WARNING]
    # once a second: "being built" (or "no map" before the map came), then the stack's own reason
    assert 2 <= len(warned) <= 4 and all(b - a >= 0.95 for a, b in itertools.pairwise(warned))
    assert any("nobody in front" in r.getMessage() for r in target)
    assert [r.getMessage() for r in target if r.levelno == logging.INFO] == ["target locked"]
    assert 0 < summary["frames_without_target"] < summary["frames"]


def _run(args: list[str], env: dict[str, str]) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "attendant.cli", *args]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_the_pair_as_a_user_writes_it_follows_even_when_the_attendant_starts_late(dds: int) -> None:
    from attendant.io.ros2 import msgs
    from attendant.io.ros2.node import Node, NodeConfig

    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri(), "ROS_DOMAIN_ID": str(dds)}
    listener = Node(NodeConfig("listener", dds))
    cmds: list[Twist2D] = []
    states: list[str] = []
    listener.subscribe("cmd_vel", msgs.Twist, lambda m: cmds.append(cv.twist_from_ros(m)))
    listener.subscribe("target/state", msgs.String, lambda m: states.append(str(m.data)))
    sim = _run(["ros2", "sim", "scenario1", "--duration", "8", "--json"], env)
    run = None
    try:
        deadline = time.monotonic() + 4.0  # the user types the second command a few seconds later
        while time.monotonic() < deadline:
            listener.spin_once(0.05)
        run = _run(["ros2", "run", "--initial-pose", "1.2", "2.0", "0", "--json"], env)
        deadline = time.monotonic() + 120
        while sim.poll() is None and time.monotonic() < deadline:
            listener.spin_once(0.05)
        sim_out, sim_err = sim.communicate(timeout=10)
        run.send_signal(signal.SIGINT)
        run_out, run_err = run.communicate(timeout=20)
    finally:
        for p in (sim, run):
            if p is not None and p.poll() is None:
                p.kill()
        listener.close()
    assert sim.returncode == 0 and run.returncode == 0, sim_err + run_err
    sim_summary, run_summary = json.loads(sim_out), json.loads(run_out)
    # The simulator held its first frame until the attendant (started 4 s later) had built its stack.
    assert sim_summary["start_answered"] is True and sim_summary["start_wait_s"] > 1.0, sim_err
    assert sim_summary["steps"] == 320 and sim_summary["frames_answered"] >= 200
    assert run_summary["seats"] == 1  # from /seats: without --scenario
    # The robot followed the target: most commands moved it, and the target was seen walking.
    moving = sum(1 for c in cmds if math.hypot(c.vx_mps, c.vy_mps) > 0.05)
    assert moving >= 120, (moving, len(cmds))
    assert "walking" in states and states.count("walking") >= 150
    assert sim_summary["final_robot_target_distance_m"] < 2.5 and sim_summary["final_robot_pose"][0] > 4.0
