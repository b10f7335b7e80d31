"""The registry of seats (chairs and benches) known in advance, as in the paper (Sec. IV-B).

A seat is a rectangle: ``pose`` is the centre of the seat in the map frame and
``pose.yaw_rad`` the direction a seated person faces. The seat spans ``width_m``
across (the person's left-right) and ``depth_m`` along the facing direction; the
backrest, if any, is on the side opposite the facing direction.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray, Pose2D
from attendant.validation import require_non_negative, require_positive


class SeatKind(enum.Enum):
    """Kinds of seat the recogniser knows."""

    CHAIR = "chair"
    BENCH = "bench"


@dataclass(frozen=True)
class Seat:
    """A chair or bench registered in the map.

    Attributes:
        seat_id: unique name, referenced by scenario scripts.
        kind: chair or bench.
        pose: seat centre (m) and the facing direction of a seated person (rad).
        width_m: extent across the facing direction (m).
        depth_m: extent along the facing direction (m).
        seat_height_m: height of the seat surface above the floor (m).
        backrest_height_m: top of the backrest above the floor (m); 0 for none.
        leg_radius_m: radius of each of the four legs seen at shin height (m).
    """

    seat_id: str
    kind: SeatKind
    pose: Pose2D
    width_m: float = 0.45
    depth_m: float = 0.45
    seat_height_m: float = 0.45
    backrest_height_m: float = 0.0
    leg_radius_m: float = 0.02

    def __post_init__(self) -> None:
        require_positive(self, "width_m", "depth_m", "seat_height_m", "leg_radius_m")
        require_non_negative(self, "backrest_height_m")

    def corners_xy(self) -> FloatArray:
        """The footprint's four corners ``(4, 2)`` in the map frame, counter-clockwise."""
        hd, hw = self.depth_m / 2.0, self.width_m / 2.0
        local = np.array([[hd, hw], [-hd, hw], [-hd, -hw], [hd, -hw]], dtype=np.float64)
        return self.pose.transform_points(local)

    def leg_centres_xy(self) -> FloatArray:
        """Centres ``(K, 2)`` of the seat's legs in the map frame (4 for a chair, 4-6 for a bench)."""
        hd = self.depth_m / 2.0 - self.leg_radius_m
        n_across = 2 if self.width_m <= 1.0 else 3
        ys = np.linspace(-(self.width_m / 2.0 - self.leg_radius_m), self.width_m / 2.0 - self.leg_radius_m, n_across)
        local = np.array([[sx * hd, y] for sx in (1.0, -1.0) for y in ys], dtype=np.float64)
        return self.pose.transform_points(local)

    def contains(self, xy_m: FloatArray) -> np.ndarray:
        """Whether each map-frame point ``(N, 2)`` lies inside the footprint."""
        local = self.pose.inverse().transform_points(xy_m)
        return np.asarray((np.abs(local[:, 0]) <= self.depth_m / 2.0) & (np.abs(local[:, 1]) <= self.width_m / 2.0))

    def sitting_pose(self, offset_across_m: float = 0.0) -> Pose2D:
        """Where a seated person's hips are (m) and which way they face (rad).

        ``offset_across_m`` moves along the seat's width (a bench seats several; + is the
        seated person's left).
        """
        limit = max(0.0, self.width_m / 2.0 - 0.2)
        off = float(np.clip(offset_across_m, -limit, limit))
        return self.pose.compose(Pose2D(-0.05, off, 0.0))

    def approach_pose(self, offset_across_m: float = 0.0, standoff_m: float = 0.45) -> Pose2D:
        """Where a person stands, facing the seat, just before turning to sit (m, rad)."""
        seat = self.sitting_pose(offset_across_m)
        front = seat.compose(Pose2D(self.depth_m / 2.0 + standoff_m, 0.0, math.pi))
        return front

    def distance_to(self, x_m: float, y_m: float) -> float:
        """Distance (m) from a point to the seat's front-centre, the point one sits down at."""
        front = self.pose.compose(Pose2D(self.depth_m / 2.0, 0.0, 0.0))
        return math.hypot(x_m - front.x_m, y_m - front.y_m)
