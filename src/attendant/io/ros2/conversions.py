"""Pure conversions between the package's types and ROS 2 messages.

Every ``*_to_ros`` function takes a :class:`MessageFamily`, the implementation of the
ROS 2 messages to build: Cyclone IDL structs for the wire
(:func:`attendant.io.ros2.msgs.idl_family`) or ``rosbags`` message objects for bags
(:func:`rosbags_family`). Both serialise to the same CDR bytes. Every ``*_from_ros``
function reads the fields by name, so it accepts either.

Frames: odometry is ``odom`` -> ``base_link``; tracks, goals and the map are in ``map``;
planar poses lie at ``z = 0`` with a yaw-only quaternion. Messages that cannot be
converted (non-finite fields, inconsistent sizes, unknown state names) raise
:class:`ValueError` naming the message and field.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, HumanState, LaserScan, Odometry, Pose2D, Track, Twist2D
from attendant.world.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

MAP_FREE_MAX = 19
"""Largest ROS occupancy value (0-100) read as free (``map_server``'s free_thresh 0.196)."""
MAP_OCCUPIED_MIN = 65
"""Smallest ROS occupancy value read as occupied (``map_server``'s occupied_thresh 0.65)."""


@dataclass(frozen=True)
class MessageFamily:
    """One implementation of the ROS 2 messages: constructors and array adapters.

    Attributes:
        name: a label for messages (``"cyclonedds"``, ``"rosbags"``).
        types: constructor per ROS type name (``"sensor_msgs/msg/LaserScan"``), called with
            every field as a keyword.
        float32_seq: builds a ``sequence<float32>`` field from an array ``(N,)``.
        float64_array: builds a fixed ``float64[N]`` field from an array ``(N,)``.
        int8_seq: builds a ``sequence<int8>`` field from an ``int8`` array ``(N,)``.
    """

    name: str
    types: Mapping[str, Callable[..., Any]]
    float32_seq: Callable[[FloatArray], Any]
    float64_array: Callable[[FloatArray], Any]
    int8_seq: Callable[[NDArray[np.int8]], Any]

    def make(self, ros_type: str, **fields: Any) -> Any:
        """A message of ``ros_type`` with ``fields``; KeyError if the family lacks the type."""
        return self.types[ros_type](**fields)


def rosbags_family(store_name: str = "ros2_humble") -> MessageFamily:
    """The ``rosbags`` message classes of typestore ``store_name`` (``ros2_humble``, ``ros2_jazzy``)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores(store_name))
    return MessageFamily(
        name="rosbags",
        types=store.types,
        float32_seq=lambda a: np.asarray(a, dtype=np.float32),
        float64_array=lambda a: np.asarray(a, dtype=np.float64),
        int8_seq=lambda a: np.asarray(a, dtype=np.int8),
    )


@dataclass(frozen=True)
class FrameTransform:
    """A planar transform: ``child_frame`` posed at ``pose`` (and height ``z_m``) in ``parent_frame``."""

    stamp_s: float
    parent_frame: str
    child_frame: str
    pose: Pose2D
    z_m: float = 0.0


def _finite(value: float, message: str, name: str) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{message} field '{name}' is not finite ({v})")
    return v


# --- time and header -------------------------------------------------------------------


def time_to_ros(stamp_s: float, family: MessageFamily) -> Any:
    """``builtin_interfaces/Time`` of ``stamp_s`` (s), rounded to the nanosecond."""
    total_ns = round(stamp_s * 1e9)
    sec, nanosec = divmod(total_ns, 1_000_000_000)
    return family.make("builtin_interfaces/msg/Time", sec=int(sec), nanosec=int(nanosec))


def time_from_ros(msg: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return float(msg.sec) + float(msg.nanosec) * 1e-9


def header_to_ros(stamp_s: float, frame_id: str, family: MessageFamily) -> Any:
    """``std_msgs/Header``."""
    return family.make("std_msgs/msg/Header", stamp=time_to_ros(stamp_s, family), frame_id=frame_id)


def clock_to_ros(stamp_s: float, family: MessageFamily) -> Any:
    """``rosgraph_msgs/Clock`` at ``stamp_s``."""
    return family.make("rosgraph_msgs/msg/Clock", clock=time_to_ros(stamp_s, family))


def string_to_ros(text: str, family: MessageFamily) -> Any:
    """``std_msgs/String``."""
    return family.make("std_msgs/msg/String", data=text)


# --- geometry --------------------------------------------------------------------------


def yaw_to_quaternion(yaw_rad: float, family: MessageFamily) -> Any:
    """``geometry_msgs/Quaternion`` of a rotation by ``yaw_rad`` about +z."""
    half = 0.5 * yaw_rad
    return family.make("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=math.sin(half), w=math.cos(half))


def yaw_from_quaternion(msg: Any) -> float:
    """Yaw (rad) of a ``geometry_msgs/Quaternion`` (its rotation projected on the plane)."""
    x, y, z, w = (_finite(getattr(msg, k), "Quaternion", k) for k in ("x", "y", "z", "w"))
    if x == y == z == w == 0.0:
        raise ValueError("Quaternion is all zeros")
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def pose2d_to_ros(pose: Pose2D, family: MessageFamily, z_m: float = 0.0) -> Any:
    """``geometry_msgs/Pose`` of a planar pose at height ``z_m``."""
    point = family.make("geometry_msgs/msg/Point", x=pose.x_m, y=pose.y_m, z=z_m)
    return family.make("geometry_msgs/msg/Pose", position=point, orientation=yaw_to_quaternion(pose.yaw_rad, family))


def pose2d_from_ros(msg: Any) -> Pose2D:
    """The planar part of a ``geometry_msgs/Pose``."""
    return Pose2D(
        _finite(msg.position.x, "Pose", "position.x"),
        _finite(msg.position.y, "Pose", "position.y"),
        yaw_from_quaternion(msg.orientation),
    )


def pose_stamped_to_ros(pose: Pose2D, stamp_s: float, frame_id: str, family: MessageFamily) -> Any:
    """``geometry_msgs/PoseStamped``."""
    return family.make(
        "geometry_msgs/msg/PoseStamped",
        header=header_to_ros(stamp_s, frame_id, family),
        pose=pose2d_to_ros(pose, family),
    )


def pose_stamped_from_ros(msg: Any) -> Pose2D:
    """The planar pose of a ``geometry_msgs/PoseStamped`` (its frame is ``msg.header.frame_id``)."""
    return pose2d_from_ros(msg.pose)


_COV_INDEX = (0, 1, 5)
"""Rows/columns of x, y and yaw in ROS's 6x6 pose covariance (x, y, z, roll, pitch, yaw)."""


def pose_with_covariance_stamped_to_ros(
    pose: Pose2D, covariance: FloatArray | None, stamp_s: float, frame_id: str, family: MessageFamily
) -> Any:
    """``geometry_msgs/PoseWithCovarianceStamped``; ``covariance`` ``(3, 3)`` over x, y, yaw (None: zeros)."""
    cov6 = np.zeros((6, 6))
    if covariance is not None:
        cov6[np.ix_(_COV_INDEX, _COV_INDEX)] = np.asarray(covariance, dtype=np.float64).reshape(3, 3)
    return family.make(
        "geometry_msgs/msg/PoseWithCovarianceStamped",
        header=header_to_ros(stamp_s, frame_id, family),
        pose=family.make(
            "geometry_msgs/msg/PoseWithCovariance",
            pose=pose2d_to_ros(pose, family),
            covariance=family.float64_array(cov6.reshape(-1)),
        ),
    )


def pose_with_covariance_stamped_from_ros(msg: Any) -> tuple[Pose2D, FloatArray]:
    """The planar pose and its ``(3, 3)`` covariance over x, y, yaw of a ``geometry_msgs/PoseWithCovarianceStamped``.

    Raises:
        ValueError: a non-finite field, or a covariance that is not 36 values.
    """
    cov = np.asarray(msg.pose.covariance, dtype=np.float64).reshape(-1)
    if cov.size != 36 or not np.all(np.isfinite(cov)):
        raise ValueError("PoseWithCovarianceStamped field 'pose.covariance' must be 36 finite values")
    return pose2d_from_ros(msg.pose.pose), cov.reshape(6, 6)[np.ix_(_COV_INDEX, _COV_INDEX)].copy()


def twist_to_ros(twist: Twist2D, family: MessageFamily) -> Any:
    """``geometry_msgs/Twist`` of a planar base velocity."""
    linear = family.make("geometry_msgs/msg/Vector3", x=twist.vx_mps, y=twist.vy_mps, z=0.0)
    angular = family.make("geometry_msgs/msg/Vector3", x=0.0, y=0.0, z=twist.wz_radps)
    return family.make("geometry_msgs/msg/Twist", linear=linear, angular=angular)


def twist_from_ros(msg: Any) -> Twist2D:
    """The planar part of a ``geometry_msgs/Twist``; ValueError if it is not finite."""
    return Twist2D(
        _finite(msg.linear.x, "Twist", "linear.x"),
        _finite(msg.linear.y, "Twist", "linear.y"),
        _finite(msg.angular.z, "Twist", "angular.z"),
    )


def transform_to_ros(tf: FrameTransform, family: MessageFamily) -> Any:
    """``geometry_msgs/TransformStamped``."""
    translation = family.make("geometry_msgs/msg/Vector3", x=tf.pose.x_m, y=tf.pose.y_m, z=tf.z_m)
    transform = family.make(
        "geometry_msgs/msg/Transform", translation=translation, rotation=yaw_to_quaternion(tf.pose.yaw_rad, family)
    )
    return family.make(
        "geometry_msgs/msg/TransformStamped",
        header=header_to_ros(tf.stamp_s, tf.parent_frame, family),
        child_frame_id=tf.child_frame,
        transform=transform,
    )


def transform_from_ros(msg: Any) -> FrameTransform:
    """The planar part of a ``geometry_msgs/TransformStamped``."""
    t = msg.transform.translation
    return FrameTransform(
        stamp_s=time_from_ros(msg.header.stamp),
        parent_frame=str(msg.header.frame_id),
        child_frame=str(msg.child_frame_id),
        pose=Pose2D(
            _finite(t.x, "TransformStamped", "transform.translation.x"),
            _finite(t.y, "TransformStamped", "transform.translation.y"),
            yaw_from_quaternion(msg.transform.rotation),
        ),
        z_m=_finite(t.z, "TransformStamped", "transform.translation.z"),
    )


def tf_message_to_ros(transforms: Sequence[FrameTransform], family: MessageFamily) -> Any:
    """``tf2_msgs/TFMessage`` of ``transforms``."""
    return family.make("tf2_msgs/msg/TFMessage", transforms=[transform_to_ros(t, family) for t in transforms])


def tf_message_from_ros(msg: Any) -> list[FrameTransform]:
    """The transforms of a ``tf2_msgs/TFMessage``."""
    return [transform_from_ros(t) for t in msg.transforms]


# --- sensors and odometry --------------------------------------------------------------


def laser_scan_to_ros(scan: LaserScan, family: MessageFamily, scan_time_s: float = 0.0) -> Any:
    """``sensor_msgs/LaserScan`` of ``scan`` (ranges as float32; no intensities).

    ``angle_max`` is the angle of the last beam; ``scan_time_s`` is the sweep period (s).
    """
    n = scan.num_beams
    return family.make(
        "sensor_msgs/msg/LaserScan",
        header=header_to_ros(scan.stamp_s, scan.frame_id, family),
        angle_min=scan.angle_min_rad,
        angle_max=scan.angle_min_rad + (n - 1) * scan.angle_increment_rad,
        angle_increment=scan.angle_increment_rad,
        time_increment=0.0,
        scan_time=scan_time_s,
        range_min=scan.range_min_m,
        range_max=scan.range_max_m,
        ranges=family.float32_seq(scan.ranges_m),
        intensities=family.float32_seq(np.zeros(0)),
    )


def laser_scan_from_ros(
    msg: Any, mount: Pose2D | None = None, height_m: float | None = None, max_beams: int = 10_000
) -> LaserScan:
    """A :class:`LaserScan` from ``sensor_msgs/LaserScan``; ``mount``/``height_m`` come from TF.

    Raises:
        ValueError: non-finite or zero angle increment, non-finite limits, or more than
            ``max_beams`` ranges.
    """
    n = len(msg.ranges)
    if n > max_beams:
        raise ValueError(f"LaserScan field 'ranges' has {n} beams, more than the limit {max_beams}")
    inc = _finite(msg.angle_increment, "LaserScan", "angle_increment")
    if inc == 0.0:
        raise ValueError("LaserScan field 'angle_increment' is zero")
    return LaserScan(
        stamp_s=time_from_ros(msg.header.stamp),
        frame_id=str(msg.header.frame_id),
        angle_min_rad=_finite(msg.angle_min, "LaserScan", "angle_min"),
        angle_increment_rad=inc,
        range_min_m=_finite(msg.range_min, "LaserScan", "range_min"),
        range_max_m=_finite(msg.range_max, "LaserScan", "range_max"),
        ranges_m=np.asarray(msg.ranges, dtype=np.float64).reshape(n),
        mount=mount,
        height_m=height_m,
        angle_max_rad=float(msg.angle_max) if math.isfinite(msg.angle_max) else None,
    )


def odometry_to_ros(
    odom: Odometry, family: MessageFamily, frame_id: str = "odom", child_frame_id: str = "base_link"
) -> Any:
    """``nav_msgs/Odometry``: pose in ``frame_id``, twist in ``child_frame_id``; covariances zero."""
    zeros = family.float64_array(np.zeros(36))
    return family.make(
        "nav_msgs/msg/Odometry",
        header=header_to_ros(odom.stamp_s, frame_id, family),
        child_frame_id=child_frame_id,
        pose=family.make(
            "geometry_msgs/msg/PoseWithCovariance", pose=pose2d_to_ros(odom.pose, family), covariance=zeros
        ),
        twist=family.make(
            "geometry_msgs/msg/TwistWithCovariance", twist=twist_to_ros(odom.twist, family), covariance=zeros
        ),
    )


def odometry_from_ros(msg: Any) -> Odometry:
    """An :class:`Odometry` from ``nav_msgs/Odometry``."""
    return Odometry(
        stamp_s=time_from_ros(msg.header.stamp),
        pose=pose2d_from_ros(msg.pose.pose),
        twist=twist_from_ros(msg.twist.twist),
    )


# --- map -------------------------------------------------------------------------------


def occupancy_grid_to_ros(grid: OccupancyGrid, stamp_s: float, family: MessageFamily) -> Any:
    """``nav_msgs/OccupancyGrid`` (row-major from cell ``[0, 0]``, the same order as ``grid.data``)."""
    info = family.make(
        "nav_msgs/msg/MapMetaData",
        map_load_time=time_to_ros(stamp_s, family),
        resolution=grid.resolution_m,
        width=grid.width,
        height=grid.height,
        origin=pose2d_to_ros(grid.origin, family),
    )
    return family.make(
        "nav_msgs/msg/OccupancyGrid",
        header=header_to_ros(stamp_s, grid.frame_id, family),
        info=info,
        data=family.int8_seq(np.ascontiguousarray(grid.data, dtype=np.int8).reshape(-1)),
    )


def occupancy_grid_from_ros(msg: Any, max_cells: int = 100_000_000) -> OccupancyGrid:
    """An :class:`OccupancyGrid` from ``nav_msgs/OccupancyGrid``.

    Values are made trinary as ``map_server`` does: negative unknown, ``<= 19`` free,
    ``>= 65`` occupied, in between unknown.

    Raises:
        ValueError: size mismatch, too many cells, bad resolution or a rotated origin.
    """
    width, height = int(msg.info.width), int(msg.info.height)
    if width * height > max_cells:
        raise ValueError(f"OccupancyGrid has {width}x{height} cells, more than the limit {max_cells}")
    raw = np.asarray(msg.data, dtype=np.int8)
    if raw.size != width * height:
        raise ValueError(f"OccupancyGrid field 'data' has {raw.size} cells, expected width*height = {width * height}")
    values = raw.reshape(height, width)
    data = np.full(values.shape, UNKNOWN, dtype=np.int8)
    data[(values >= 0) & (values <= MAP_FREE_MAX)] = FREE
    data[values >= MAP_OCCUPIED_MIN] = OCCUPIED
    return OccupancyGrid(
        data=data,
        resolution_m=_finite(msg.info.resolution, "OccupancyGrid", "info.resolution"),
        origin=pose2d_from_ros(msg.info.origin),
        frame_id=str(msg.header.frame_id) or "map",
    )


# --- people and state ------------------------------------------------------------------


def tracks_to_ros(tracks: Sequence[Track], stamp_s: float, frame_id: str, family: MessageFamily) -> Any:
    """``geometry_msgs/PoseArray`` of the tracks' positions and body yaws, in track order."""
    return family.make(
        "geometry_msgs/msg/PoseArray",
        header=header_to_ros(stamp_s, frame_id, family),
        poses=[pose2d_to_ros(t.pose, family) for t in tracks],
    )


def poses_to_ros(poses: Sequence[Pose2D], stamp_s: float, frame_id: str, family: MessageFamily) -> Any:
    """``geometry_msgs/PoseArray`` of planar poses."""
    return family.make(
        "geometry_msgs/msg/PoseArray",
        header=header_to_ros(stamp_s, frame_id, family),
        poses=[pose2d_to_ros(p, family) for p in poses],
    )


def poses_from_ros(msg: Any) -> list[Pose2D]:
    """The planar poses of a ``geometry_msgs/PoseArray``."""
    return [pose2d_from_ros(p) for p in msg.poses]


def human_state_to_ros(state: HumanState, family: MessageFamily) -> Any:
    """``std_msgs/String`` holding the state's name (``"walking"``, ``"sitting"`` ...)."""
    return string_to_ros(state.value, family)


def human_state_from_ros(msg: Any) -> HumanState:
    """The :class:`HumanState` named by a ``std_msgs/String``."""
    try:
        return HumanState(str(msg.data))
    except ValueError:
        names = ", ".join(s.value for s in HumanState)
        raise ValueError(f"String field 'data' is {msg.data!r}, not a human state ({names})") from None
