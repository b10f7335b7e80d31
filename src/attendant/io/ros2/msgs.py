# mypy: disable-error-code="type-arg, valid-type, assignment, arg-type"
# (cyclonedds IDL annotations such as ``sequence[float32]`` are typed by its own mypy plugin only.)
"""ROS 2 message types on the wire, as Cyclone DDS IDL structs.

Each struct mirrors the ROS 2 ``.msg`` definition field for field, with the DDS type
name ROS 2 uses (``sensor_msgs::msg::dds_::LaserScan_``), ``@final`` extensibility
(plain XCDR1 / CDR, as ``rmw_cyclonedds_cpp`` sends it) and no key fields, so the bytes
a :class:`cyclonedds.pub.DataWriter` sends are the bytes a ROS 2 node expects.

Sequence fields (``sequence[float32]``, ``sequence[int8]``) take ``list`` or
``array.array`` values, never numpy arrays; :mod:`attendant.io.ros2.conversions` builds
them. Topic names on the wire are ``rt/<topic>`` (:func:`attendant.io.ros2.names.dds_topic_name`).
"""

import array as pyarray
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float32, float64, int8, int32, sequence, uint32

from attendant.io.ros2 import cdr
from attendant.io.ros2.conversions import MessageFamily
from attendant.io.ros2.names import ros_type_name
from attendant.types import FloatArray

__all__ = [
    "MESSAGE_TYPES",
    "Clock",
    "Header",
    "LaserScan",
    "MapMetaData",
    "OccupancyGrid",
    "Odometry",
    "Point",
    "Pose",
    "PoseArray",
    "PoseStamped",
    "PoseWithCovariance",
    "PoseWithCovarianceStamped",
    "Quaternion",
    "String",
    "TFMessage",
    "Time",
    "Transform",
    "TransformStamped",
    "Twist",
    "TwistWithCovariance",
    "Vector3",
    "idl_family",
    "ros_type_of",
]


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces.msg.dds_.Time_"):
    """``builtin_interfaces/msg/Time``: seconds and nanoseconds since the epoch."""

    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Header(IdlStruct, typename="std_msgs.msg.dds_.Header_"):
    """``std_msgs/msg/Header``."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@final
@dataclass
class String(IdlStruct, typename="std_msgs.msg.dds_.String_"):
    """``std_msgs/msg/String``."""

    data: str = ""


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs.msg.dds_.Point_"):
    """``geometry_msgs/msg/Point`` (m)."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs.msg.dds_.Vector3_"):
    """``geometry_msgs/msg/Vector3``."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs.msg.dds_.Quaternion_"):
    """``geometry_msgs/msg/Quaternion`` (identity by default, as in ROS 2)."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename="geometry_msgs.msg.dds_.Pose_"):
    """``geometry_msgs/msg/Pose``."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@final
@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs.msg.dds_.PoseStamped_"):
    """``geometry_msgs/msg/PoseStamped``."""

    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@final
@dataclass
class PoseArray(IdlStruct, typename="geometry_msgs.msg.dds_.PoseArray_"):
    """``geometry_msgs/msg/PoseArray``."""

    header: Header = field(default_factory=Header)
    poses: sequence[Pose] = field(default_factory=list)


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs.msg.dds_.PoseWithCovariance_"):
    """``geometry_msgs/msg/PoseWithCovariance``: covariance is row-major 6x6 (x, y, z, rx, ry, rz)."""

    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@final
@dataclass
class PoseWithCovarianceStamped(IdlStruct, typename="geometry_msgs.msg.dds_.PoseWithCovarianceStamped_"):
    """``geometry_msgs/msg/PoseWithCovarianceStamped`` (``/initialpose`` from RViz, a localiser's estimate)."""

    header: Header = field(default_factory=Header)
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)


@final
@dataclass
class Twist(IdlStruct, typename="geometry_msgs.msg.dds_.Twist_"):
    """``geometry_msgs/msg/Twist`` (m/s, rad/s)."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)

    def serialize(self, buffer: Any = None, endianness: Any = None, use_version_2: bool | None = None) -> bytes:
        """CDR bytes (fast path for the default little-endian XCDR1: the command is on the latency path)."""
        if buffer is not None or endianness is not None or use_version_2:
            return super().serialize(buffer, endianness, use_version_2)
        a, b = self.linear, self.angular
        return cdr.encode_twist((a.x, a.y, a.z, b.x, b.y, b.z))


@final
@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs.msg.dds_.TwistWithCovariance_"):
    """``geometry_msgs/msg/TwistWithCovariance``."""

    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@final
@dataclass
class Transform(IdlStruct, typename="geometry_msgs.msg.dds_.Transform_"):
    """``geometry_msgs/msg/Transform``."""

    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@final
@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs.msg.dds_.TransformStamped_"):
    """``geometry_msgs/msg/TransformStamped``: ``child_frame_id`` expressed in ``header.frame_id``."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@final
@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs.msg.dds_.TFMessage_"):
    """``tf2_msgs/msg/TFMessage``."""

    transforms: sequence[TransformStamped] = field(default_factory=list)


@final
@dataclass
class Odometry(IdlStruct, typename="nav_msgs.msg.dds_.Odometry_"):
    """``nav_msgs/msg/Odometry``: pose in ``header.frame_id``, twist in ``child_frame_id``."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)

    def serialize(self, buffer: Any = None, endianness: Any = None, use_version_2: bool | None = None) -> bytes:
        """CDR bytes (:mod:`~attendant.io.ros2.cdr`'s fast path for the default little-endian XCDR1)."""
        if buffer is not None or endianness is not None or use_version_2:
            return super().serialize(buffer, endianness, use_version_2)
        p, t = self.pose, self.twist
        pose_cov: Any = p.covariance
        twist_cov: Any = t.covariance
        values = (
            p.pose.position.x,
            p.pose.position.y,
            p.pose.position.z,
            p.pose.orientation.x,
            p.pose.orientation.y,
            p.pose.orientation.z,
            p.pose.orientation.w,
            *pose_cov,
            t.twist.linear.x,
            t.twist.linear.y,
            t.twist.linear.z,
            t.twist.angular.x,
            t.twist.angular.y,
            t.twist.angular.z,
            *twist_cov,
        )
        h = self.header
        return cdr.encode_odometry(h.stamp.sec, h.stamp.nanosec, h.frame_id, self.child_frame_id, values)

    @classmethod
    def deserialize(cls, data: bytes, has_header: bool = True, use_version_2: bool | None = None) -> "Odometry":
        """From CDR bytes (fast path for little-endian XCDR1; Cyclone's decoder for the rest)."""
        if not has_header or use_version_2 is not None:
            return super().deserialize(data, has_header, use_version_2)
        try:
            f = cdr.decode_odometry(data)
        except ValueError:
            return super().deserialize(data)
        v = f.values
        return cls(
            header=Header(Time(f.sec, f.nanosec), f.frame_id),
            child_frame_id=f.child_frame_id,
            pose=PoseWithCovariance(Pose(Point(*v[0:3]), Quaternion(*v[3:7])), list(v[7:43])),
            twist=TwistWithCovariance(Twist(Vector3(*v[43:46]), Vector3(*v[46:49])), list(v[49:85])),
        )


@final
@dataclass
class MapMetaData(IdlStruct, typename="nav_msgs.msg.dds_.MapMetaData_"):
    """``nav_msgs/msg/MapMetaData``."""

    map_load_time: Time = field(default_factory=Time)
    resolution: float32 = 0.0
    width: uint32 = 0
    height: uint32 = 0
    origin: Pose = field(default_factory=Pose)


@final
@dataclass
class OccupancyGrid(IdlStruct, typename="nav_msgs.msg.dds_.OccupancyGrid_"):
    """``nav_msgs/msg/OccupancyGrid``: row-major from cell (0, 0) at ``info.origin``."""

    header: Header = field(default_factory=Header)
    info: MapMetaData = field(default_factory=MapMetaData)
    data: sequence[int8] = field(default_factory=list)


@final
@dataclass
class LaserScan(IdlStruct, typename="sensor_msgs.msg.dds_.LaserScan_"):
    """``sensor_msgs/msg/LaserScan`` (angles rad, ranges m, times s)."""

    header: Header = field(default_factory=Header)
    angle_min: float32 = 0.0
    angle_max: float32 = 0.0
    angle_increment: float32 = 0.0
    time_increment: float32 = 0.0
    scan_time: float32 = 0.0
    range_min: float32 = 0.0
    range_max: float32 = 0.0
    ranges: sequence[float32] = field(default_factory=list)
    intensities: sequence[float32] = field(default_factory=list)

    def serialize(self, buffer: Any = None, endianness: Any = None, use_version_2: bool | None = None) -> bytes:
        """CDR bytes (:mod:`~attendant.io.ros2.cdr`'s fast path for the default little-endian XCDR1)."""
        if buffer is not None or endianness is not None or use_version_2:
            return super().serialize(buffer, endianness, use_version_2)
        limits = (
            self.angle_min,
            self.angle_max,
            self.angle_increment,
            self.time_increment,
            self.scan_time,
            self.range_min,
            self.range_max,
        )
        h = self.header
        return cdr.encode_laser_scan(h.stamp.sec, h.stamp.nanosec, h.frame_id, limits, self.ranges, self.intensities)

    @classmethod
    def deserialize(cls, data: bytes, has_header: bool = True, use_version_2: bool | None = None) -> "LaserScan":
        """From CDR bytes (fast path for little-endian XCDR1; Cyclone's decoder for the rest).

        ``ranges`` and ``intensities`` come back as ``array.array("f")``.
        """
        if not has_header or use_version_2 is not None:
            return super().deserialize(data, has_header, use_version_2)
        try:
            f = cdr.decode_laser_scan(data)
        except ValueError:
            return super().deserialize(data)
        a_min, a_max, a_inc, t_inc, scan_time, r_min, r_max = f.limits
        return cls(
            header=Header(Time(f.sec, f.nanosec), f.frame_id),
            angle_min=a_min,
            angle_max=a_max,
            angle_increment=a_inc,
            time_increment=t_inc,
            scan_time=scan_time,
            range_min=r_min,
            range_max=r_max,
            ranges=f.ranges,
            intensities=f.intensities,
        )


@final
@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs.msg.dds_.Clock_"):
    """``rosgraph_msgs/msg/Clock`` (the ``/clock`` topic of simulated time)."""

    clock: Time = field(default_factory=Time)


MESSAGE_TYPES: tuple[type[IdlStruct], ...] = (
    Time,
    Header,
    String,
    Point,
    Vector3,
    Quaternion,
    Pose,
    PoseStamped,
    PoseArray,
    PoseWithCovariance,
    PoseWithCovarianceStamped,
    Twist,
    TwistWithCovariance,
    Transform,
    TransformStamped,
    TFMessage,
    Odometry,
    MapMetaData,
    OccupancyGrid,
    LaserScan,
    Clock,
)
"""Every IDL struct of this module."""


def ros_type_of(cls: type[IdlStruct]) -> str:
    """The ROS 2 type name of an IDL struct (``sensor_msgs/msg/LaserScan``)."""
    return ros_type_name(cls.__idl_typename__)


def _float32_seq(values: FloatArray) -> "pyarray.array[float]":
    out = pyarray.array("f")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float32).tobytes())
    return out


def _int8_seq(values: np.typing.NDArray[np.int8]) -> "pyarray.array[int]":
    out = pyarray.array("b")
    out.frombytes(np.ascontiguousarray(values, dtype=np.int8).tobytes())
    return out


def idl_family() -> MessageFamily:
    """The message family of this module, for :mod:`attendant.io.ros2.conversions`."""
    return MessageFamily(
        name="cyclonedds",
        types={ros_type_of(cls): cls for cls in MESSAGE_TYPES},
        float32_seq=_float32_seq,
        float64_array=lambda values: [float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)],
        int8_seq=_int8_seq,
    )
