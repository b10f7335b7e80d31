"""Fast CDR (XCDR1, little-endian) for the per-frame sensor messages.

Cyclone DDS's Python serializer walks a message field by field: about 100 us to write
and 80 us to read a 1081-beam ``sensor_msgs/LaserScan``, 90 us to write a
``nav_msgs/Odometry`` (its two covariances are 72 separate doubles) and 28 us for a
``geometry_msgs/Twist``. These functions do
the same with a few ``struct`` calls and one copy of each array, byte for byte the
encoding Cyclone and ``rosbags`` produce (``tests/io/test_ros2_msgs.py``):

- encapsulation header ``00 01 00 00`` (CDR, little-endian), then the fields with
  each primitive aligned to its size (at most 8) counted from the end of the header;
- ``string``: ``uint32`` length including the terminating NUL, the UTF-8 bytes, NUL;
- ``sequence<T>``: ``uint32`` count, then the elements.

Decoders take the bytes as received (a DDS payload may be zero-padded to a multiple of
4) and raise :class:`ValueError` for bytes that are truncated, claim more elements than
they hold, or are not little-endian XCDR1 (the caller then falls back to Cyclone's
generic decoder, which handles big-endian and XCDR2).
"""

from __future__ import annotations

import array
import struct
import sys
from dataclasses import dataclass
from typing import Any

CDR_LE_HEADER = b"\x00\x01\x00\x00"
"""Encapsulation header of plain CDR, little-endian (what ROS 2 and Cyclone send)."""

NATIVE_LITTLE_ENDIAN = sys.byteorder == "little"
"""Arrays are copied as raw bytes, which is only right on a little-endian host."""

_HEADER_TIME = struct.Struct("<iI")
_U32 = struct.Struct("<I")
_SCAN_LIMITS = struct.Struct("<7f")
_ODOM_BODY = struct.Struct("<85d")
_TWIST = struct.Struct("<6d")
"""Pose (7), pose covariance (36), twist (6), twist covariance (36): 85 doubles."""


def _pad(pos: int, size: int) -> int:
    """Bytes of padding before a primitive of ``size`` bytes at absolute offset ``pos`` (header of 4 bytes first)."""
    return -(pos - 4) % size


@dataclass(frozen=True)
class ScanFields:
    """The fields of a ``sensor_msgs/LaserScan`` as read from CDR (ranges and intensities as float32 arrays)."""

    sec: int
    nanosec: int
    frame_id: str
    limits: tuple[float, ...]
    """angle_min, angle_max, angle_increment, time_increment, scan_time, range_min, range_max."""
    ranges: array.array[float]
    intensities: array.array[float]


@dataclass(frozen=True)
class OdometryFields:
    """The fields of a ``nav_msgs/Odometry`` as read from CDR (``values``: the 85 doubles after the frame names)."""

    sec: int
    nanosec: int
    frame_id: str
    child_frame_id: str
    values: tuple[float, ...]


class _Writer:
    """Appends aligned little-endian fields to a byte buffer that starts with the encapsulation header."""

    def __init__(self) -> None:
        self.buf = bytearray(CDR_LE_HEADER)

    def align(self, size: int) -> None:
        self.buf += b"\x00" * _pad(len(self.buf), size)

    def string(self, text: str) -> None:
        data = text.encode("utf-8")
        self.align(4)
        self.buf += _U32.pack(len(data) + 1)
        self.buf += data
        self.buf += b"\x00"

    def float32_seq(self, values: Any) -> None:
        data = _float32_bytes(values)
        self.align(4)
        self.buf += _U32.pack(len(data) // 4)
        self.buf += data


def _float32_bytes(values: Any) -> bytes:
    if isinstance(values, array.array) and values.typecode == "f" and NATIVE_LITTLE_ENDIAN:
        return values.tobytes()
    return array.array("f", values).tobytes() if NATIVE_LITTLE_ENDIAN else struct.pack(f"<{len(values)}f", *values)


class _Reader:
    """Reads aligned little-endian fields from CDR bytes, checking every length against the data."""

    def __init__(self, data: bytes | bytearray | memoryview) -> None:
        self.data = memoryview(data).cast("B")
        if len(self.data) < 4 or self.data[0] != 0 or self.data[1] != 1:
            raise ValueError("not little-endian XCDR1 (encapsulation header is not 00 01)")
        self.pos = 4

    def _take(self, size: int, align: int) -> int:
        start = self.pos + _pad(self.pos, align)
        end = start + size
        if end > len(self.data):
            raise ValueError(f"CDR data truncated: need {end} bytes, have {len(self.data)}")
        self.pos = end
        return start

    def unpack(self, fmt: struct.Struct, align: int) -> tuple[Any, ...]:
        return fmt.unpack_from(self.data, self._take(fmt.size, align))

    def count(self, item_size: int) -> int:
        (n,) = _U32.unpack_from(self.data, self._take(4, 4))
        if n * item_size > len(self.data) - self.pos:
            raise ValueError(f"CDR sequence claims {n} elements, more than the {len(self.data) - self.pos} bytes left")
        return int(n)

    def string(self) -> str:
        n = self.count(1)
        start = self._take(n, 1)
        if n == 0:
            return ""
        if self.data[start + n - 1] != 0:
            raise ValueError("CDR string is not NUL-terminated")
        return bytes(self.data[start : start + n - 1]).decode("utf-8")

    def float32_seq(self) -> array.array[float]:
        n = self.count(4)
        start = self._take(4 * n, 4)
        out = array.array("f")
        out.frombytes(self.data[start : start + 4 * n])
        if not NATIVE_LITTLE_ENDIAN:
            out.byteswap()
        return out


def encode_laser_scan(
    sec: int, nanosec: int, frame_id: str, limits: tuple[float, ...], ranges: Any, intensities: Any
) -> bytes:
    """CDR of a ``sensor_msgs/LaserScan``; ``limits`` as in :class:`ScanFields`; arrays of float32 ``(N,)``."""
    w = _Writer()
    w.buf += _HEADER_TIME.pack(sec, nanosec)
    w.string(frame_id)
    w.align(4)
    w.buf += _SCAN_LIMITS.pack(*limits)
    w.float32_seq(ranges)
    w.float32_seq(intensities)
    return bytes(w.buf)


def decode_laser_scan(data: bytes | bytearray | memoryview) -> ScanFields:
    """The fields of a CDR ``sensor_msgs/LaserScan``; ValueError on malformed bytes."""
    r = _Reader(data)
    sec, nanosec = r.unpack(_HEADER_TIME, 4)
    frame_id = r.string()
    limits = r.unpack(_SCAN_LIMITS, 4)
    ranges = r.float32_seq()
    intensities = r.float32_seq()
    return ScanFields(int(sec), int(nanosec), frame_id, tuple(limits), ranges, intensities)


def encode_odometry(sec: int, nanosec: int, frame_id: str, child_frame_id: str, values: Any) -> bytes:
    """CDR of a ``nav_msgs/Odometry``; ``values``: the 85 doubles of :class:`OdometryFields`."""
    w = _Writer()
    w.buf += _HEADER_TIME.pack(sec, nanosec)
    w.string(frame_id)
    w.string(child_frame_id)
    w.align(8)
    w.buf += _ODOM_BODY.pack(*values)
    return bytes(w.buf)


def encode_twist(values: tuple[float, ...]) -> bytes:
    """CDR of a ``geometry_msgs/Twist``: ``values`` linear x, y, z then angular x, y, z."""
    return CDR_LE_HEADER + _TWIST.pack(*values)


def decode_odometry(data: bytes | bytearray | memoryview) -> OdometryFields:
    """The fields of a CDR ``nav_msgs/Odometry``; ValueError on malformed bytes."""
    r = _Reader(data)
    sec, nanosec = r.unpack(_HEADER_TIME, 4)
    frame_id = r.string()
    child = r.string()
    values = r.unpack(_ODOM_BODY, 8)
    return OdometryFields(int(sec), int(nanosec), frame_id, child, tuple(values))
