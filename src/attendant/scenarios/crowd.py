"""The ``crowd`` family: a corridor or a hall with 3-8 other people, some of them walking real recorded paths.

Half the worlds are a corridor 3-5 m wide and 16-25 m long with 0-3 closed doors in its walls,
half a hall 10-15 m x 8-15 m with clutter and 0-2 closed doors; the target walks to a seat (a
chair or a 1.8 m bench against a wall) and sits. The others stand in groups of 2-3 facing each
other, or walk: in the corridor the other way (towards the robot's start) or across, in the
hall between two drawn points. :data:`~attendant.scenarios.replay.REPLAY_SHARE` of the walkers
are drawn to walk a real ETH/UCY path (:mod:`~attendant.scenarios.replay`; in the corridor
along it, 75 % of them the other way, in the hall turned any way); without the recordings, or when no piece fits, they keep the synthetic
walk drawn for them, so the world is otherwise the same. The draft records the slots and the
paths used (:attr:`~attendant.scenarios.checks.Draft.replayed`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from attendant.scenarios import replay
from attendant.scenarios.checks import Draft, Scene
from attendant.scenarios.doors import Door, corridor_door_niches, hall_door_niches
from attendant.scenarios.placing import (
    approach_from,
    corridor_starts,
    facing_first,
    hall_route,
    hall_starts,
    make_draft,
    side,
    uniform,
    wall_seat,
)
from attendant.scenarios.rooms import Corridor, corridor_canvas, hall_canvas, scatter_clutter
from attendant.scenarios.scripts import bench, chair, group, person, pose, sit, stand, walk
from attendant.world.scenario import PersonSpec


def crowd(rng: np.random.Generator) -> Draft:
    """Corridor or hall: 3-8 others walking the other way or across, some in standing groups of 2-3."""
    n_people = int(rng.integers(3, 9))
    others: list[PersonSpec] = []
    doors: list[Door] = []
    if rng.uniform() < 0.5:
        width = uniform(rng, 3.0, 5.0)
        canvas, corridor = corridor_canvas(width, [uniform(rng, 16.0, 25.0)], [], [])
        length = corridor.length_m
        s_seat = length - uniform(rng, 1.5, 3.5)
        seat = wall_seat(corridor, "seat1", s_seat, side(rng), None if rng.uniform() < 0.6 else 1.8)
        seats, walls = [seat], ("seat1",)
        doors += corridor_door_niches(canvas, corridor, rng, int(rng.integers(0, 4)), [s_seat, 0.6])
        scene = Scene(canvas, seats, walls)
        robot, start = corridor_starts(corridor, 0.6)
        half = width / 2.0
        target = person("target", start, [walk(corridor.waypoints(1.6, s_seat - uniform(rng, 0.5, 1.5))), sit("seat1")])
        replays = replay.ReplaySlots(scene, robot, target, seats)
        while len(others) < n_people:
            k = len(others) + 1
            roll = rng.uniform()
            if roll < 0.3 and n_people - len(others) >= 2:
                size = min(int(rng.integers(2, 4)), n_people - len(others))
                centre = corridor.point(uniform(rng, 4.0, length - 4.0), side(rng) * (half - 0.75))
                others += group(f"group{k}_", centre, size, rng)
                continue
            lane = uniform(rng, 0.6, half - 0.4) * side(rng)
            s0 = uniform(rng, 5.0, length - 0.8)
            a, b = corridor.point(s0, lane), corridor.point(0.4, lane)
            across = roll > 0.8
            if across:  # from one wall to the other, diagonally
                a, b = corridor.point(s0, half - 0.4), corridor.point(s0 - uniform(rng, 2, 5), -(half - 0.4))
            walker = person(
                f"person{k}",
                pose(*a, math.atan2(b[1] - a[1], b[0] - a[0])),
                [stand(uniform(rng, 0.5, 6.0)), walk([b]), stand()],
                uniform(rng, 0.8, 1.4),
            )
            if not across:
                heading = corridor.heading(0.0) + (math.pi if rng.uniform() < 0.75 else 0.0)
                place = replay.along_placement(_lane_point(corridor, s0), heading)
                walker = replays.maybe(rng, walker, [target, *others], place)
            others.append(walker)
        where = f"{width:.1f} m corridor, {length:.1f} m long"
    else:
        canvas, hall = hall_canvas(uniform(rng, 10.0, 15.0), uniform(rng, 8.0, 15.0))
        scatter_clutter(canvas, hall, rng, int(rng.integers(0, 4)))
        x, y, yaw = hall.wall_spot(rng, 0.45, 1.0)
        seat = chair("seat1", x, y, yaw) if rng.uniform() < 0.6 else bench("seat1", x, y, yaw, 1.8)
        seats, walls = [seat], ("seat1",)
        doors += hall_door_niches(canvas, hall, rng, int(rng.integers(0, 3)), [(x, y, seat.width_m / 2.0 + 0.3)])
        scene = Scene(canvas, seats, walls)
        hips = seat.sitting_pose()
        robot, start = hall_starts(scene, hall, rng, (hips.x_m, hips.y_m))
        pre = approach_from(scene, seat, rng, 60.0)
        path = hall_route(scene, hall, rng, (start.x_m, start.y_m), pre)
        robot, start = facing_first(start, path)
        target = person("target", start, [walk(path), sit("seat1")])
        replays = replay.ReplaySlots(scene, robot, target, seats)
        while len(others) < n_people:
            k = len(others) + 1
            if rng.uniform() < 0.3 and n_people - len(others) >= 2:
                size = min(int(rng.integers(2, 4)), n_people - len(others))
                others += group(f"group{k}_", hall.uniform(rng, 1.0), size, rng)
                continue
            a, b = hall.uniform(rng, 0.5), hall.uniform(rng, 0.5)
            legs = hall_route(scene, hall, rng, a, b)
            walker = person(
                f"person{k}",
                pose(*a, math.atan2(legs[0][1] - a[1], legs[0][0] - a[0])),
                [stand(uniform(rng, 0.5, 6.0)), walk(legs), stand()],
                uniform(rng, 0.8, 1.4),
            )
            others.append(replays.maybe(rng, walker, [target, *others], replay.anywhere_placement(hall)))
        where = f"{hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m hall"
    n_doors = f", {len(doors)} door(s)" if doors else ""
    summary = (
        f"{where}{n_doors}, {len(others)} other people; the target walks to {seat.kind.value} seat1 and sits"
        f"{replays.note()}"
    )
    return make_draft(
        canvas, seats, robot, target, others, summary, walls, scene, tuple(doors), replays.slots, tuple(replays.used)
    )


def _lane_point(corridor: Corridor, s_m: float) -> Callable[[np.random.Generator], tuple[float, float]]:
    """Draws a point ``s_m`` along ``corridor`` on any lane 0.4 m or more from its walls (m)."""
    half = corridor.width_m / 2.0

    def draw(rng: np.random.Generator) -> tuple[float, float]:
        return corridor.point(s_m, uniform(rng, -(half - 0.4), half - 0.4))

    return draw
