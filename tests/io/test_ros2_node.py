"""The DDS node runtime and the attendant node shell, in one process on loopback.

Every test uses its own random DDS domain and the loopback configuration, so runs on
the same machine do not hear each other.
"""

import itertools
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import int32
from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
from attendant.io.ros2.node import LOOPBACK_CONFIG, Node, NodeConfig, apply_dds_config
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.stack import StackOutput
from attendant.types import HumanState, LaserScan, Odometry, Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


@pytest.fixture(autouse=True)
def loopback(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())


def _domain() -> int:
    return free_domain()


def _spin_until(nodes, condition, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for n in nodes:
            n.spin_once(0.005)
        if condition():
            return True
    return False


@final
@dataclass
class _Int32(IdlStruct, typename="std_msgs.msg.dds_.Int32_"):
    data: int32 = 0


def test_shipped_config_is_the_default() -> None:
    assert CONFIG.read_text().split("<CycloneDDS", 1)[1] == LOOPBACK_CONFIG.split("<CycloneDDS", 1)[1]
    env: dict[str, str] = {}
    assert apply_dds_config(NodeConfig("n"), env) == LOOPBACK_CONFIG
    env = {"CYCLONEDDS_URI": "file:///robot.xml"}
    assert apply_dds_config(NodeConfig("n"), env) == "file:///robot.xml"
    with pytest.raises(ValueError, match="domain_id"):
        NodeConfig("n", domain_id=233)


def test_bad_input_is_logged_and_skipped(caplog: pytest.LogCaptureFixture) -> None:
    domain = _domain()
    received: list[int] = []

    def on_scan(msg: msgs.LaserScan) -> None:
        received.append(cv.laser_scan_from_ros(msg, max_beams=2000).num_beams)

    with (
        Node(NodeConfig("rx", domain, remaps=(("scan", "robot/scan"),), log_interval_s=0.0)) as rx,
        Node(NodeConfig("tx", domain)) as tx,
    ):
        sub = rx.subscribe("scan", msgs.LaserScan, on_scan, QosProfile.SENSOR_DATA)
        assert sub.topic == "robot/scan"
        pub = tx.publisher("robot/scan", msgs.LaserScan, QosProfile.SENSOR_DATA)
        wrong = tx.publisher("robot/scan_typed", _Int32)
        assert _spin_until([rx], lambda: pub.matched_subscriptions == 1)
        del wrong
        other = Node(NodeConfig("wrong", domain))
        other.publisher("robot/scan", _Int32, QosProfile.SENSOR_DATA)
        family = msgs.idl_family()
        scan = LaserScan(1.0, "front_shin", -1.0, 0.01, 0.1, 30.0, np.full(201, 2.0))
        with caplog.at_level(logging.WARNING, logger="attendant.ros2"):
            pub.publish(cv.laser_scan_to_ros(scan, family))
            big = LaserScan(1.0, "front_shin", -1.0, 0.0001, 0.1, 30.0, np.full(5000, 2.0))
            pub.publish(cv.laser_scan_to_ros(big, family))  # oversized: rejected by the callback
            bad = cv.laser_scan_to_ros(scan, family)
            bad.header.frame_id = "ab"
            raw = bad.serialize().replace(b"\x03\x00\x00\x00ab\x00", b"\x03\x00\x00\x00\xff\xfe\x00", 1)
            bad.serialize = lambda use_version_2=None: raw  # invalid UTF-8: does not deserialize
            pub.publish(bad)
            pub.publish(cv.laser_scan_to_ros(scan, family))
            assert _spin_until([rx, other], lambda: len(received) == 2 and sub.stats.malformed == 1)
            _spin_until([rx, other], lambda: "type consistency" in caplog.text, 3.0)
        other.close()
    assert received == [201, 201]
    assert (sub.stats.received, sub.stats.rejected, sub.stats.malformed) == (3, 1, 1)
    assert "more than the limit 2000" in caplog.text
    assert "malformed" in caplog.text and "UnicodeDecodeError" in caplog.text
    assert "a peer publishes /robot/scan as std_msgs::msg::dds_::Int32_" in caplog.text
    assert "type consistency" in caplog.text


class _RecordingStack:
    """Commands vx = number of scans / 10 and reports one track and a goal; raises when told."""

    def __init__(self) -> None:
        self.calls: list[tuple[int, float, float]] = []
        self.fail = False

    def step(self, scans, odometry, stamp_s):
        if self.fail:
            raise RuntimeError("boom")
        self.calls.append((len(scans), odometry.pose.x_m, stamp_s))
        assert all(s.mount is not None and s.height_m is not None for s in scans)
        track = Track(7, stamp_s, "map", 3.0, 1.0, 0.0, 0.0, 0.5, np.eye(5))
        return StackOutput(Twist2D(len(scans) / 10, 0.0, 0.0), (track,), HumanState.WALKING, Pose2D(2.0, 1.0, 0.5))


def test_attendant_node_runs_the_stack_and_stops_safely(caplog: pytest.LogCaptureFixture) -> None:
    domain = _domain()
    stack = _RecordingStack()
    built: list[OccupancyGrid] = []

    def factory(grid, seats, config_path):
        built.append(grid)
        return stack

    topics = ("scan/a", "scan/b")
    config = AttendantNodeConfig(scan_topics=topics, input_timeout_s=0.3, frame_window_s=0.05)
    family = msgs.idl_family()
    cmds: list[Twist2D] = []
    states: list[str] = []
    goals: list[Pose2D] = []
    with caplog.at_level(logging.INFO):
        node = AttendantNode(NodeConfig("attendant", domain), factory, config=config)
        robot = Node(NodeConfig("robot", domain))
        robot.subscribe("cmd_vel", msgs.Twist, lambda m: cmds.append(cv.twist_from_ros(m)))
        robot.subscribe("target/state", msgs.String, lambda m: states.append(m.data))
        robot.subscribe("goal", msgs.PoseStamped, lambda m: goals.append(cv.pose_stamped_from_ros(m)))
        pubs = {t: robot.publisher(t, msgs.LaserScan, QosProfile.SENSOR_DATA) for t in topics}
        odom = robot.publisher("odom", msgs.Odometry, QosProfile.SENSOR_DATA)
        map_pub = robot.publisher("map", msgs.OccupancyGrid, QosProfile.LATCHED)
        tf_static = robot.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED)
        tf_static.publish(
            cv.tf_message_to_ros(
                [
                    cv.FrameTransform(0.0, "base_link", "a", Pose2D(0.2, 0.0, 0.0), 0.3),
                    cv.FrameTransform(0.0, "base_link", "b", Pose2D(-0.2, 0.0, 3.14), 0.3),
                ],
                family,
            )
        )
        assert _spin_until([node.node, robot], lambda: all(p.matched_subscriptions for p in pubs.values()))

        def frame(k: int) -> None:
            t = 10.0 + 0.025 * k
            odom.publish(cv.odometry_to_ros(Odometry(t, Pose2D(0.02 * k, 0.0, 0.0)), family))  # 0.8 m/s
            for name, pub in pubs.items():
                scan = LaserScan(t, name[-1], -1.0, 0.01, 0.1, 30.0, np.full(201, 2.0))
                pub.publish(cv.laser_scan_to_ros(scan, family))

        def run(duration_s: float) -> None:
            deadline = time.monotonic() + duration_s
            while time.monotonic() < deadline:
                node.spin(0.01)
                robot.spin_once(0.0)

        frame(0)
        run(0.2)
        assert cmds and all(c == Twist2D() for c in cmds), "no map yet: zero commands"
        assert "no map on /map yet" in caplog.text
        grid = OccupancyGrid(np.zeros((4, 5), dtype=np.int8), 0.5)
        map_pub.publish(cv.occupancy_grid_to_ros(grid, 0.0, family))
        run(0.2)
        assert len(built) == 1 and built[0].width == 5
        map_pub.publish(cv.occupancy_grid_to_ros(grid, 1.0, family))  # the same map again: the stack is kept
        run(0.1)
        assert len(built) == 1
        cmds.clear()
        for k in range(1, 6):
            frame(k)
            run(0.03)
        run(0.1)
        assert [c[0] for c in stack.calls] == [2] * 5
        assert [round(c[1], 6) for c in stack.calls] == [0.02, 0.04, 0.06, 0.08, 0.1]
        assert Twist2D(0.2, 0.0, 0.0) in cmds and states[-1] == "walking" and goals[-1].x_m == 2.0
        assert node.summary.frames == 5 and len(node.summary.latencies_ms) == 5
        # One scanner goes quiet: after the frame window the other scanner's scans still make frames.
        cmds.clear()
        t = 10.0 + 0.025 * 6
        odom.publish(cv.odometry_to_ros(Odometry(t, Pose2D(0.12, 0.0, 0.0)), family))
        pubs["scan/a"].publish(cv.laser_scan_to_ros(LaserScan(t, "a", -1.0, 0.01, 0.1, 30.0, np.ones(201)), family))
        run(0.15)
        assert stack.calls[-1][0] == 1 and cmds[0] == Twist2D(0.1, 0.0, 0.0)
        assert cmds[-1] == Twist2D()  # and 0.1 s later the silence stops the robot
        # The stack fails: the robot is stopped and the node keeps running.
        stack.fail = True
        cmds.clear()
        frame(7)
        run(0.15)
        assert cmds and cmds[-1] == Twist2D() and node.summary.stack_errors == 1
        assert "the stack failed" in caplog.text
        # Sensors go silent: the node commands zero at the control rate as long as the silence
        # lasts (not one stop that a lost sample would leave the last command standing), and
        # says so once.
        stack.fail = False
        cmds.clear()
        run(0.5)
        assert len(cmds) >= 8 and all(c == Twist2D() for c in cmds)
        node_log = [
            r.getMessage() for r in caplog.records if r.name in ("attendant.ros2.attendant", "attendant.health")
        ]
        assert any(m.startswith("stopping the robot: no scans for 100 ms") for m in node_log)
        assert all(a != b for a, b in itertools.pairwise(node_log))  # one line per fault change
        node.close()
        robot.close()


def test_simulator_node_stops_the_robot_when_commands_go_stale() -> None:
    from attendant.io.ros2.sim_node import SimNode, SimNodeConfig
    from attendant.world.scenario import load_scenario, resolve_scenario

    domain = _domain()
    scenario = load_scenario(resolve_scenario("scenario1"))
    config = SimNodeConfig(rate_factor=4.0, duration_s=2.0, cmd_timeout_s=0.5)
    sim = SimNode(scenario, NodeConfig("sim", domain), config)
    driver = Node(NodeConfig("driver", domain))
    cmd = driver.publisher("cmd_vel", msgs.Twist)
    scans = []
    driver.subscribe("scan/front_shin", msgs.LaserScan, scans.append, QosProfile.SENSOR_DATA)
    try:
        cmd_sub = next(s for s in sim.node.subscriptions if s.topic == "cmd_vel")
        assert _spin_until([sim.node, driver], lambda: cmd.matched_subscriptions == cmd_sub.matched_publications == 1)
        cmd.publish(cv.twist_to_ros(Twist2D(0.5, 0.0, 0.0), msgs.idl_family()))  # then the driver goes silent
        summary = sim.run(seed=1)
        _spin_until([driver], lambda: len(scans) >= 5, 1.0)
    finally:
        sim.close()
        driver.close()
    truth = summary.final_truth
    assert summary.steps == 80 and summary.commands == 1
    # The command drives the robot for 0.5 s of simulated time (20 steps), then the robot stops.
    assert 58 <= summary.stale_steps <= 60
    assert truth.robot_twist == Twist2D() and truth.robot.x_m > scenario.robot_start.x_m + 0.05
    # Sensor-data QoS keeps the last 5 scans for a reader that did not spin meanwhile.
    assert [round(cv.time_from_ros(m.header.stamp), 3) for m in scans] == [1.875, 1.9, 1.925, 1.95, 1.975]
    assert len(scans[0].ranges) == 1081


def test_a_scan_after_its_frame_ran_joins_the_next_frame_instead_of_answering_it_twice() -> None:
    domain = _domain()
    stack = _RecordingStack()
    topics = ("scan/a", "scan/b")
    config = AttendantNodeConfig(scan_topics=topics, input_timeout_s=0.5, frame_window_s=0.05)
    family = msgs.idl_family()
    node = AttendantNode(NodeConfig("attendant", domain), lambda g, s, c: stack, config=config)
    robot = Node(NodeConfig("robot", domain))
    answers: list[int] = []
    robot.subscribe("cmd_vel", msgs.Twist, lambda m: answers.append(int(m.sample_info.source_timestamp)))
    pubs = {t: robot.publisher(t, msgs.LaserScan, QosProfile.SENSOR_DATA) for t in topics}
    odom = robot.publisher("odom", msgs.Odometry, QosProfile.SENSOR_DATA)
    tf = [cv.FrameTransform(0.0, "base_link", n, Pose2D(0.0, 0.0, 0.0), 0.3) for n in ("a", "b")]
    robot.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED).publish(cv.tf_message_to_ros(tf, family))
    node.set_map(OccupancyGrid(np.zeros((4, 5), dtype=np.int8), 0.5))
    try:
        assert _spin_until([node.node, robot], lambda: all(p.matched_subscriptions for p in pubs.values()))

        def send(t: float, names: str) -> None:
            odom.publish(cv.odometry_to_ros(Odometry(t, Pose2D(0.0, 0.0, 0.0)), family))
            for n in names:
                pubs[f"scan/{n}"].publish(
                    cv.laser_scan_to_ros(LaserScan(t, n, -1.0, 0.01, 0.1, 30.0, np.ones(51)), family)
                )

        def run(duration_s: float) -> None:
            deadline = time.monotonic() + duration_s
            while time.monotonic() < deadline:
                node.spin(0.01)
                robot.spin_once(0.0)

        send(1.0, "ab")
        run(0.1)
        send(1.025, "a")  # b is late: the frame runs on a alone after the window
        run(0.1)
        send(1.025, "b")  # b of that frame: it must not start a second answer to 1.025
        run(0.1)
        send(1.05, "a")
        run(0.1)
    finally:
        node.close()
        robot.close()
    assert [(n, t) for n, _, t in stack.calls] == [(2, 1.0), (1, 1.025), (2, 1.05)]
    # every frame answered once by the stack; between frames (0.1 s of silence each) the
    # node repeats zero velocity, stamped with the last frame it ran
    frames = [1_000_000_000, 1_025_000_000, 1_050_000_000]
    assert sorted(set(answers)) == frames and answers[0] == frames[0] and answers == sorted(answers)
    assert node.summary.late_scans == 1 and node.summary.partial_frames == 1


def test_ros2_run_rejects_a_bad_stack_config_at_start(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from attendant.cli import main

    bad = tmp_path / "stack.yaml"
    bad.write_text("pursuit:\n  gain_per_s: -1\n")
    assert main(["ros2", "run", "--config", str(bad), "--duration", "1"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "pursuit" in err and "gain_per_s" in err
