"""The tracking commands on a small synthetic ROS 1 bag and, when present, the real recording."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from attendant.cli import main
from attendant.commands.track import CSV_HEADER

PERSON_MSG = "geometry_msgs/Pose pose\nint32 id\n"
LEG_RADIUS_M = 0.06


def _data_root() -> Path:
    env = os.environ.get("ATTENDANT_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2].parent / "shared" / "data"


def _ranges(person_xy: tuple[float, float], angles: np.ndarray) -> np.ndarray:
    """Ranges of a scanner at the origin seeing two legs of a person and a wall at x = 6 m."""
    with np.errstate(divide="ignore", invalid="ignore"):
        wall = np.where(np.cos(angles) > 0.05, 6.0 / np.cos(angles), np.inf)
    r = np.minimum(wall, 11.0)
    for dy in (-0.13, 0.13):
        cx, cy = person_xy[0], person_xy[1] + dy
        # Ray-circle intersection: t^2 - 2 t (c . u) + |c|^2 - R^2 = 0.
        b = cx * np.cos(angles) + cy * np.sin(angles)
        disc = b * b - (cx * cx + cy * cy - LEG_RADIUS_M**2)
        hit = (disc >= 0) & (b > 0)
        r = np.where(hit, np.minimum(r, b - np.sqrt(np.where(hit, disc, 0.0))), r)
    r[::97] = np.nan  # real scans hold nan and inf readings
    return r


def _write_bag(path: Path, scans: int) -> list[int]:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    store.register(get_types_from_msg(PERSON_MSG, "leg_tracker/msg/Person"))
    scan_t = store.types["sensor_msgs/msg/LaserScan"]
    header_t = store.types["std_msgs/msg/Header"]
    time_t = store.types["builtin_interfaces/msg/Time"]
    person_t = store.types["leg_tracker/msg/Person"]
    pose_t = store.types["geometry_msgs/msg/Pose"]
    point_t = store.types["geometry_msgs/msg/Point"]
    quat_t = store.types["geometry_msgs/msg/Quaternion"]
    n = 768
    inc = math.radians(270.0) / n
    angles = -math.radians(135.0) + inc * np.arange(n)
    stamps = []
    with Writer(path) as writer:
        scan_conn = writer.add_connection("/scan", scan_t.__msgtype__, typestore=store)
        gt_conn = writer.add_connection("/ground_truth_people_tracks", person_t.__msgtype__, typestore=store)
        for k in range(scans):
            t = 0.1 * k
            stamp_ns = 1_000_000_000_000 + round(t * 1e9)
            stamps.append(stamp_ns)
            xy = (2.0 + 0.5 * t, -1.0 + 0.3 * t)
            msg = scan_t(
                header=header_t(seq=k, stamp=time_t(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id="laser"),
                angle_min=float(angles[0]),
                angle_max=float(angles[-1]),
                angle_increment=inc,
                time_increment=0.0,
                scan_time=0.1,
                range_min=0.05,
                range_max=11.0,
                ranges=_ranges(xy, angles).astype(np.float32),
                intensities=np.zeros(0, dtype=np.float32),
            )
            writer.write(scan_conn, stamp_ns + 10_000_000, store.serialize_ros1(msg, scan_t.__msgtype__))
            if k % 3 == 0:  # an annotation has no header: it labels the scan before it in bag time
                person = person_t(pose=pose_t(point_t(xy[0], xy[1], 0.0), quat_t(0.0, 0.0, 0.0, 1.0)), id=7)
                writer.write(gt_conn, stamp_ns + 15_000_000, store.serialize_ros1(person, person_t.__msgtype__))
    return stamps


@pytest.fixture(scope="module")
def synthetic_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[int]]:
    from attendant.perception.detector import default_model_path

    if not default_model_path().exists():
        pytest.skip(f"no shipped leg model at {default_model_path()}")
    path = tmp_path_factory.mktemp("bags") / "walk.bag"
    return path, _write_bag(path, 40)


def test_track_writes_one_row_per_track_per_scan(synthetic_bag, tmp_path: Path) -> None:
    bag, stamps = synthetic_bag
    out = tmp_path / "tracks.csv"
    assert main(["track", str(bag), "--scan-topic", "/scan", "--out", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == CSV_HEADER
    rows = list(csv.DictReader(lines))
    assert rows, "the walking person was never tracked"
    assert {int(r["stamp_ns"]) for r in rows} <= set(stamps)
    for r in rows:
        assert all(math.isfinite(float(r[k])) for k in ("x_m", "y_m", "vx_mps", "vy_mps", "yaw_rad"))
    last = [r for r in rows if int(r["stamp_ns"]) == stamps[-1]]
    t = 0.1 * (len(stamps) - 1)
    near = [r for r in last if math.hypot(float(r["x_m"]) - (2.0 + 0.5 * t), float(r["y_m"]) - (-1.0 + 0.3 * t)) < 0.2]
    assert len(near) == 1
    assert float(near[0]["vx_mps"]) == pytest.approx(0.5, abs=0.2)


def test_eval_tracking_prints_clear_mot(synthetic_bag, capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = synthetic_bag
    args = ["eval", "tracking", str(bag), "--scan-topic", "/scan", "--gt-topic", "/ground_truth_people_tracks"]
    assert main([*args, "--ignore-fp", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("valid", "id_switches", "misses", "false_positives", "mota", "motp_m", "hz_avg", "hz_worst"):
        assert key in out
    assert out["ground_truth"] == 14 and out["id_switches"] == 0
    assert out["valid"] >= 11 and out["motp_m"] < 0.1


def test_missing_topic_is_named(synthetic_bag, capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = synthetic_bag
    assert main(["track", str(bag), "--scan-topic", "/front_scan"]) == 2
    err = capsys.readouterr().err
    assert "/front_scan" in err and "/scan" in err
    assert main(["track", str(bag), "--scan-topic", "/scan", "--odom-topic", "/odom"]) == 2
    assert "/odom" in capsys.readouterr().err


def test_real_recording_in_the_odometry_frame(capsys: pytest.CaptureFixture[str]) -> None:
    bag = _data_root() / "leg_tracker_benchmarks" / "general_tracking_moving_1.bag.zip"
    if not bag.exists():
        pytest.skip(f"real data absent: {bag}")
    from attendant.io.tracking_bags import load_recording

    rec = load_recording(bag, "/scan", "/odom", "/ground_truth_people_tracks")
    assert rec.fixed_frame == "odom" and rec.sensor_poses is not None
    assert len(rec.scans) == 873 and sum(len(v) for v in rec.ground_truth.values()) == 153
    # The annotations lie on the scan's points in the scanner frame (legs), not in the odometry frame.
    index, people = next(iter(rec.ground_truth.items()))
    pts = rec.scans[index].points_xy()
    for x, y in people.values():
        assert np.hypot(pts[:, 0] - x, pts[:, 1] - y).min() < 0.3


def test_eval_tracking_in_a_bearing_window_with_false_positives_in_every_scan(
    synthetic_bag, capsys: pytest.CaptureFixture[str]
) -> None:
    bag, stamps = synthetic_bag
    args = ["eval", "tracking", str(bag), "--scan-topic", "/scan", "--gt-topic", "/ground_truth_people_tracks"]
    assert main([*args, "--bearing-window", "-90", "-10", "--fp-every-scan", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # The walker starts at -26.6 deg and crosses -10 deg; only its annotations below -10 deg are scored.
    inside = [k for k in range(0, len(stamps), 3) if math.degrees(math.atan2(-1.0 + 0.03 * k, 2.0 + 0.05 * k)) <= -10.0]
    assert out["ground_truth"] == len(inside) and out["frames"] == len(stamps)
    assert out["bearing_window_deg"] == [-90.0, -10.0] and out["fp_every_scan"] is True
    assert out["valid"] + out["misses"] + out["id_switches"] == len(inside)
    assert main([*args, "--bearing-window", "10", "-10"]) == 2
    assert "--bearing-window" in capsys.readouterr().err
