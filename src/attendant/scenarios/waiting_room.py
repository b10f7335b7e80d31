"""The ``waiting_room`` family: rows of chairs behind a doorway, some taken; the target walks in and sits on a free one.

A hall 8-13 m x 5-10 m is split by a partition wall (0.12-0.25 m thick), across its longer
side, into an anteroom 2.5-4 m deep and the waiting room, joined by a doorway 0.9-1.3 m wide
(:mod:`~attendant.scenarios.doors`). The waiting room holds 1-3 rows of 3-6 chairs side by
side (7-15 cm apart): one with its back to a wall, in 60 % of the worlds a free-standing row
facing any way, in 30 % a second wall row; 0-2 plants, bins or tables and 0-1 closed doors in
the outer walls. 0-4 people already sit in the rows (they start at their chair and are seated
within about 3 s), 0-1 stands in the anteroom. The target starts in the anteroom, walks through
the doorway and sits on a free chair approached from within 50 deg of its facing: half of the
time one with a sitter beside it (the hard case: which of two neighbouring chairs?).
"""

from __future__ import annotations

import math

import numpy as np

from attendant.scenarios.checks import PASSING_M, Draft, Invalid, Scene, path_points, polyline_distance_m
from attendant.scenarios.doors import Door, door_keep_clear, hall_door_niches, partition
from attendant.scenarios.placing import (
    approach_from,
    facing_first,
    hall_starts,
    make_draft,
    room_point,
    through_door,
    uniform,
)
from attendant.scenarios.rooms import Hall, hall_canvas, scatter_clutter
from attendant.scenarios.scripts import ROW_PITCH_M, chair_row, person, pose, seated_start, sit, stand, walk
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import PersonSpec

ROW_GAP_M = 1.6
"""Least distance (m) between the centres of chairs of different rows: room to walk between them."""


def _wall_row(
    rng: np.random.Generator, room: Hall, prefix: str, count: int, pitch_m: float, taken: list[Seat]
) -> list[Seat] | None:
    """A row with its back to a wall of ``room`` drawn at random, or None if it comes near ``taken``.

    A row too long for the room's shorter wall is shortened to fit (None below 3 chairs).
    """
    shorter = min(room.x1_m - room.x0_m, room.y1_m - room.y0_m)
    count = min(count, math.floor((shorter - 0.7) / pitch_m))
    if count < 3:
        return None
    x, y, yaw = room.wall_spot(rng, 0.45, count * pitch_m / 2.0 + 0.3)
    row = chair_row(prefix, x, y, yaw, count, pitch_m)
    return row if _apart(row, taken) else None


def _apart(row: list[Seat], taken: list[Seat]) -> bool:
    return all(math.dist((a.pose.x_m, a.pose.y_m), (b.pose.x_m, b.pose.y_m)) >= ROW_GAP_M for a in row for b in taken)


def _rows(rng: np.random.Generator, room: Hall) -> tuple[list[list[Seat]], list[str]]:
    """The rows of chairs and the ids of those against a wall; :class:`Invalid` without the first row."""
    rows: list[list[Seat]] = []
    walls: list[str] = []
    pitch = uniform(rng, *ROW_PITCH_M)
    first = _wall_row(rng, room, "row1_", int(rng.integers(3, 7)), pitch, [])
    if first is None:
        raise Invalid("no wall for the first row")
    rows.append(first)
    walls += [s.seat_id for s in first]
    if rng.uniform() < 0.6:
        n = int(rng.integers(3, 7))
        margin = 1.0 + n * pitch / 2.0
        fits = min(room.x1_m - room.x0_m, room.y1_m - room.y0_m) >= 2.0 * margin
        for _ in range(10 if fits else 0):
            centre = room.uniform(rng, margin)
            row = chair_row(f"row{len(rows) + 1}_", *centre, uniform(rng, -math.pi, math.pi), n, pitch)
            if _apart(row, [s for r in rows for s in r]):
                rows.append(row)
                break
    if rng.uniform() < 0.3:
        extra = _wall_row(
            rng, room, f"row{len(rows) + 1}_", int(rng.integers(3, 7)), pitch, [s for r in rows for s in r]
        )
        if extra is not None:
            rows.append(extra)
            walls += [s.seat_id for s in extra]
    return rows, walls


def waiting_room(rng: np.random.Generator) -> Draft:
    """Rows of chairs in a room behind a doorway, some taken; the target walks in and sits on a free chair."""
    canvas, hall = hall_canvas(uniform(rng, 8.0, 13.0), uniform(rng, 5.0, 10.0))
    ante_first = rng.uniform() < 0.5
    depth = uniform(rng, 2.5, 4.0) / max(hall.x1_m - hall.x0_m, hall.y1_m - hall.y0_m)
    cut = (depth, depth) if ante_first else (1.0 - depth, 1.0 - depth)
    door, first, second = partition(canvas, hall, rng, cut)
    ante, room = (first, second) if ante_first else (second, first)
    rows, walls = _rows(rng, room)
    seats = [s for r in rows for s in r]
    keep = door_keep_clear([door], 1.2) + [(s.pose.x_m, s.pose.y_m, 1.2) for s in seats]
    scatter_clutter(canvas, room, rng, int(rng.integers(0, 3)), keep)
    wall_chairs = [(s.pose.x_m, s.pose.y_m, 0.6) for s in seats if s.seat_id in walls]
    ends = [(door.x_m, door.y_m, 2.0)]
    doors: list[Door] = [door, *hall_door_niches(canvas, hall, rng, int(rng.integers(0, 2)), wall_chairs + ends)]
    scene = Scene(canvas, seats, walls)
    # who sits where: 0-4 sitters, never every chair
    order = rng.permutation(len(seats))
    n_sit = min(int(rng.integers(0, 5)), len(seats) - 1)
    taken = {seats[int(i)].seat_id for i in order[:n_sit]}
    others: list[PersonSpec] = [seated_start(f"sitter{k + 1}", seats[int(i)], 0.0) for k, i in enumerate(order[:n_sit])]
    free = [s for s in seats if s.seat_id not in taken]
    beside = [s for s in free if any(n.seat_id in taken for n in _neighbours(s, rows))]
    hard = bool(beside) and rng.uniform() < 0.5
    choice = beside if hard else free
    seat = choice[int(rng.integers(len(choice)))]
    robot, start = hall_starts(scene, ante, rng, (door.x_m, door.y_m))
    pre = approach_from(scene, seat, rng, 50.0)
    path = through_door(scene, door, rng, (start.x_m, start.y_m), ante, pre, room)
    robot, start = facing_first(start, path)
    target = person("target", start, [walk(path), sit(seat.seat_id)])
    if rng.uniform() < 0.5:
        standing = _standing_spot(rng, scene, ante, target, seats, robot)
        if standing is not None:
            others.append(person("standing1", pose(*standing, uniform(rng, -math.pi, math.pi)), [stand()]))
    sizes = "+".join(str(len(r)) for r in rows)
    n_next = sum(n.seat_id in taken for n in _neighbours(seat, rows))
    summary = (
        f"{room.x1_m - room.x0_m:.1f} m x {room.y1_m - room.y0_m:.1f} m waiting room behind a "
        f"{door.width_m:.1f} m doorway, rows of {sizes} chairs, {n_sit} sitting; the target walks in and sits on "
        f"{seat.seat_id} ({n_next} neighbour(s) taken)"
    )
    return make_draft(canvas, seats, robot, target, others, summary, tuple(walls), scene, tuple(doors))


def _standing_spot(
    rng: np.random.Generator, scene: Scene, ante: Hall, target: PersonSpec, seats: list[Seat], robot: Pose2D
) -> tuple[float, float] | None:
    """A spot in the anteroom clear of the target's path and of the robot's and the target's starts (m), or None."""
    path = path_points(target, {s.seat_id: s for s in seats})
    for _ in range(10):
        spot = room_point(rng, ante, 0.6)
        far = polyline_distance_m(path, spot) >= PASSING_M + 0.1
        clear = math.dist(spot, (robot.x_m, robot.y_m)) >= 1.0 and scene.clearance_m(np.array([spot]))[0] >= 0.4
        if far and clear and math.dist(spot, (target.start.x_m, target.start.y_m)) >= 0.8:
            return spot
    return None


def _neighbours(seat: Seat, rows: list[list[Seat]]) -> list[Seat]:
    """The chairs right beside ``seat`` in its row."""
    for row in rows:
        ids = [s.seat_id for s in row]
        if seat.seat_id in ids:
            k = ids.index(seat.seat_id)
            return [row[j] for j in (k - 1, k + 1) if 0 <= j < len(row)]
    return []
