"""The ``hesitate`` family: a target who stops, slows and turns at seats before sitting down, or never sits.

The hard cases of sitting recognition in one hall (8-14 m x 6-12 m, 0-2 obstacles) with 2-4
seats (chairs and benches against the walls, chairs free-standing at any yaw) and 0-2 bystanders
standing beside seats (they hide part of a seat and of the person at it). The target's script is
one or two *beats* and an *ending*:

- beats: ``stop`` (walk somewhere away from the seats, stand 1-4 s, walk on), ``stop_at_seat``
  (stand 1.5-5 s in front of or beside a seat without sitting, then leave), ``turn_at`` (walk up
  to 0.5-0.9 m in front of a seat and turn away at it by 100 deg or more without stopping),
  ``slow`` (pass 0.4-0.9 m in front of a seat at 0.3-0.6 m/s);
- ending: sit (65 %) on a seat approached from up to 150 deg off its facing (a bench at an end
  or the middle), half of the time after standing 1-3 s 1.3-2.3 m from it, and in 40 % of the
  sittings standing up again after 3-10 s and walking off; else walk off and stand.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from attendant.scenarios.checks import (
    PASSING_M,
    Draft,
    Invalid,
    Scene,
    densify,
    path_points,
    polyline_distance_m,
    seat_mask,
)
from attendant.scenarios.placing import approach_from, facing_first, hall_route, hall_starts, make_draft, uniform
from attendant.scenarios.rooms import Canvas, Hall, hall_canvas, scatter_clutter
from attendant.scenarios.scripts import bench, chair, person, point, pose, sit, stand, walk
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import Action, PersonSpec, StandUp, Walk

BEATS = ("stop", "stop_at_seat", "turn_at", "slow")
"""What the target does before its ending (see the module docstring)."""


def _seats(rng: np.random.Generator, canvas: Canvas, hall: Hall) -> tuple[list[Seat], list[str]]:
    """2-4 seats at least 1.5 m apart (plus their half widths): wall chairs and benches, free chairs.

    A seat keeps 0.1 m from the clutter at its sides and front (all round, free-standing): the
    loader samples a seat's footprint finer than the generator's cells.
    """
    seats: list[Seat] = []
    walls: list[str] = []
    want = int(rng.integers(2, 5))
    for _ in range(30):
        if len(seats) == want:
            break
        seat_id = f"seat{len(seats) + 1}"
        on_wall = rng.uniform() < 0.6
        if on_wall:
            x, y, yaw = hall.wall_spot(rng, 0.45, 1.3)
            seat = (
                chair(seat_id, x, y, yaw) if rng.uniform() < 0.6 else bench(seat_id, x, y, yaw, uniform(rng, 1.2, 2.0))
            )
        else:
            seat = chair(seat_id, *hall.uniform(rng, 1.6), uniform(rng, -math.pi, math.pi))
        ahead = 0.05 if on_wall else 0.0  # a wall seat's back stays where it is, against the wall
        grown = Seat(
            seat_id,
            seat.kind,
            seat.pose.compose(Pose2D(ahead, 0.0, 0.0)),
            seat.width_m + 0.2,
            seat.depth_m + 0.2 - 2 * ahead,
        )
        if (canvas.occupied & seat_mask(grown, canvas.occupied.shape)).any():
            continue
        if all(
            math.dist((seat.pose.x_m, seat.pose.y_m), (s.pose.x_m, s.pose.y_m)) > 1.5 + (seat.width_m + s.width_m) / 2
            for s in seats
        ):
            seats.append(seat)
            if on_wall:
                walls.append(seat_id)
    if len(seats) < 2:
        raise Invalid("fewer than two seats fit in the hall")
    return seats, walls


def _in_front(seat: Seat, along_m: float, across_m: float) -> tuple[float, float]:
    """The point ``along_m`` in front of ``seat``'s front edge and ``across_m`` to its left (m)."""
    p = seat.pose.compose(Pose2D(seat.depth_m / 2.0 + along_m, across_m, 0.0))
    return point((p.x_m, p.y_m))


def _away_point(rng: np.random.Generator, hall: Hall, seats: list[Seat], min_m: float) -> tuple[float, float]:
    """A point at least ``min_m`` from every seat's centre (m)."""
    for _ in range(30):
        p = hall.uniform(rng, 0.8)
        if all(math.dist(p, (s.pose.x_m, s.pose.y_m)) >= min_m + s.width_m / 2 for s in seats):
            return point(p)
    raise Invalid("no point away from the seats")


def _spot(scene: Scene, draw: Callable[[], tuple[float, float]], what: str) -> tuple[float, float]:
    """The first of up to 10 points ``draw()`` gives with room to stand (clearance 0.35 m)."""
    for _ in range(10):
        p = draw()
        if scene.clearance_m(np.array([p]))[0] >= 0.35:
            return p
    raise Invalid(f"no room to stand {what}")


def _beat(
    kind: str, rng: np.random.Generator, scene: Scene, hall: Hall, seats: list[Seat], here: tuple[float, float]
) -> tuple[list[Action], tuple[float, float]]:
    """The script of one beat from ``here`` and where it ends (m)."""
    seat = seats[int(rng.integers(len(seats)))]
    if kind == "stop":
        goal = _spot(scene, lambda: _away_point(rng, hall, seats, 1.5), "away from the seats")
        return [walk(hall_route(scene, hall, rng, here, goal)), stand(uniform(rng, 1.0, 4.0))], goal
    if kind == "stop_at_seat":
        if rng.uniform() < 0.5:
            spot = _spot(
                scene,
                lambda: _in_front(seat, uniform(rng, 0.5, 1.1), uniform(rng, -0.5, 0.5) * seat.width_m),
                "at a seat",
            )
        else:
            side = 1 if rng.uniform() < 0.5 else -1
            spot = _spot(
                scene,
                lambda: _in_front(seat, uniform(rng, 0.05, 0.4), side * (seat.width_m / 2 + uniform(rng, 0.45, 0.8))),
                "beside a seat",
            )
        return [walk(hall_route(scene, hall, rng, here, spot)), stand(uniform(rng, 1.5, 5.0))], spot
    if kind == "turn_at":
        turn = _spot(
            scene, lambda: _in_front(seat, uniform(rng, 0.5, 0.9), uniform(rng, -0.3, 0.3) * seat.width_m), "to turn at"
        )
        inbound = math.atan2(turn[1] - here[1], turn[0] - here[0])
        for _ in range(20):
            goal = _spot(scene, lambda: _away_point(rng, hall, seats, 1.2), "away from the seats")
            outbound = math.atan2(goal[1] - turn[1], goal[0] - turn[0])
            if abs(math.remainder(outbound - inbound, 2 * math.pi)) >= math.radians(100):
                path = hall_route(scene, hall, rng, here, turn) + hall_route(scene, hall, rng, turn, goal)
                return [walk(path)], goal
        raise Invalid(f"no way to turn away at {seat.seat_id}")
    for _ in range(5):
        along = uniform(rng, 0.4, 0.9)
        a = _in_front(seat, along, -(seat.width_m / 2 + uniform(rng, 0.6, 1.2)))
        b = _in_front(seat, along, seat.width_m / 2 + uniform(rng, 0.6, 1.2))
        if rng.uniform() < 0.5:
            a, b = b, a
        if scene.walkable(densify([a, b])):
            break
    else:
        raise Invalid(f"no clear slow pass in front of {seat.seat_id}")
    return [walk(hall_route(scene, hall, rng, here, a)), walk([b], uniform(rng, 0.3, 0.6))], b


def hesitate(rng: np.random.Generator) -> Draft:
    """A target who stops, slows and turns at seats, then sits (perhaps after a stop, perhaps rising again) or leaves."""
    canvas, hall = hall_canvas(uniform(rng, 8.0, 14.0), uniform(rng, 6.0, 12.0))
    scatter_clutter(canvas, hall, rng, int(rng.integers(0, 3)))
    seats, walls = _seats(rng, canvas, hall)
    scene = Scene(canvas, seats, walls)
    others: list[PersonSpec] = []
    for k, s in enumerate(seats[: int(rng.integers(0, 3))]):
        side = 1 if rng.uniform() < 0.5 else -1
        spot = _in_front(s, uniform(rng, 0.0, 0.6), side * (s.width_m / 2 + uniform(rng, 0.7, 1.1)))
        if scene.clearance_m(np.array([spot]))[0] < 0.35:
            continue  # no room beside this seat
        others.append(person(f"bystander{k + 1}", pose(*spot, uniform(rng, -math.pi, math.pi)), [stand()]))
    centre = ((hall.x0_m + hall.x1_m) / 2.0, (hall.y0_m + hall.y1_m) / 2.0)
    robot, start = hall_starts(scene, hall, rng, centre)
    here = (start.x_m, start.y_m)
    script: list[Action] = []
    beats = [BEATS[int(rng.integers(len(BEATS)))] for _ in range(int(rng.integers(1, 3)))]
    for kind in beats:
        actions, here = _beat(kind, rng, scene, hall, seats, here)
        script += actions
    ending = "walks off"
    if rng.uniform() < 0.65:
        seat = seats[int(rng.integers(len(seats)))]
        limit = max(0.0, seat.width_m / 2 - 0.2)
        offset = float(rng.choice([-limit, 0.0, limit]))
        pre = approach_from(scene, seat, rng, 150.0, offset)
        script.append(walk(hall_route(scene, hall, rng, here, pre)))
        stop_first = rng.uniform() < 0.5
        if stop_first:
            script.append(stand(uniform(rng, 1.0, 3.0)))
        rises = rng.uniform() < 0.4
        script.append(sit(seat.seat_id, offset, uniform(rng, 3.0, 10.0) if rises else math.inf))
        ending = f"sits on {seat.seat_id}{' after a stop' if stop_first else ''}"
        if rises:
            step = seat.sitting_pose(offset).compose(Pose2D(0.8, 0.0, 0.0))  # first step off the seat
            off = point((step.x_m, step.y_m))
            goal = _spot(scene, lambda: _away_point(rng, hall, seats, 1.5), "away from the seats")
            script += [StandUp(), walk([off, *hall_route(scene, hall, rng, off, goal)]), stand()]
            ending += ", stands up and walks off"
    else:
        goal = _spot(scene, lambda: _away_point(rng, hall, seats, 1.5), "away from the seats")
        script += [walk(hall_route(scene, hall, rng, here, goal)), stand()]
    first = script[0]
    if not isinstance(first, Walk):
        raise Invalid("the target's script does not start with a walk")
    robot, start = facing_first(start, list(first.waypoints_xy_m))
    target = person("target", start, script)
    path = path_points(target, {s.seat_id: s for s in seats})
    others = [p for p in others if polyline_distance_m(path, (p.start.x_m, p.start.y_m)) >= PASSING_M + 0.05]
    summary = (
        f"{hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m hall, {len(seats)} seats, "
        f"{len(others)} bystander(s); the target: {', '.join(b.replace('_', ' ') for b in beats)}; then {ending}"
    )
    return make_draft(canvas, seats, robot, target, others, summary, tuple(walls), scene)
