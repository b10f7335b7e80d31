"""Wire format: Cyclone IDL bytes equal rosbags' CDR for the same ROS 2 message; conversions round-trip."""

import math

import numpy as np
import pytest
from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.names import dds_topic_name, parse_remaps, remap, ros_type_name
from attendant.types import HumanState, LaserScan, Odometry, Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")


@pytest.fixture(scope="module")
def families() -> tuple[cv.MessageFamily, cv.MessageFamily]:
    from attendant.io.ros2 import msgs as idl

    return idl.idl_family(), cv.rosbags_family()


def _scan() -> LaserScan:
    ranges = np.linspace(0.3, 12.0, 1081)
    ranges[[3, 50, 700]] = [np.nan, np.inf, 0.0]
    return LaserScan(1765500000.123456789, "front_shin", -2.356, 0.004363, 0.1, 30.0, ranges)


def _track(i: int) -> Track:
    return Track(i, 3.5, "map", 1.0 + i, -2.0, 0.5, 0.1, 0.3 * i, np.eye(5))


def _grid() -> OccupancyGrid:
    data = np.zeros((7, 11), dtype=np.int8)
    data[0, :] = 100
    data[3, 4] = -1
    return OccupancyGrid(data, 0.05, Pose2D(-1.5, 2.25, 0.0))


CASES = [
    ("sensor_msgs/msg/LaserScan", lambda f: cv.laser_scan_to_ros(_scan(), f, 0.025)),
    ("nav_msgs/msg/Odometry", lambda f: cv.odometry_to_ros(Odometry(2.5, Pose2D(1, 2, 3), Twist2D(0.4, -0.1, 0.2)), f)),
    ("nav_msgs/msg/OccupancyGrid", lambda f: cv.occupancy_grid_to_ros(_grid(), 0.0, f)),
    ("geometry_msgs/msg/Twist", lambda f: cv.twist_to_ros(Twist2D(0.3, -0.2, 0.7), f)),
    ("geometry_msgs/msg/PoseStamped", lambda f: cv.pose_stamped_to_ros(Pose2D(4, 5, -1), 7.25, "map", f)),
    ("geometry_msgs/msg/PoseArray", lambda f: cv.tracks_to_ros([_track(1), _track(2)], 3.5, "map", f)),
    ("geometry_msgs/msg/PoseArray", lambda f: cv.tracks_to_ros([], 3.5, "map", f)),
    ("std_msgs/msg/String", lambda f: cv.human_state_to_ros(HumanState.SITTING, f)),
    (
        "tf2_msgs/msg/TFMessage",
        lambda f: cv.tf_message_to_ros(
            [
                cv.FrameTransform(1.0, "odom", "base_link", Pose2D(1, 2, 0.5)),
                cv.FrameTransform(1.0, "base_link", "front_waist", Pose2D(0.2, 0, 0), 0.95),
            ],
            f,
        ),
    ),
    ("rosgraph_msgs/msg/Clock", lambda f: cv.clock_to_ros(12.5, f)),
    (
        "geometry_msgs/msg/PoseWithCovarianceStamped",
        lambda f: cv.pose_with_covariance_stamped_to_ros(
            Pose2D(1.5, -2, 0.7), np.array([[0.04, 0.01, 0], [0.01, 0.09, 0], [0, 0, 0.02]]), 3.25, "map", f
        ),
    ),
]


@pytest.mark.parametrize(("ros_type", "build"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_cyclone_bytes_equal_rosbags_cdr(families, ros_type, build) -> None:
    from rosbags.typesys import Stores, get_typestore

    idl, rb = families
    wire = build(idl).serialize()
    store = get_typestore(Stores.ROS2_HUMBLE)
    expected = bytes(store.serialize_cdr(build(rb), ros_type))
    assert wire[:4] == b"\x00\x01\x00\x00"  # CDR little endian, XCDR1
    assert wire == expected
    # And rosbags reads what Cyclone wrote.
    back = store.deserialize_cdr(wire, ros_type)
    assert back.__msgtype__ == ros_type
    assert bytes(store.serialize_cdr(back, ros_type)) == wire


def test_type_and_topic_names() -> None:
    from attendant.io.ros2 import msgs as idl

    assert idl.LaserScan.__idl__.idl_transformed_typename == "sensor_msgs::msg::dds_::LaserScan_"
    assert idl.Time.__idl__.idl_transformed_typename == "builtin_interfaces::msg::dds_::Time_"
    assert ros_type_name("tf2_msgs::msg::dds_::TFMessage_") == "tf2_msgs/msg/TFMessage"
    assert {idl.ros_type_of(c) for c in idl.MESSAGE_TYPES} <= set(cv.rosbags_family().types)
    assert dds_topic_name("/scan/front_shin") == "rt/scan/front_shin"
    assert dds_topic_name("cmd_vel") == "rt/cmd_vel"
    with pytest.raises(ValueError, match="invalid ROS topic"):
        dds_topic_name("bad topic")
    rules = parse_remaps(["/scan/front_shin:=/robot/front_scan", "cmd_vel:=base/cmd_vel"])
    assert remap("scan/front_shin", rules) == "robot/front_scan"
    assert remap("/cmd_vel", rules) == "base/cmd_vel"
    assert remap("odom", rules) == "odom"
    with pytest.raises(ValueError, match="from:=to"):
        parse_remaps(["odom=odometry"])


def test_round_trips_through_the_wire(families) -> None:
    from attendant.io.ros2 import msgs as idl

    fam = families[0]
    scan = _scan()
    back = cv.laser_scan_from_ros(idl.LaserScan.deserialize(cv.laser_scan_to_ros(scan, fam).serialize()))
    assert back.frame_id == "front_shin" and back.num_beams == 1081
    assert abs(back.stamp_s - scan.stamp_s) < 1e-6
    np.testing.assert_allclose(back.ranges_m, scan.ranges_m.astype(np.float32), rtol=0, atol=0)
    assert back.angle_increment_rad == pytest.approx(scan.angle_increment_rad, rel=1e-6)

    odom = Odometry(2.5, Pose2D(1.0, 2.0, -3.0), Twist2D(0.4, -0.1, 0.2))
    got = cv.odometry_from_ros(idl.Odometry.deserialize(cv.odometry_to_ros(odom, fam).serialize()))
    assert got.stamp_s == 2.5 and got.twist == odom.twist
    assert got.pose.x_m == 1.0 and got.pose.yaw_rad == pytest.approx(-3.0, abs=1e-12)

    grid = _grid()
    g = cv.occupancy_grid_from_ros(idl.OccupancyGrid.deserialize(cv.occupancy_grid_to_ros(grid, 0.0, fam).serialize()))
    np.testing.assert_array_equal(g.data, grid.data)
    assert g.origin == grid.origin and g.resolution_m == pytest.approx(0.05)

    poses = cv.poses_from_ros(cv.tracks_to_ros([_track(1), _track(2)], 0.0, "map", fam))
    assert [(p.x_m, p.y_m) for p in poses] == [(2.0, -2.0), (3.0, -2.0)]
    assert poses[1].yaw_rad == pytest.approx(0.6)
    assert cv.human_state_from_ros(cv.human_state_to_ros(HumanState.WALKING, fam)) is HumanState.WALKING
    assert cv.twist_from_ros(cv.twist_to_ros(Twist2D(0.1, 0.2, 0.3), fam)) == Twist2D(0.1, 0.2, 0.3)
    tf = cv.tf_message_from_ros(
        cv.tf_message_to_ros([cv.FrameTransform(1.0, "base_link", "rear_waist", Pose2D(-0.2, 0, math.pi), 0.95)], fam)
    )[0]
    assert (tf.parent_frame, tf.child_frame, tf.z_m) == ("base_link", "rear_waist", 0.95)
    assert abs(abs(tf.pose.yaw_rad) - math.pi) < 1e-12
    cov = np.array([[0.25, 0.01, 0.0], [0.01, 0.25, 0.0], [0.0, 0.0, 0.0685]])
    pose, cov_back = cv.pose_with_covariance_stamped_from_ros(
        idl.PoseWithCovarianceStamped.deserialize(
            cv.pose_with_covariance_stamped_to_ros(Pose2D(3, 4, 1.2), cov, 1.0, "map", fam).serialize()
        )
    )
    assert pose.x_m == 3.0 and pose.yaw_rad == pytest.approx(1.2)
    np.testing.assert_array_equal(cov_back, cov)


def test_time_rounding_and_map_thresholds(families) -> None:
    fam = families[1]
    t = cv.time_to_ros(-0.25, fam)
    assert (t.sec, t.nanosec) == (-1, 750_000_000)
    assert cv.time_from_ros(t) == -0.25
    t = cv.time_to_ros(1.9999999999, fam)
    assert (t.sec, t.nanosec) == (2, 0)
    msg = cv.occupancy_grid_to_ros(_grid(), 0.0, fam)
    msg.data[:4] = np.array([19, 20, 64, 65], dtype=np.int8)
    assert cv.occupancy_grid_from_ros(msg).data[0, :4].tolist() == [0, -1, -1, 100]


def test_bad_messages_raise_value_errors(families) -> None:
    fam = families[1]
    msg = cv.laser_scan_to_ros(_scan(), fam)
    msg.angle_increment = float("nan")
    with pytest.raises(ValueError, match="angle_increment"):
        cv.laser_scan_from_ros(msg)
    with pytest.raises(ValueError, match="limit 100"):
        cv.laser_scan_from_ros(cv.laser_scan_to_ros(_scan(), fam), max_beams=100)
    bad = cv.twist_to_ros(Twist2D(0.1, 0.0, 0.0), fam)
    bad.linear.x = float("inf")
    with pytest.raises(ValueError, match=r"linear\.x"):
        cv.twist_from_ros(bad)
    grid = cv.occupancy_grid_to_ros(_grid(), 0.0, fam)
    grid.info.width = 12
    with pytest.raises(ValueError, match="width\\*height"):
        cv.occupancy_grid_from_ros(grid)
    with pytest.raises(ValueError, match="not a human state"):
        cv.human_state_from_ros(cv.string_to_ros("dancing", fam))
    q = cv.pose2d_to_ros(Pose2D(0, 0, 0), fam)
    q.orientation.w = 0.0
    with pytest.raises(ValueError, match="all zeros"):
        cv.pose2d_from_ros(q)


def test_bytes_received_over_dds_are_rosbags_cdr(families, monkeypatch: pytest.MonkeyPatch) -> None:
    """What a Cyclone reader receives is rosbags' CDR, zero-padded to a multiple of 4 bytes (as DDS sends it)."""
    import time
    from pathlib import Path

    from cyclonedds._clayer import ddspy_take  # raw serialized samples, before deserialization
    from cyclonedds.core import InstanceState, SampleState, ViewState
    from rosbags.typesys import Stores, get_typestore

    from attendant.io.ros2.node import Node, NodeConfig

    config = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"
    monkeypatch.setenv("CYCLONEDDS_URI", config.as_uri())
    store = get_typestore(Stores.ROS2_HUMBLE)
    idl, rb = families
    domain = free_domain()
    with Node(NodeConfig("tx", domain)) as tx, Node(NodeConfig("rx", domain)) as rx:
        pairs = []
        for i, (ros_type, build) in enumerate(CASES):
            msg = build(idl)
            sub = rx.subscribe(f"wire/t{i}", type(msg), lambda m: None)
            pairs.append((tx.publisher(f"wire/t{i}", type(msg)), sub, msg, build(rb), ros_type))
        deadline = time.monotonic() + 10
        while not all(p.matched_subscriptions and s.matched_publications for p, s, *_ in pairs):
            assert time.monotonic() < deadline, "discovery on loopback did not complete"
            time.sleep(0.01)
        for pub, _, msg, _, _ in pairs:
            pub.publish(msg)
        mask = SampleState.Any | ViewState.Any | InstanceState.Any
        for _, sub, _, rb_msg, ros_type in pairs:
            raw: list = []
            while not raw and time.monotonic() < deadline:
                raw = ddspy_take(sub.reader._ref, mask, 1)
                time.sleep(0.005)
            assert raw, f"nothing received for {ros_type}"
            cdr = bytes(store.serialize_cdr(rb_msg, ros_type))
            assert bytes(raw[0][0]) == cdr + b"\x00" * (-len(cdr) % 4), ros_type
