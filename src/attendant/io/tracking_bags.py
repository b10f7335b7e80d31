"""A recorded bag prepared for tracking: scans, the scanner's pose in the odometry frame, ground truth.

- Scans come with their header stamps (ns) and bag times.
- With an odometry topic, the scanner's pose in the odometry frame at each scan's
  stamp is the odometry pose (interpolated at the stamp) composed with the transform
  from the odometry's child frame (the base) to the scan's frame, from ``/tf``.
  A frame missing from the transform tree is an error naming it.
- Ground truth (``leg_tracker/msg/Person``, no header) belongs to the scan before it in
  bag time; its positions are in the scan's frame at that scan (checked on
  general_tracking_moving_1: the annotations lie on the scan's leg points, median
  0.08 m from the nearest point, and the bag's markers of them are in ``left_laser``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.errors import AttendantError
from attendant.evaluation.tracking.recording import TrackingRecording
from attendant.io import bags
from attendant.types import FloatArray, LaserScan, Pose2D

ODOMETRY_TYPE = "nav_msgs/msg/Odometry"


@dataclass(frozen=True, eq=False)
class OdometryTrack:
    """Odometry poses of ``child_frame`` in ``frame``, sorted by stamp: ``stamps_s`` ``(N,)``, ``poses`` ``(N, 3)``.

    ``poses`` holds ``x_m, y_m, yaw_rad`` with yaw unwrapped (continuous) for interpolation.
    """

    frame: str
    child_frame: str
    stamps_s: FloatArray
    poses: FloatArray

    def at(self, stamp_s: float) -> Pose2D:
        """The pose at ``stamp_s``, linearly interpolated (held constant outside the recorded span)."""
        x = float(np.interp(stamp_s, self.stamps_s, self.poses[:, 0]))
        y = float(np.interp(stamp_s, self.stamps_s, self.poses[:, 1]))
        yaw = float(np.interp(stamp_s, self.stamps_s, self.poses[:, 2]))
        return Pose2D(x, y, math.remainder(yaw, 2.0 * math.pi))


def find_odometry_topic(topics: dict[str, str]) -> str | None:
    """The bag's odometry topic (``/odom`` preferred, else the only ``nav_msgs/Odometry`` topic)."""
    odom = sorted(t for t, ty in topics.items() if ty == ODOMETRY_TYPE)
    if "/odom" in odom:
        return "/odom"
    return odom[0] if len(odom) == 1 else None


def _require_topics(path: str, topics: dict[str, str], wanted: Sequence[str]) -> None:
    missing = [t for t in wanted if t not in topics]
    if missing:
        listing = ", ".join(f"{t} ({ty})" for t, ty in sorted(topics.items()))
        raise AttendantError(f"{path}: no topic {', '.join(missing)} in the bag; it has: {listing or 'no topics'}")


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _mounts(
    path: str, tf_topics: Sequence[str], base: str, frames: Sequence[str], named_topic: str
) -> dict[str, Pose2D]:
    """Pose of each of ``frames`` in ``base``, from the first transform of each child frame.

    Reading stops as soon as every frame is connected to ``base``.
    """
    tree: dict[str, tuple[str, Pose2D]] = {}

    def resolved() -> dict[str, Pose2D] | None:
        try:
            return {f: _mount(tree, base, f, path, named_topic) for f in frames}
        except AttendantError:
            return None

    for topic in tf_topics:
        for tf in bags.read_transforms(path, topic):
            if tf.child_frame in tree:
                continue
            tree[tf.child_frame] = (tf.parent_frame, tf.pose)
            found = resolved()
            if found is not None:
                return found
    return {f: _mount(tree, base, f, path, named_topic) for f in frames}


def _mount(tree: dict[str, tuple[str, Pose2D]], base: str, frame: str, path: str, tf_topic: str) -> Pose2D:
    """Pose of ``frame`` in ``base`` by walking up the transform tree from ``frame``."""
    pose = Pose2D(0.0, 0.0, 0.0)
    current = frame
    seen: set[str] = set()
    while current != base:
        if current not in tree or current in seen:
            chain = f"'{frame}'" if current == frame else f"'{frame}' (stops at '{current}')"
            raise AttendantError(f"{path}: no transform from '{base}' to {chain} on {tf_topic}")
        seen.add(current)
        parent, local = tree[current]
        pose = local.compose(pose)
        current = parent
    return pose


def _odometry(path: str, topic: str) -> OdometryTrack:
    stamps: list[float] = []
    poses: list[tuple[float, float, float]] = []
    frame = child = ""
    for _, _, msg in bags.read_messages(path, [topic], {topic: "nav_msgs/msg/Odometry"}):
        p = msg.pose.pose
        stamps.append(float(msg.header.stamp.sec) + 1e-9 * float(msg.header.stamp.nanosec))
        poses.append((float(p.position.x), float(p.position.y), _yaw(p.orientation)))
        frame = str(msg.header.frame_id).lstrip("/")
        child = str(msg.child_frame_id).lstrip("/")
    if not stamps:
        raise AttendantError(f"{path}: the odometry topic {topic} has no message")
    order = np.argsort(np.asarray(stamps), kind="stable")
    arr = np.asarray(poses, dtype=np.float64)[order]
    ok = np.isfinite(arr).all(axis=1)
    arr = arr[ok]
    if arr.shape[0] == 0:
        raise AttendantError(f"{path}: the odometry topic {topic} has no finite pose")
    arr[:, 2] = np.unwrap(arr[:, 2])
    return OdometryTrack(frame, child, np.asarray(stamps)[order][ok], arr)


def load_recording(
    path: str | os.PathLike[str],
    scan_topic: str,
    odom_topic: str | None = None,
    gt_topic: str | None = None,
    tf_topic: str = "/tf",
) -> TrackingRecording:
    """Read a bag for tracking (see the module docstring).

    Raises:
        AttendantError: a topic or a frame is missing (the message lists what the bag has).
        InputFileError: the file is not a readable bag.
    """
    p = str(path)
    topics = bags.bag_topics(p)
    wanted = [scan_topic] + ([odom_topic] if odom_topic else []) + ([gt_topic] if gt_topic else [])
    _require_topics(p, topics, wanted)
    scans: list[LaserScan] = []
    stamps_ns: list[int] = []
    bag_ns: list[int] = []
    for _, t_ns, msg in bags.read_messages(p, [scan_topic], {scan_topic: bags.LASER_SCAN}):
        scans.append(bags.scan_from_ros(msg))
        stamps_ns.append(int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec))
        bag_ns.append(t_ns)
    if not scans:
        raise AttendantError(f"{p}: the scan topic {scan_topic} has no message")
    sensor_poses: tuple[Pose2D, ...] | None = None
    fixed_frame: str | None = None
    if odom_topic:
        odom = _odometry(p, odom_topic)
        frames = {s.frame_id.lstrip("/") for s in scans}
        mounts: dict[str, Pose2D] = {}
        if frames != {odom.child_frame}:
            if tf_topic not in topics:
                raise AttendantError(
                    f"{p}: no topic {tf_topic} to place the scan frame {sorted(frames)} on '{odom.child_frame}'"
                )
            tf_topics = [t for t in (tf_topic, "/tf_static") if t in topics]
            mounts = _mounts(p, tf_topics, odom.child_frame, sorted(frames), tf_topic)
        identity = Pose2D(0.0, 0.0, 0.0)
        sensor_poses = tuple(odom.at(s.stamp_s).compose(mounts.get(s.frame_id.lstrip("/"), identity)) for s in scans)
        fixed_frame = odom.frame or "odom"
    ground_truth: dict[int, dict[int, tuple[float, float]]] = {}
    if gt_topic:
        bag_arr = np.asarray(bag_ns, dtype=np.int64)
        for _, t_ns, msg in bags.read_messages(p, [gt_topic], {gt_topic: "leg_tracker/msg/Person"}):
            index = int(np.searchsorted(bag_arr, t_ns, side="right")) - 1
            x, y = float(msg.pose.position.x), float(msg.pose.position.y)
            if index < 0 or not (math.isfinite(x) and math.isfinite(y)):
                continue
            ground_truth.setdefault(index, {})[int(msg.id)] = (x, y)
    return TrackingRecording(p, tuple(scans), tuple(stamps_ns), sensor_poses, fixed_frame, ground_truth)
