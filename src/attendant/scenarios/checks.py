"""Validity of a drawn scenario: what makes a draw unusable, found before any file is written.

A :class:`Draft` is one draw of a family. :func:`check_draft` raises :class:`Invalid` with
the reason for the first problem: a seat off the floor (on an obstacle, off the map, on
another seat) or a wall seat with no wall behind it; a start on or next to an obstacle; a
walk that passes closer than :data:`PATH_CLEARANCE_M` to a wall, an obstacle or a seat (a
blocked path); a standing person closer than :data:`PASSING_M` to the target's path; a seat
or the target's start that the robot cannot reach from its start (an unreachable seat); a
doorway the robot cannot pass (:mod:`~attendant.scenarios.doors`).
These are stricter than the loader's own limits (``docs/scenarios.md``), so that every
draw that passes also loads.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from attendant.scenarios.doors import Door
from attendant.scenarios.rooms import RESOLUTION_M, Canvas, box_contains
from attendant.sim.clearance import point_segments_distance
from attendant.types import FloatArray, Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import PersonSpec, Sit, Stand, Walk

PATH_CLEARANCE_M = 0.27
"""Least distance (m) from a walking person's centre to a wall, an obstacle or a seat."""
START_CLEARANCE_M = 0.3
"""Least distance (m) from a person's start to a wall, an obstacle or a seat."""
ROBOT_CLEARANCE_M = 0.45
"""Least distance (m) from the robot's start (its centre) to a wall, an obstacle or a seat."""
ROBOT_PASS_M = 0.33
"""Least clearance (m) of the cells the robot's centre can use when reaching the seats (radius 0.3 m)."""
PASSING_M = 0.6
"""Least distance (m) between the target's walking path and a person standing still."""
PEOPLE_APART_M = 0.5
"""Least distance (m) between two people's starts (groups stand this close)."""
ROBOT_APART_M = 0.8
"""Least distance (m) between the robot's start and anyone else's."""
RISE_SKIP_M = 0.4
"""Length (m) of a walk from a seat not checked against that seat (one stands up in front of it)."""
SAMPLE_M = 0.05
"""Spacing of the points checked along a walk (m)."""
DOOR_REACH_M = 0.45
"""How far beyond each face of a doorway (m) the robot must be able to stand, in one connected space."""


class Invalid(Exception):
    """A draw cannot be used; the message says why (e.g. ``the target's walk passes 0.12 m from an obstacle``)."""


@dataclass(frozen=True)
class Draft:
    """One draw of a family: the map, seats, robot start, people, episode length and a one-line summary.

    ``wall_seats`` names the seats that must have a wall right behind them; ``scene`` is the
    draw's own :class:`Scene` of the finished map and seats, if it made one (saves the checks
    making it again). ``doors`` are the map's doors (:mod:`~attendant.scenarios.doors`).
    ``replay_slots`` counts the other people drawn to walk a real recorded path and
    ``replayed`` names the paths they walk (``person2=eth:171@3.2s``: person, recording,
    pedestrian, seconds into their track); fewer names than slots: the rest walk synthetic
    paths (no recordings, or none fitted).
    """

    canvas: Canvas
    seats: tuple[Seat, ...]
    robot_start: Pose2D
    target: PersonSpec
    others: tuple[PersonSpec, ...]
    duration_s: float
    summary: str
    wall_seats: tuple[str, ...] = ()
    scene: Scene | None = None
    doors: tuple[Door, ...] = ()
    replay_slots: int = 0
    replayed: tuple[str, ...] = ()


def seat_mask(seat: Seat, shape: tuple[int, int], shrink_m: float = 0.0) -> NDArray[np.bool_]:
    """Cells ``(H, W)`` whose centres lie in ``seat``'s footprint less ``shrink_m`` along its edge (m)."""
    p = seat.pose
    reach = math.hypot(seat.width_m, seat.depth_m) / 2.0 + RESOLUTION_M
    ix0, ix1 = (
        max(0, math.floor((p.x_m - reach) / RESOLUTION_M)),
        min(shape[1], math.ceil((p.x_m + reach) / RESOLUTION_M)),
    )
    iy0, iy1 = (
        max(0, math.floor((p.y_m - reach) / RESOLUTION_M)),
        min(shape[0], math.ceil((p.y_m + reach) / RESOLUTION_M)),
    )
    out = np.zeros(shape, dtype=bool)
    if ix0 >= ix1 or iy0 >= iy1:
        return out
    gx = (np.arange(ix0, ix1) + 0.5) * RESOLUTION_M
    gy = (np.arange(iy0, iy1) + 0.5) * RESOLUTION_M
    c = np.stack(np.meshgrid(gx, gy), axis=-1)
    depth, width = max(seat.depth_m - 2 * shrink_m, 0.0), max(seat.width_m - 2 * shrink_m, 0.0)
    out[iy0:iy1, ix0:ix1] = box_contains(c, p.x_m, p.y_m, depth, width, p.yaw_rad)
    return out


class Scene:
    """The static scene for the checks: occupancy with the seats, its distance field, the robot's space.

    Raises :class:`Invalid` for a seat off the map, on an obstacle or on another seat, and a
    seat of ``wall_seats`` (ids) with no wall right behind it.
    """

    def __init__(self, canvas: Canvas, seats_: Sequence[Seat], wall_seats: Sequence[str] = ()) -> None:
        shape = canvas.occupied.shape
        w_m, h_m = canvas.size_m
        seats = np.zeros(shape, dtype=bool)
        for seat in seats_:
            corners = seat.corners_xy()
            if corners.min() < 0.0 or corners[:, 0].max() > w_m or corners[:, 1].max() > h_m:
                raise Invalid(f"seat {seat.seat_id} reaches off the map")
            if (canvas.occupied & seat_mask(seat, shape, RESOLUTION_M)).any():
                raise Invalid(f"seat {seat.seat_id} stands on an obstacle")
            own = seat_mask(seat, shape)
            if (seats & own).any():
                raise Invalid(f"seat {seat.seat_id} overlaps another seat")
            seats |= own
        for seat_id in wall_seats:
            seat = next(s for s in seats_ if s.seat_id == seat_id)
            behind = seat.pose.compose(Pose2D(-seat.depth_m / 2.0 - 0.08, 0.0, 0.0))
            if not self._occupied_at(canvas, behind.x_m, behind.y_m):
                raise Invalid(f"seat {seat_id} has no wall behind it")
        self.blocked = canvas.occupied | seats
        self.distance_m = np.asarray(ndimage.distance_transform_edt(~self.blocked), dtype=np.float64) * RESOLUTION_M
        labels, _ = ndimage.label(self.distance_m >= ROBOT_PASS_M)
        self.robot_space = labels

    @staticmethod
    def _occupied_at(canvas: Canvas, x_m: float, y_m: float) -> bool:
        ix, iy = math.floor(x_m / RESOLUTION_M), math.floor(y_m / RESOLUTION_M)
        inside = 0 <= ix < canvas.width and 0 <= iy < canvas.height
        return not inside or bool(canvas.occupied[iy, ix])

    def _cells(self, xy_m: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        ix = np.floor(pts[:, 0] / RESOLUTION_M).astype(np.int64)
        iy = np.floor(pts[:, 1] / RESOLUTION_M).astype(np.int64)
        ok = (ix >= 0) & (ix < self.blocked.shape[1]) & (iy >= 0) & (iy < self.blocked.shape[0])
        return np.where(ok, ix, 0), np.where(ok, iy, 0), ok

    def clearance_m(self, xy_m: FloatArray) -> FloatArray:
        """Distance (m) from each point ``(N, 2)`` to walls, obstacles and seats; 0 off the map."""
        ix, iy, ok = self._cells(xy_m)
        return np.where(ok, self.distance_m[iy, ix], 0.0)

    def robot_region(self, xy_m: FloatArray) -> NDArray[np.int64]:
        """The connected region of robot space of each point ``(N, 2)``; 0 where the robot's centre cannot be."""
        ix, iy, ok = self._cells(xy_m)
        return np.where(ok, self.robot_space[iy, ix], 0)

    def walkable(self, xy_m: FloatArray) -> bool:
        """Whether every point ``(N, 2)`` keeps :data:`PATH_CLEARANCE_M` from walls, obstacles and seats."""
        return bool((self.clearance_m(xy_m) >= PATH_CLEARANCE_M).all())


def densify(points_xy_m: Sequence[tuple[float, float]] | FloatArray, step_m: float = SAMPLE_M) -> FloatArray:
    """Points ``(N, 2)`` along the polyline ``points_xy_m`` (m), at most ``step_m`` apart, ends included.

    Segment ``a -> b`` of length ``L`` gives ``n = max(1, ceil(L / step_m))`` points
    ``a + u (b - a)`` for ``u = 1/n, 2/n, ..., 1`` (as ``numpy.linspace`` spaces them).
    """
    pts = np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] < 2:
        return pts[:1].copy()
    if pts.shape[0] == 2:  # one segment, the commonest: cheaper without the bookkeeping
        d = pts[1] - pts[0]
        u1 = np.linspace(0.0, 1.0, max(1, math.ceil(float(np.hypot(d[0], d[1])) / step_m)) + 1)[1:, None]
        return np.concatenate([pts[:1], pts[0] + u1 * d])
    seg = pts[1:] - pts[:-1]
    n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step_m)).astype(np.int64)
    which = np.repeat(np.arange(seg.shape[0]), n)
    k = np.arange(which.shape[0]) - np.repeat(np.cumsum(n) - n, n) + 1
    u = k * (1.0 / n[which])
    u[k == n[which]] = 1.0
    return np.concatenate([pts[:1], pts[:-1][which] + u[:, None] * seg[which]])


@dataclass(frozen=True)
class Leg2:
    """A stretch of a person's walking path (m) and the seat it starts in front of (None: not from a seat)."""

    points_xy_m: list[tuple[float, float]]
    from_seat: Seat | None


def walking_legs(person: PersonSpec, seats: dict[str, Seat]) -> list[Leg2]:
    """The stretches a person walks, as the simulator plans them: walks merged, each sit's approach pose appended."""
    legs: list[Leg2] = []
    here = (person.start.x_m, person.start.y_m)
    current: list[tuple[float, float]] = [here]
    from_seat: Seat | None = None
    seated: Seat | None = None
    for action in person.script:
        if seated is not None:  # any step after sitting begins by standing up
            hips = seated.sitting_pose()
            up = hips.compose(Pose2D(0.45, 0.0, 0.0))
            current, from_seat, seated = [(up.x_m, up.y_m)], seated, None
        if isinstance(action, Walk):
            current.extend(action.waypoints_xy_m)
        elif isinstance(action, Sit):
            seat = seats[action.seat_id]
            approach = seat.approach_pose(action.offset_across_m)
            current.append((approach.x_m, approach.y_m))
            legs.append(Leg2(current, from_seat))
            hips = seat.sitting_pose(action.offset_across_m)
            current, from_seat, seated = [(hips.x_m, hips.y_m)], None, seat
        elif isinstance(action, Stand):
            legs.append(Leg2(current, from_seat))
            current, from_seat = [current[-1]], None
    if len(current) > 1:
        legs.append(Leg2(current, from_seat))
    return [leg for leg in legs if len(leg.points_xy_m) > 1]


def path_points(person: PersonSpec, seats: dict[str, Seat]) -> FloatArray:
    """Every point ``(N, 2)`` a person walks through (m), sampled at :data:`SAMPLE_M`."""
    legs = walking_legs(person, seats)
    if not legs:
        return np.array([[person.start.x_m, person.start.y_m]])
    return np.concatenate([densify(leg.points_xy_m) for leg in legs])


def _check_walks(scene: Scene, person: PersonSpec, seats: dict[str, Seat], who: str) -> None:
    for leg in walking_legs(person, seats):
        pts = densify(leg.points_xy_m)
        if leg.from_seat is not None:  # standing up in front of the seat: leave it before it counts
            pts = pts[np.hypot(*(pts - pts[0]).T) > RISE_SKIP_M]
        if not pts.size:
            continue
        clear = scene.clearance_m(pts)
        worst = int(np.argmin(clear))
        if clear[worst] < PATH_CLEARANCE_M:
            x, y = pts[worst]
            raise Invalid(f"{who}'s walk passes {clear[worst]:.2f} m from an obstacle or seat at ({x:.1f}, {y:.1f})")


def polyline_distance_m(path_xy_m: FloatArray, point_xy_m: tuple[float, float]) -> float:
    """The closest distance (m) between the polyline ``path_xy_m`` ``(K, 2)`` and a point."""
    if path_xy_m.shape[0] == 1:
        return float(np.hypot(*(path_xy_m[0] - np.asarray(point_xy_m))))
    segments = np.concatenate([path_xy_m[:-1], path_xy_m[1:]], axis=1)
    return float(point_segments_distance(point_xy_m[0], point_xy_m[1], segments).min())


def seat_distance_m(seat: Seat, xy_m: FloatArray) -> FloatArray:
    """Distance (m) from each point ``(N, 2)`` to ``seat``'s footprint (0 inside)."""
    local = seat.pose.inverse().transform_points(np.asarray(xy_m, dtype=np.float64).reshape(-1, 2))
    dx = np.maximum(np.abs(local[:, 0]) - seat.depth_m / 2.0, 0.0)
    dy = np.maximum(np.abs(local[:, 1]) - seat.width_m / 2.0, 0.0)
    return np.asarray(np.hypot(dx, dy))


def _standing_still(person: PersonSpec) -> bool:
    return all(isinstance(a, Stand) for a in person.script)


def check_draft(draft: Draft, scene: Scene | None = None) -> None:
    """Raise :class:`Invalid` for the first reason ``draft`` cannot be used (see the module's description).

    ``scene``: the draft's :class:`Scene` if the family built it already (None: built here).
    """
    scene = scene or draft.scene or Scene(draft.canvas, draft.seats, draft.wall_seats)
    seats = {s.seat_id: s for s in draft.seats}
    r = draft.robot_start
    robot_xy = np.array([[r.x_m, r.y_m]])
    if scene.clearance_m(robot_xy)[0] < ROBOT_CLEARANCE_M:
        raise Invalid(f"the robot's start ({r.x_m:.1f}, {r.y_m:.1f}) is too close to an obstacle")
    people = (draft.target, *draft.others)
    starts = np.array([[p.start.x_m, p.start.y_m] for p in people])
    seated_start = [bool(p.script) and isinstance(p.script[0], Sit) for p in people]
    clear = scene.clearance_m(starts)
    for p, c, seated in zip(people, clear, seated_start, strict=True):
        if c < (0.25 if seated else START_CLEARANCE_M):
            raise Invalid(f"{p.person_id} starts {c:.2f} m from an obstacle")
    gaps = np.hypot(*(starts[:, None, :] - starts[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(gaps, np.inf)
    if gaps.min() < PEOPLE_APART_M:
        i, j = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
        raise Invalid(f"{people[i].person_id} and {people[j].person_id} start {gaps[i, j]:.2f} m apart")
    if np.hypot(*(starts - robot_xy).T).min() < ROBOT_APART_M:
        raise Invalid("someone starts too close to the robot")
    for p in people:
        _check_walks(scene, p, seats, p.person_id)
    target_path = path_points(draft.target, seats)
    for p in draft.others:
        if _standing_still(p) and polyline_distance_m(target_path, (p.start.x_m, p.start.y_m)) < PASSING_M:
            raise Invalid(f"the target's walk passes too close to {p.person_id}, who stands still")
    # the robot must reach where the target starts, every seat the target sits on, and where it ends
    goals = [(draft.target.start.x_m, draft.target.start.y_m), tuple(target_path[-1])]
    for action in draft.target.script:
        if isinstance(action, Sit):
            a = seats[action.seat_id].approach_pose(action.offset_across_m)
            goals.append((a.x_m, a.y_m))
    regions = scene.robot_region(np.array(goals))
    home = scene.robot_region(robot_xy)[0]
    if home == 0 or (regions != home).any():
        raise Invalid("the robot cannot reach the target's seat or path from its start")
    _check_doors(scene, draft.doors)


def _check_doors(scene: Scene, doors: Sequence[Door]) -> None:
    """Refuse a doorway whose two sides are not one connected space of the robot (blocked or too narrow)."""
    for door in doors:
        if not door.open:
            continue
        sides = scene.robot_region(np.array(door.sides(DOOR_REACH_M)))
        if sides[0] == 0 or sides[0] != sides[1]:
            raise Invalid(f"the doorway at ({door.x_m:.1f}, {door.y_m:.1f}) does not let the robot through")
