"""Bag readers: ROS 1 and ROS 2 bags written here, zipped bags, and the errors for bad input."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from attendant.errors import AttendantError, InputFileError
from attendant.io import bags

STORE = get_typestore(Stores.ROS1_NOETIC)
STORE2 = get_typestore(Stores.ROS2_HUMBLE)
RANGES = np.array([1.0, np.nan, np.inf, -np.inf, 0.0, 2.5], dtype=np.float32)


def _header(store, sec: int, nsec: int, frame: str):  # type: ignore[no-untyped-def]
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)
    if store is STORE:  # the ROS 1 header has a sequence number
        return t["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame)
    return t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)


def _scan(store, sec: int):  # type: ignore[no-untyped-def]
    return store.types["sensor_msgs/msg/LaserScan"](
        header=_header(store, sec, 250_000_000, "laser"),
        angle_min=-1.0,
        angle_max=1.0,
        angle_increment=0.4,
        time_increment=0.0,
        scan_time=0.0,
        range_min=0.05,
        range_max=10.0,
        ranges=RANGES,
        intensities=np.zeros(0, dtype=np.float32),
    )


def _poses(store, xy: list[tuple[float, float]]):  # type: ignore[no-untyped-def]
    t = store.types
    poses = [
        t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )
        for x, y in xy
    ]
    return t["geometry_msgs/msg/PoseArray"](header=_header(store, 0, 0, "laser"), poses=poses)


def _odom(store, yaw: float):  # type: ignore[no-untyped-def]
    t = store.types
    pose = t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=0.0),
        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
    )
    twist = t["geometry_msgs/msg/Twist"](
        linear=t["geometry_msgs/msg/Vector3"](x=0.5, y=0.1, z=0.0),
        angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.2),
    )
    return t["nav_msgs/msg/Odometry"](
        header=_header(store, 7, 0, "odom"),
        child_frame_id="base_link",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
    )


def write_ros1_bag(path: Path) -> Path:
    from rosbags.rosbag1 import Writer

    with Writer(path) as w:
        scan_c = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=STORE)
        label_c = w.add_connection("/labels", "geometry_msgs/msg/PoseArray", typestore=STORE)
        odom_c = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=STORE)
        w.write(
            label_c,
            1_000,
            STORE.serialize_ros1(_poses(STORE, [(1.0, 0.5), (1.2, -0.5)]), "geometry_msgs/msg/PoseArray"),
        )
        w.write(scan_c, 2_000, STORE.serialize_ros1(_scan(STORE, 10), "sensor_msgs/msg/LaserScan"))
        w.write(scan_c, 3_000, STORE.serialize_ros1(_scan(STORE, 11), "sensor_msgs/msg/LaserScan"))
        w.write(odom_c, 4_000, STORE.serialize_ros1(_odom(STORE, 0.5), "nav_msgs/msg/Odometry"))
    return path


def test_ros1_scans_keep_raw_ranges_and_header_stamps(tmp_path: Path) -> None:
    bag = write_ros1_bag(tmp_path / "a.bag")
    scans = list(bags.read_scans(bag, "/scan"))
    assert [s.stamp_s for s in scans] == [10.25, 11.25]
    assert scans[0].frame_id == "laser"
    np.testing.assert_array_equal(scans[0].ranges_m, RANGES.astype(np.float64))
    assert scans[0].angle_increment_rad == pytest.approx(0.4)
    assert scans[0].range_max_m == pytest.approx(10.0)
    stamps = [ns for ns, _ in bags.read_scan_stamps_ns(bag, "/scan")]
    assert stamps == [10_250_000_000, 11_250_000_000]


def test_labels_pair_with_the_next_scan_only(tmp_path: Path) -> None:
    bag = write_ros1_bag(tmp_path / "a.bag")
    labelled = list(bags.read_labelled_scans(bag, "/scan", "/labels"))
    assert labelled[0].labels_xy_m.tolist() == [[1.0, 0.5], [1.2, -0.5]]
    assert labelled[1].labels_xy_m.shape == (0, 2)
    (labels,) = list(bags.read_pose_arrays(bag, "/labels"))
    assert labels.header_stamp_s == 0.0
    assert labels.bag_stamp_s == pytest.approx(1e-6)


def test_odometry_yaw_and_twist(tmp_path: Path) -> None:
    bag = write_ros1_bag(tmp_path / "a.bag")
    (odom,) = list(bags.read_odometry(bag, "/odom"))
    assert odom.stamp_s == 7.0
    assert (odom.pose.x_m, odom.pose.y_m) == (1.0, 2.0)
    assert odom.pose.yaw_rad == pytest.approx(0.5)
    assert (odom.twist.vx_mps, odom.twist.vy_mps, odom.twist.wz_radps) == pytest.approx((0.5, 0.1, 0.2))


def test_missing_topic_lists_the_topics_of_the_bag(tmp_path: Path) -> None:
    bag = write_ros1_bag(tmp_path / "a.bag")
    with pytest.raises(AttendantError) as err:
        next(bags.read_scans(bag, "/front_scan"))
    message = str(err.value)
    assert "/front_scan" in message
    for topic in ("/scan (sensor_msgs/msg/LaserScan)", "/labels", "/odom"):
        assert topic in message


def test_a_topic_of_another_type_is_refused_with_both_types(tmp_path: Path) -> None:
    bag = write_ros1_bag(tmp_path / "a.bag")
    with pytest.raises(AttendantError) as err:
        next(bags.read_scans(bag, "/labels"))
    message = str(err.value)
    assert "/labels carries geometry_msgs/msg/PoseArray, not sensor_msgs/msg/LaserScan" in message
    assert "/scan (sensor_msgs/msg/LaserScan)" in message  # and what the bag has
    with pytest.raises(AttendantError, match="not nav_msgs/msg/Odometry"):
        next(bags.read_odometry(bag, "/scan"))


def test_unreadable_and_missing_files_name_the_file(tmp_path: Path) -> None:
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"this is not a bag")
    with pytest.raises(InputFileError, match=r"junk\.bag"):
        next(bags.read_scans(junk, "/scan"))
    with pytest.raises(InputFileError, match=r"nothere\.bag"):
        bags.bag_topics(tmp_path / "nothere.bag")
    bad_zip = tmp_path / "x.bag.zip"
    bad_zip.write_bytes(b"PK not really")
    with pytest.raises(InputFileError, match=r"x\.bag\.zip"):
        bags.bag_topics(bad_zip)


def test_zipped_bag_is_unzipped_into_the_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    bag = write_ros1_bag(tmp_path / "z.bag")
    archive = tmp_path / "z.bag.zip"
    with zipfile.ZipFile(archive, "w") as zf:
        zf.write(bag, "z.bag")
    assert len(list(bags.read_scans(archive, "/scan"))) == 2
    cached = list((tmp_path / "cache" / "attendant" / "bags").iterdir())
    assert len(cached) == 1 and (cached[0] / "z.bag").is_file()
    assert len(list(bags.read_scans(archive, "/scan"))) == 2  # second time from the cache


def test_ros2_bag(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    path = tmp_path / "r2"
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=STORE2)
        w.write(c, 5_000, STORE2.serialize_cdr(_scan(STORE2, 3), "sensor_msgs/msg/LaserScan"))
    (scan,) = list(bags.read_scans(path, "/scan"))
    assert scan.stamp_s == 3.25
    np.testing.assert_array_equal(scan.ranges_m, RANGES.astype(np.float64))


DATA = Path(
    __import__("os").environ.get("ATTENDANT_DATA") or Path(__file__).resolve().parents[2].parent / "shared" / "data"
)


def test_real_people_ground_truth_and_transforms() -> None:
    archive = DATA / "leg_tracker_benchmarks" / "general_tracking_moving_1.bag.zip"
    if not archive.is_file():
        pytest.skip(f"real data not found at {archive} (set ATTENDANT_DATA)")
    first = next(bags.read_people(archive))
    assert first.person_id == 1
    assert first.stamp_s > 1.4e9  # bag time, the message has no header
    tf = next(bags.read_transforms(archive, "/tf"))
    assert tf.parent_frame and tf.child_frame
