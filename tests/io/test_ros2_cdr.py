"""The fast CDR path of LaserScan and Odometry: the same bytes as Cyclone's generic serializer, and safe on bad bytes."""

import struct

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from cyclonedds.idl._support import Endianness

from attendant.io.ros2 import cdr, msgs
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.node import _DESERIALIZE_ERRORS
from attendant.types import LaserScan, Odometry, Pose2D, Twist2D

FRAMES = ["", "a", "abc", "abcd", "front_waist", "ünï"]


def _scan_msg(frame: str, beams: int) -> msgs.LaserScan:
    ranges = np.linspace(0.1, 29.0, beams)
    if beams > 3:
        ranges[[0, 2]] = [np.nan, np.inf]
    scan = LaserScan(1765500000.987654321, frame, -2.356, 0.004363, 0.1, 30.0, ranges)
    msg = cv.laser_scan_to_ros(scan, msgs.idl_family(), 0.025)
    msg.intensities = msgs._float32_seq(np.arange(beams % 5, dtype=np.float32))
    return msg


def _odom_msg(frame: str) -> msgs.Odometry:
    msg = cv.odometry_to_ros(Odometry(12.5, Pose2D(1.5, -2.0, 2.9), Twist2D(0.4, -0.1, 0.2)), msgs.idl_family(), frame)
    msg.pose.covariance = [0.01 * i for i in range(36)]
    msg.twist.covariance = [-0.5 * i for i in range(36)]
    return msg


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("beams", [0, 1, 1081])
def test_fast_laser_scan_bytes_equal_the_generic_serializer(frame: str, beams: int) -> None:
    msg = _scan_msg(frame, beams)
    generic = msgs.LaserScan.__idl__.serialize(msg)
    assert msg.serialize() == generic
    back = msgs.LaserScan.deserialize(generic + b"\x00" * (-len(generic) % 4))  # padded, as DDS delivers it
    assert msgs.LaserScan.__idl__.serialize(back) == generic
    assert back.header.frame_id == frame and len(back.ranges) == beams
    assert np.array_equal(back.ranges, msgs.LaserScan.__idl__.deserialize(generic).ranges, equal_nan=True)


@pytest.mark.parametrize("frame", FRAMES)
def test_fast_odometry_bytes_equal_the_generic_serializer(frame: str) -> None:
    msg = _odom_msg(frame)
    generic = msgs.Odometry.__idl__.serialize(msg)
    assert msg.serialize() == generic
    back = msgs.Odometry.deserialize(generic)
    assert back == msgs.Odometry.__idl__.deserialize(generic)
    assert msgs.Odometry.__idl__.serialize(back) == generic
    assert back.child_frame_id == "base_link" and back.twist.covariance[35] == -17.5


def test_fast_twist_bytes_equal_the_generic_serializer() -> None:
    msg = cv.twist_to_ros(Twist2D(0.35, -0.125, 1.5e-3), msgs.idl_family())
    assert msg.serialize() == msgs.Twist.__idl__.serialize(msg)
    assert msgs.Twist.deserialize(msg.serialize()) == msg


def test_big_endian_samples_are_read_by_the_generic_decoder() -> None:
    scan, odom = _scan_msg("rear_shin", 10), _odom_msg("odom")
    for msg in (scan, odom):
        big = type(msg).__idl__.serialize(msg, endianness=Endianness.Big)
        assert big[:2] == b"\x00\x00"
        assert type(msg).deserialize(big).serialize() == msg.serialize()


def test_malformed_bytes_raise_what_the_node_drops() -> None:
    good = _scan_msg("front_shin", 1081).serialize()
    offset = 4 + 8 + 4 + len("front_shin") + 1
    offset += -(offset - 4) % 4 + 7 * 4  # the ranges count
    huge = good[:offset] + struct.pack("<I", 2**31) + good[offset + 4 :]
    for bad in (good[:3], good[:40], good[: len(good) // 2], huge):
        with pytest.raises(ValueError):
            cdr.decode_laser_scan(bad)
        with pytest.raises(_DESERIALIZE_ERRORS):
            msgs.LaserScan.deserialize(bad)
    unterminated = bytearray(_odom_msg("odom").serialize())
    unterminated[4 + 8 + 4 + 4] = ord("x")  # the NUL after "odom"
    with pytest.raises(ValueError, match="NUL"):
        cdr.decode_odometry(bytes(unterminated))
