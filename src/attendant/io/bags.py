"""Readers of recorded ROS 1 and ROS 2 bags (via ``rosbags.highlevel.AnyReader``).

Every reader is a generator over one topic, in bag-time order, that converts ROS
messages into this package's types at the edge:

- :func:`read_scans`: ``sensor_msgs/LaserScan`` -> :class:`~attendant.types.LaserScan`
  (stamp from the header; ranges kept raw, including ``nan``, ``inf`` and ``0``).
- :func:`read_pose_arrays`: ``geometry_msgs/PoseArray`` -> :class:`PoseArrayMessage`
  (the leg labels of the leg_tracker training bags: their header stamp is zero, so
  the bag time is kept alongside).
- :func:`read_labelled_scans`: scans paired with the label message received just
  before each of them (in bag time).
- :func:`read_odometry`: ``nav_msgs/Odometry`` -> :class:`~attendant.types.Odometry`.
- :func:`read_transforms`: ``tf2_msgs/TFMessage`` -> :class:`Transform2D` (one per transform).
- :func:`read_people`: ``leg_tracker/msg/Person`` ground truth -> :class:`PersonPosition`
  (no header: the bag time is the stamp).
- :func:`read_messages`: any topics, as deserialised ROS messages with their bag time.

A zipped bag (``NAME.bag.zip``) is unzipped once into a cache directory outside the
project (``$XDG_CACHE_HOME/attendant/bags``, default ``~/.cache/attendant/bags``).
A missing topic raises :class:`~attendant.errors.AttendantError` listing the bag's
topics; an unreadable file raises :class:`~attendant.errors.InputFileError`.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from attendant.errors import AttendantError, InputFileError
from attendant.types import FloatArray, LaserScan, Odometry, Pose2D, Twist2D


@dataclass(frozen=True, eq=False)
class PoseArrayMessage:
    """A ``geometry_msgs/PoseArray`` reduced to the plane.

    ``bag_stamp_s`` is when the message was recorded, ``header_stamp_s`` its header
    stamp (zero in the leg_tracker label bags); ``positions_xy_m`` has shape ``(N, 2)``.
    """

    bag_stamp_s: float
    header_stamp_s: float
    frame_id: str
    positions_xy_m: FloatArray


@dataclass(frozen=True, eq=False)
class LabelledScan:
    """A scan with the labelled positions ``(N, 2)`` (scanner frame) that precede it in the bag.

    ``stamp_ns``: the scan's exact header stamp (ns), as ``attendant detect`` writes it.
    ``labelled``: a label message came for this scan (it may list no position: no legs).
    """

    scan: LaserScan
    labels_xy_m: FloatArray
    stamp_ns: int = 0
    labelled: bool = False


@dataclass(frozen=True)
class Transform2D:
    """One ``geometry_msgs/TransformStamped`` projected on the plane: ``child`` in ``parent``."""

    stamp_s: float
    parent_frame: str
    child_frame: str
    pose: Pose2D
    z_m: float


@dataclass(frozen=True)
class PersonPosition:
    """One annotated person position (``leg_tracker/msg/Person``), stamped with the bag time."""

    stamp_s: float
    person_id: int
    x_m: float
    y_m: float


def _cache_root() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "attendant" / "bags"


def unzip_bag(path: Path) -> Path:
    """Unzip ``path`` (a ``.zip`` holding one bag) into the cache, once; return the bag's path.

    The cache entry is keyed by the archive's name, size and modification time, and
    is written through a temporary directory renamed into place.
    """
    try:
        stat = path.stat()
        archive = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise InputFileError(path, f"cannot open the zip archive: {exc}") from None
    with archive:
        members = [m for m in archive.infolist() if not m.is_dir() and not m.filename.startswith("__MACOSX")]
        if not members:
            raise InputFileError(path, "the zip archive holds no file")
        target = _cache_root() / f"{path.name}-{stat.st_size}-{stat.st_mtime_ns}"
        if not target.is_dir():
            target.parent.mkdir(parents=True, exist_ok=True)
            staging = Path(tempfile.mkdtemp(prefix=".unzip-", dir=target.parent))
            try:
                for member in members:
                    name = Path(member.filename).name
                    with archive.open(member) as src, open(staging / name, "wb") as dst:
                        shutil.copyfileobj(src, dst)
                os.replace(staging, target)
            except OSError as exc:
                shutil.rmtree(staging, ignore_errors=True)
                if not target.is_dir():
                    raise InputFileError(path, f"cannot unzip: {exc}") from None
            except zipfile.BadZipFile as exc:
                shutil.rmtree(staging, ignore_errors=True)
                raise InputFileError(path, f"corrupt zip archive: {exc}") from None
            finally:
                shutil.rmtree(staging, ignore_errors=True)
    bags = sorted(p for p in target.iterdir() if p.suffix in (".bag", ".mcap", ".db3") or p.is_dir())
    if len(bags) == 1:
        return bags[0]
    return target


def _resolve(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if not p.exists():
        raise InputFileError(p, "no such file or directory")
    if p.is_file() and p.name.endswith(".zip"):
        return unzip_bag(p)
    return p


@contextmanager
def _open_reader(path: str | os.PathLike[str]) -> Iterator[Any]:
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    resolved = _resolve(path)
    try:
        reader = AnyReader([resolved], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError, IndexError) as exc:
        raise InputFileError(path, f"not a readable ROS bag: {exc}") from None
    try:
        yield reader
    finally:
        reader.close()


def bag_topics(path: str | os.PathLike[str]) -> dict[str, str]:
    """The topics of the bag at ``path`` and their message types, e.g. ``{"/scan": "sensor_msgs/msg/LaserScan"}``."""
    with _open_reader(path) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


def read_messages(
    path: str | os.PathLike[str], topics: Sequence[str], types: Mapping[str, str] | None = None
) -> Iterator[tuple[str, int, Any]]:
    """Yield ``(topic, bag_time_ns, deserialised message)`` for ``topics`` in bag-time order.

    ``types`` maps a topic to the message type it must carry (``sensor_msgs/msg/LaserScan``).
    Raises :class:`~attendant.errors.AttendantError` listing the bag's topics when one
    of ``topics`` is missing or carries another type.
    """
    from rosbags.highlevel import AnyReaderError

    with _open_reader(path) as reader:
        available = {c.topic for c in reader.connections}
        missing = [t for t in topics if t not in available]
        listing = ", ".join(f"{c.topic} ({c.msgtype})" for c in sorted(reader.connections, key=lambda c: c.topic))
        if missing:
            raise AttendantError(f"{path}: no topic {', '.join(missing)} in the bag; it has: {listing or 'no topics'}")
        connections = [c for c in reader.connections if c.topic in topics]
        for c in connections:
            wanted = (types or {}).get(c.topic)
            if wanted is not None and c.msgtype != wanted:
                raise AttendantError(
                    f"{path}: topic {c.topic} carries {c.msgtype}, not {wanted}; the bag has: {listing}"
                )
        try:
            for connection, bag_ns, raw in reader.messages(connections=connections):
                yield connection.topic, int(bag_ns), reader.deserialize(raw, connection.msgtype)
        except (AnyReaderError, ValueError, KeyError, IndexError, EOFError, OSError) as exc:
            raise InputFileError(path, f"corrupt message data: {exc}", field=",".join(topics)) from None


def _stamp_s(stamp: Any) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


LASER_SCAN = "sensor_msgs/msg/LaserScan"


def scan_from_ros(msg: Any) -> LaserScan:
    """A ``sensor_msgs/LaserScan`` message as a :class:`LaserScan` (ranges kept raw, ``float64``)."""
    return LaserScan(
        stamp_s=_stamp_s(msg.header.stamp),
        frame_id=str(msg.header.frame_id),
        angle_min_rad=float(msg.angle_min),
        angle_increment_rad=float(msg.angle_increment),
        range_min_m=float(msg.range_min),
        range_max_m=float(msg.range_max),
        ranges_m=np.asarray(msg.ranges, dtype=np.float64).reshape(-1),
        angle_max_rad=float(msg.angle_max),
    )


def read_scans(path: str | os.PathLike[str], topic: str) -> Iterator[LaserScan]:
    """Every ``sensor_msgs/LaserScan`` on ``topic``, in bag order; ``stamp_s`` from the header."""
    for _, _, msg in read_messages(path, [topic], {topic: LASER_SCAN}):
        yield scan_from_ros(msg)


def read_scan_stamps_ns(path: str | os.PathLike[str], topic: str) -> Iterator[tuple[int, LaserScan]]:
    """Like :func:`read_scans`, with each scan's exact header stamp in integer nanoseconds."""
    for _, _, msg in read_messages(path, [topic], {topic: LASER_SCAN}):
        yield _stamp_ns(msg.header.stamp), scan_from_ros(msg)


def _positions_xy(msg: Any) -> FloatArray:
    poses = list(msg.poses)
    out = np.empty((len(poses), 2), dtype=np.float64)
    for i, pose in enumerate(poses):
        out[i, 0] = pose.position.x
        out[i, 1] = pose.position.y
    return out


def read_pose_arrays(path: str | os.PathLike[str], topic: str) -> Iterator[PoseArrayMessage]:
    """Every ``geometry_msgs/PoseArray`` on ``topic`` with its bag time."""
    for _, bag_ns, msg in read_messages(path, [topic], {topic: "geometry_msgs/msg/PoseArray"}):
        yield PoseArrayMessage(
            bag_stamp_s=bag_ns * 1e-9,
            header_stamp_s=_stamp_s(msg.header.stamp),
            frame_id=str(msg.header.frame_id),
            positions_xy_m=_positions_xy(msg),
        )


def read_labelled_scans(
    path: str | os.PathLike[str], scan_topic: str, label_topic: str = "/leg_cluster_positions"
) -> Iterator[LabelledScan]:
    """Scans on ``scan_topic`` paired with the latest ``label_topic`` PoseArray before each, in bag time.

    A label message labels the next scan only; a scan with no label message since the
    previous scan is yielded with no labels (shape ``(0, 2)``).
    """
    pending: FloatArray | None = None
    expect = {scan_topic: LASER_SCAN, label_topic: "geometry_msgs/msg/PoseArray"}
    for topic, _, msg in read_messages(path, [scan_topic, label_topic], expect):
        if topic == label_topic:
            pending = _positions_xy(msg)
        else:
            labelled = pending is not None
            labels = pending if pending is not None else np.zeros((0, 2), dtype=np.float64)
            pending = None
            yield LabelledScan(
                scan=scan_from_ros(msg), labels_xy_m=labels, stamp_ns=_stamp_ns(msg.header.stamp), labelled=labelled
            )


def _yaw_from_quaternion(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_odometry(path: str | os.PathLike[str], topic: str) -> Iterator[Odometry]:
    """Every ``nav_msgs/Odometry`` on ``topic``: planar pose (yaw from the quaternion) and body twist."""
    for _, _, msg in read_messages(path, [topic], {topic: "nav_msgs/msg/Odometry"}):
        p = msg.pose.pose
        t = msg.twist.twist
        yield Odometry(
            stamp_s=_stamp_s(msg.header.stamp),
            pose=Pose2D(float(p.position.x), float(p.position.y), _yaw_from_quaternion(p.orientation)),
            twist=Twist2D(float(t.linear.x), float(t.linear.y), float(t.angular.z)),
        )


def read_transforms(path: str | os.PathLike[str], topic: str = "/tf") -> Iterator[Transform2D]:
    """Every transform in the ``tf2_msgs/TFMessage`` messages on ``topic``, projected on the plane."""
    for _, _, msg in read_messages(path, [topic], {topic: "tf2_msgs/msg/TFMessage"}):
        for tf in msg.transforms:
            tr = tf.transform.translation
            yield Transform2D(
                stamp_s=_stamp_s(tf.header.stamp),
                parent_frame=str(tf.header.frame_id).lstrip("/"),
                child_frame=str(tf.child_frame_id).lstrip("/"),
                pose=Pose2D(float(tr.x), float(tr.y), _yaw_from_quaternion(tf.transform.rotation)),
                z_m=float(tr.z),
            )


def read_people(path: str | os.PathLike[str], topic: str = "/ground_truth_people_tracks") -> Iterator[PersonPosition]:
    """Every ``leg_tracker/msg/Person`` on ``topic``; the bag time is the stamp (the message has no header)."""
    for _, bag_ns, msg in read_messages(path, [topic], {topic: "leg_tracker/msg/Person"}):
        yield PersonPosition(
            stamp_s=bag_ns * 1e-9,
            person_id=int(msg.id),
            x_m=float(msg.pose.position.x),
            y_m=float(msg.pose.position.y),
        )
