"""Frozen data types shared by every stage of the pipeline.

Units and frames are in the names: metres (``_m``), seconds (``_s``), radians
(``_rad``), metres per second (``_mps``), radians per second (``_radps``).
Angles follow ROS conventions: counter-clockwise positive, yaw 0 along +x.
Arrays are ``numpy.float64`` unless a docstring says otherwise; shapes are given
as ``(N,)`` / ``(N, 2)``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def wrap_angle(angle_rad: float) -> float:
    """Wrap an angle to ``[-pi, pi)``."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def wrap_angles(angles_rad: FloatArray) -> FloatArray:
    """Vectorised :func:`wrap_angle`; any shape."""
    return np.asarray((np.asarray(angles_rad) + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position (m) and heading (rad) in some named frame."""

    x_m: float
    y_m: float
    yaw_rad: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """``self * other``: ``other`` expressed in this pose's frame, mapped out of it."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return Pose2D(
            self.x_m + c * other.x_m - s * other.y_m,
            self.y_m + s * other.x_m + c * other.y_m,
            wrap_angle(self.yaw_rad + other.yaw_rad),
        )

    def inverse(self) -> Pose2D:
        """The inverse transform, so that ``p.compose(p.inverse())`` is identity."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return Pose2D(
            -c * self.x_m - s * self.y_m,
            s * self.x_m - c * self.y_m,
            wrap_angle(-self.yaw_rad),
        )

    def transform_points(self, points_xy: FloatArray) -> FloatArray:
        """Map points ``(N, 2)`` from this pose's local frame to the parent frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        out = np.empty_like(pts)
        out[:, 0] = self.x_m + c * pts[:, 0] - s * pts[:, 1]
        out[:, 1] = self.y_m + s * pts[:, 0] + c * pts[:, 1]
        return out

    def distance_to(self, other: Pose2D) -> float:
        """Euclidean distance between the positions (m)."""
        return math.hypot(self.x_m - other.x_m, self.y_m - other.y_m)


@dataclass(frozen=True)
class Twist2D:
    """Planar velocity of an omnidirectional base, in the base frame."""

    vx_mps: float = 0.0
    vy_mps: float = 0.0
    wz_radps: float = 0.0


@dataclass(frozen=True, eq=False)
class LaserScan:
    """One sweep of a 2D laser scanner (the content of ``sensor_msgs/LaserScan``).

    ``ranges_m`` has shape ``(N,)``; beam ``i`` points at
    ``angle_min_rad + i * angle_increment_rad`` in the scanner frame. Readings may be
    ``nan``, ``inf``, ``-inf``, ``0`` or outside ``[range_min_m, range_max_m]``: all mean
    "no valid echo" (see :meth:`valid_mask`). ``mount`` is the scanner's pose in the
    robot base frame and ``height_m`` its height above the floor, when known.
    ``angle_max_rad`` is the last beam's angle as the scanner reports it (ROS's
    ``angle_max``), when known: the sensor-health monitor checks the beam count against it.
    """

    stamp_s: float
    frame_id: str
    angle_min_rad: float
    angle_increment_rad: float
    range_min_m: float
    range_max_m: float
    ranges_m: FloatArray
    mount: Pose2D | None = None
    height_m: float | None = None
    angle_max_rad: float | None = None

    @property
    def num_beams(self) -> int:
        """Number of beams ``N``."""
        return int(self.ranges_m.shape[0])

    def angles_rad(self) -> FloatArray:
        """Beam angles in the scanner frame, shape ``(N,)``."""
        return self.angle_min_rad + self.angle_increment_rad * np.arange(self.num_beams, dtype=np.float64)

    def valid_mask(self) -> NDArray[np.bool_]:
        """Beams with a finite range inside ``[range_min_m, range_max_m]``, shape ``(N,)``."""
        r = self.ranges_m
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r >= self.range_min_m) & (r <= self.range_max_m)

    def points_xy(self) -> FloatArray:
        """Cartesian points of the valid beams in the scanner frame, shape ``(M, 2)``."""
        mask = self.valid_mask()
        a = self.angles_rad()[mask]
        r = self.ranges_m[mask]
        return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


@dataclass(frozen=True)
class Odometry:
    """Dead-reckoned pose of the base in the ``odom`` frame and its body-frame velocity."""

    stamp_s: float
    pose: Pose2D
    twist: Twist2D = field(default_factory=Twist2D)


class DetectionKind(enum.Enum):
    """What a detection stands for."""

    LEG = "leg"
    PERSON = "person"


@dataclass(frozen=True)
class Detection:
    """A detected leg or person at one scan, in ``frame_id``.

    ``score`` is the classifier's confidence in ``[0, 1]``. ``yaw_rad`` is the body
    orientation from the torso contour when measured (front/back ambiguous: the
    tracker resolves the half-turn with motion), with standard deviation ``yaw_std_rad``.
    """

    stamp_s: float
    frame_id: str
    x_m: float
    y_m: float
    score: float
    kind: DetectionKind = DetectionKind.PERSON
    yaw_rad: float | None = None
    yaw_std_rad: float | None = None


class LockState(enum.Enum):
    """How sure the tracker is of the target it follows."""

    NONE = "none"
    LOCKED = "locked"
    COASTING = "coasting"
    LOST = "lost"


@dataclass(frozen=True, eq=False)
class Track:
    """A tracked person: UKF state ``[x, y, vx, vy, yaw]`` and its covariance ``(5, 5)``."""

    track_id: int
    stamp_s: float
    frame_id: str
    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    yaw_rad: float
    covariance: FloatArray
    confidence: float = 1.0
    coasting: bool = False

    @property
    def speed_mps(self) -> float:
        """Walking speed (m/s)."""
        return math.hypot(self.vx_mps, self.vy_mps)

    @property
    def pose(self) -> Pose2D:
        """Position and body yaw as a pose."""
        return Pose2D(self.x_m, self.y_m, self.yaw_rad)


class HumanState(enum.Enum):
    """The target person's state in the paper's finite state machine (Fig. 4)."""

    INITIAL = "initial"
    WALKING = "walking"
    STANDING = "standing"
    SITTING = "sitting"
