"""The Rerun live view logs what it hears on DDS (needs the viz extra)."""

import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")
pytest.importorskip("rerun", reason="rerun-sdk is not installed (pip install attendant[viz])")

from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.live_view import LiveView, open_stream
from attendant.io.ros2.node import Node, NodeConfig
from attendant.io.ros2.qos import QosProfile
from attendant.types import HumanState, LaserScan, Pose2D, Track
from attendant.world.grid import OccupancyGrid

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


def test_live_view_logs_map_robot_scans_people_goal_and_state(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    domain = free_domain()
    rrd = tmp_path / "view.rrd"
    view = LiveView(NodeConfig("view", domain), open_stream(rrd, spawn=False), ("scan/front",))
    tx = Node(NodeConfig("tx", domain))
    f = msgs.idl_family()
    pubs = {
        "map": tx.publisher("map", msgs.OccupancyGrid, QosProfile.LATCHED),
        "tf_static": tx.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED),
        "tf": tx.publisher("tf", msgs.TFMessage, QosProfile.TF),
        "scan": tx.publisher("scan/front", msgs.LaserScan, QosProfile.SENSOR_DATA),
        "people": tx.publisher("people", msgs.PoseArray),
        "goal": tx.publisher("goal", msgs.PoseStamped),
        "state": tx.publisher("target/state", msgs.String),
    }
    deadline = time.monotonic() + 10
    while not all(p.matched_subscriptions for p in pubs.values()):
        assert time.monotonic() < deadline
        view.node.spin_once(0.01)
    data = np.zeros((10, 10), dtype=np.int8)
    data[0, :] = 100
    pubs["map"].publish(cv.occupancy_grid_to_ros(OccupancyGrid(data, 0.1), 0.0, f))
    mount = cv.FrameTransform(0.0, "base_link", "front", Pose2D(0.2, 0.0, 0.0), 0.3)
    pubs["tf_static"].publish(cv.tf_message_to_ros([mount], f))
    view.spin(0.2)
    for k in range(3):
        t = 0.025 * k
        odom = cv.FrameTransform(t, "odom", "base_link", Pose2D(0.1 * k, 0.0, 0.0))
        pubs["tf"].publish(cv.tf_message_to_ros([odom], f))
        view.spin(0.05)
        pubs["scan"].publish(cv.laser_scan_to_ros(LaserScan(t, "front", -1.0, 0.01, 0.1, 30.0, np.ones(201)), f))
        track = Track(1, t, "map", 1.0, 0.5, 0.0, 0.0, 0.0, np.eye(5))
        pubs["people"].publish(cv.tracks_to_ros([track], t, "map", f))
        pubs["goal"].publish(cv.pose_stamped_to_ros(Pose2D(0.5, 0.5, 0.0), t, "map", f))
        pubs["state"].publish(cv.human_state_to_ros(HumanState.WALKING, f))
        view.spin(0.05)
    view.spin(0.2)
    tx.close()
    view.close()
    # 1 map + 3 robot poses + 3 scans + 3 people + 3 goals + 1 state change (the state repeats).
    assert view.logged == 14
    content = rrd.read_bytes()
    for entity in (b"world/map", b"world/robot", b"world/scans/front", b"world/people", b"world/goal", b"state"):
        assert entity in content
