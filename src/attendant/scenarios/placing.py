"""Placing things in a drawn map: uniform draws, the robot's and the target's starts, wall seats, routes, approaches.

Shared by every family's draw (:mod:`~attendant.scenarios.draws`, :mod:`~attendant.scenarios.crowd`,
:mod:`~attendant.scenarios.hesitate`, :mod:`~attendant.scenarios.waiting_room`). Each helper raises
:class:`~attendant.scenarios.checks.Invalid` when the drawn layout leaves it no room, so that the
generator draws again.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.scenarios.checks import Draft, Invalid, Scene, densify
from attendant.scenarios.doors import Door
from attendant.scenarios.rooms import Canvas, Corridor, Hall
from attendant.scenarios.scripts import bench, chair, episode_length_s, point, pose, route
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import PersonSpec

FOLLOW_GAP_M = 1.0
"""How far the robot starts behind the target (m)."""


def uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A uniform draw in ``[lo, hi]``; :class:`Invalid` when the range is empty (the layout left no room)."""
    if lo > hi:
        raise Invalid(f"no room left: wanted a value in [{lo:.2f}, {hi:.2f}]")
    return float(rng.uniform(lo, hi))


def side(rng: np.random.Generator) -> int:
    """+1 or -1 with equal chance (a wall, a turn, a direction)."""
    return 1 if rng.uniform() < 0.5 else -1


def room_point(rng: np.random.Generator, hall: Hall, margin_m: float) -> tuple[float, float]:
    """A point drawn uniformly at least ``margin_m`` inside ``hall``'s walls (m); :class:`Invalid` if it is too small."""
    if hall.x1_m - hall.x0_m < 2.0 * margin_m or hall.y1_m - hall.y0_m < 2.0 * margin_m:
        raise Invalid(
            f"no room left: a {margin_m:.2f} m margin in a {hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m room"
        )
    return hall.uniform(rng, margin_m)


def starts(x_m: float, y_m: float, heading_rad: float) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts: the target at ``(x, y)``, the robot :data:`FOLLOW_GAP_M` behind."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return pose(x_m - FOLLOW_GAP_M * c, y_m - FOLLOW_GAP_M * s, heading_rad), pose(x_m, y_m, heading_rad)


def corridor_starts(corridor: Corridor, s_m: float, lateral_m: float = 0.0) -> tuple[Pose2D, Pose2D]:
    """The robot's start at ``s_m`` along ``corridor`` (m) and the target's :data:`FOLLOW_GAP_M` ahead of it."""
    x, y = corridor.point(s_m + FOLLOW_GAP_M, lateral_m)
    return starts(x, y, corridor.heading(s_m + FOLLOW_GAP_M))


def wall_seat(corridor: Corridor, seat_id: str, s_m: float, side_: int, width_m: float | None) -> Seat:
    """A chair (``width_m`` None) or a bench ``width_m`` wide (m) with its back on the ``side_`` wall at ``s_m``."""
    x, y, yaw = corridor.wall_spot(s_m, side_, 0.45)
    return chair(seat_id, x, y, yaw) if width_m is None else bench(seat_id, x, y, yaw, width_m)


def hall_route(
    scene: Scene, hall: Hall, rng: np.random.Generator, a: tuple[float, float], b: tuple[float, float]
) -> list[tuple[float, float]]:
    """Waypoints (m) after ``a`` to ``b`` in ``hall``: straight, or via one drawn point; :class:`Invalid` if none."""
    pts = route(a, b, scene.walkable, rng, lambda g: hall.uniform(g, 0.5))
    if pts is None:
        raise Invalid(f"no clear walk from ({a[0]:.1f}, {a[1]:.1f}) to ({b[0]:.1f}, {b[1]:.1f})")
    return [point(p) for p in pts]


def through_door(
    scene: Scene,
    door: Door,
    rng: np.random.Generator,
    a: tuple[float, float],
    a_room: Hall,
    b: tuple[float, float],
    b_room: Hall,
) -> list[tuple[float, float]]:
    """Waypoints (m) after ``a`` in ``a_room`` to ``b`` in ``b_room`` through the doorway ``door``.

    To 0.6 m before the doorway (a route in ``a_room``), straight through it to 0.6 m beyond,
    and on to ``b`` (a route in ``b_room``).
    """
    before, after = door.sides(0.6)
    if math.dist(a, before) > math.dist(a, after):
        before, after = after, before
    near, far = point(before), point(after)
    return [*hall_route(scene, a_room, rng, a, near), far, *hall_route(scene, b_room, rng, far, b)]


def approach_from(
    scene: Scene, seat: Seat, rng: np.random.Generator, max_side_deg: float, offset_m: float = 0.0
) -> tuple[float, float]:
    """A point 1.3-2.3 m from ``seat``, within ``max_side_deg`` of its facing, with a clear last stretch to it.

    The last stretch runs from this point to the seat's approach pose; up to 20 directions are tried.
    """
    hips = seat.sitting_pose(offset_m)
    a = seat.approach_pose(offset_m)
    for _ in range(20):
        phi = math.radians(uniform(rng, -max_side_deg, max_side_deg))
        r = uniform(rng, 1.3, 2.3)
        pre = point((hips.x_m + r * math.cos(hips.yaw_rad + phi), hips.y_m + r * math.sin(hips.yaw_rad + phi)))
        if scene.walkable(densify([pre, (a.x_m, a.y_m)])):
            return pre
    raise Invalid(f"no clear approach to {seat.seat_id}")


def facing_first(start: Pose2D, path: list[tuple[float, float]]) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts turned to face the first waypoint of ``path`` (the robot behind)."""
    return starts(start.x_m, start.y_m, math.atan2(path[0][1] - start.y_m, path[0][0] - start.x_m))


def hall_starts(
    scene: Scene, hall: Hall, rng: np.random.Generator, toward: tuple[float, float]
) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts in a hall, the target heading roughly ``toward`` a point (m)."""
    for _ in range(20):
        x, y = room_point(rng, hall, 1.0)
        robot, start = starts(x, y, math.atan2(toward[1] - y, toward[0] - x) + uniform(rng, -0.5, 0.5))
        if scene.clearance_m(np.array([[robot.x_m, robot.y_m], [start.x_m, start.y_m]])).min() >= 0.6:
            return robot, start
    raise Invalid("no clear start for the robot and the target")


def make_draft(
    canvas: Canvas,
    seats: list[Seat],
    robot: Pose2D,
    target: PersonSpec,
    others: list[PersonSpec],
    summary: str,
    wall_seats: tuple[str, ...] = (),
    scene: Scene | None = None,
    doors: tuple[Door, ...] = (),
    replay_slots: int = 0,
    replayed: tuple[str, ...] = (),
) -> Draft:
    """The draft of a finished draw; ``scene``: its :class:`Scene`, if made after the last change to the map.

    ``doors``, ``replay_slots`` and ``replayed``: see :class:`~attendant.scenarios.checks.Draft`.
    """
    seat_map = {s.seat_id: s for s in seats}
    duration = episode_length_s(target, seat_map)
    return Draft(
        canvas,
        tuple(seats),
        robot,
        target,
        tuple(others),
        duration,
        summary,
        wall_seats,
        scene,
        doors,
        replay_slots,
        replayed,
    )
