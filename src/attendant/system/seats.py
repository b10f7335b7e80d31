"""The registered seats in the loop: obstacles in the map the robot moves in, and not people.

A seat's footprint (a rectangle ``depth_m`` x ``width_m`` about its pose, map frame) is
blocked in the navigation grid (:func:`navigation_grid`): the scanners see a chair's legs,
not its board. The same legs look like a person's to the leg detector; a detection inside
a footprint grown by ``margin_m`` is the seat's own (:func:`drop_seat_legs`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from attendant.types import Detection, FloatArray, Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid


def seat_obstacle_mask(grid: OccupancyGrid, seats: Sequence[Seat]) -> NDArray[np.bool_]:
    """Cells ``(H, W)`` of ``grid`` whose centres lie in a seat's footprint."""
    mask = np.zeros(grid.data.shape, dtype=bool)
    if not seats:
        return mask
    iy, ix = np.nonzero(np.ones_like(mask))
    centres = grid.cell_to_world(np.stack([ix, iy], axis=1))
    for seat in seats:
        mask.reshape(-1)[seat.contains(centres)] = True
    return mask


def navigation_grid(grid: OccupancyGrid, seats: Sequence[Seat]) -> OccupancyGrid:
    """``grid`` (map frame, seats not drawn in) with the seats' footprints blocked: what the robot moves in."""
    return grid.with_occupied(seat_obstacle_mask(grid, seats))


def drop_seat_legs(
    detections: list[Detection], pose: Pose2D, seats: Sequence[Seat], margin_m: float
) -> list[Detection]:
    """The ``detections`` (base frame) outside every seat's footprint grown by ``margin_m`` (m).

    ``pose`` is the robot's pose in the map, which places the detections among the seats.
    """
    if not seats:
        return detections
    kept: list[Detection] = []
    for d in detections:
        xy = pose.transform_points(np.array([[d.x_m, d.y_m]]))
        if any(_inside_grown(seat, xy, margin_m) for seat in seats):
            continue
        kept.append(d)
    return kept


def _inside_grown(seat: Seat, xy: FloatArray, margin_m: float) -> bool:
    """Whether the point ``(1, 2)`` (map frame) lies in ``seat``'s footprint grown by ``margin_m`` on every side."""
    local = seat.pose.inverse().transform_points(xy)
    return bool(abs(local[0, 0]) <= seat.depth_m / 2 + margin_m and abs(local[0, 1]) <= seat.width_m / 2 + margin_m)
