"""The draw of each family: a pure function of a numpy ``Generator`` to a :class:`~attendant.scenarios.checks.Draft`.

A draw builds the map, the seats, the robot's start (1 m behind the target, facing the
same way) and every person's script, and raises :class:`~attendant.scenarios.checks.Invalid`
for what only it can judge (a pass-by that does not pass close enough); the generic checks
(:func:`~attendant.scenarios.checks.check_draft`) run after it.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.scenarios.checks import Draft, Invalid, Scene, densify, seat_distance_m
from attendant.scenarios.rooms import (
    Canvas,
    Corridor,
    Hall,
    corridor_canvas,
    hall_canvas,
    niche,
    scatter_clutter,
    wall_clutter,
)
from attendant.scenarios.scripts import (
    bench,
    chair,
    episode_length_s,
    group,
    person,
    point,
    pose,
    route,
    seated_start,
    sit,
    stand,
    walk,
)
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import Action, PersonSpec, Sit, StandUp, Walk

FOLLOW_GAP_M = 1.0
"""How far the robot starts behind the target (m)."""


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A uniform draw in ``[lo, hi]``; :class:`Invalid` when the range is empty (the layout left no room)."""
    if lo > hi:
        raise Invalid(f"no room left: wanted a value in [{lo:.2f}, {hi:.2f}]")
    return float(rng.uniform(lo, hi))


def _starts(x_m: float, y_m: float, heading_rad: float) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts: the target at ``(x, y)``, the robot :data:`FOLLOW_GAP_M` behind."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return pose(x_m - FOLLOW_GAP_M * c, y_m - FOLLOW_GAP_M * s, heading_rad), pose(x_m, y_m, heading_rad)


def _corridor_starts(corridor: Corridor, s_m: float, lateral_m: float = 0.0) -> tuple[Pose2D, Pose2D]:
    x, y = corridor.point(s_m + FOLLOW_GAP_M, lateral_m)
    return _starts(x, y, corridor.heading(s_m + FOLLOW_GAP_M))


def _wall_seat(corridor: Corridor, seat_id: str, s_m: float, side: int, width_m: float | None) -> Seat:
    """A chair (``width_m`` None) or a bench with its back on the ``side`` wall at ``s_m``."""
    x, y, yaw = corridor.wall_spot(s_m, side, 0.45)
    return chair(seat_id, x, y, yaw) if width_m is None else bench(seat_id, x, y, yaw, width_m)


def _hall_route(
    scene: Scene, hall: Hall, rng: np.random.Generator, a: tuple[float, float], b: tuple[float, float]
) -> list[tuple[float, float]]:
    pts = route(a, b, scene.walkable, rng, lambda g: hall.uniform(g, 0.5))
    if pts is None:
        raise Invalid(f"no clear walk from ({a[0]:.1f}, {a[1]:.1f}) to ({b[0]:.1f}, {b[1]:.1f})")
    return [point(p) for p in pts]


def _approach_from(
    scene: Scene, seat: Seat, rng: np.random.Generator, max_side_deg: float, offset_m: float = 0.0
) -> tuple[float, float]:
    """A point 1.3-2.3 m from ``seat``, within ``max_side_deg`` of its facing, with a clear last stretch to it.

    The last stretch runs from this point to the seat's approach pose; up to 20 directions are tried.
    """
    hips = seat.sitting_pose(offset_m)
    a = seat.approach_pose(offset_m)
    for _ in range(20):
        phi = math.radians(_u(rng, -max_side_deg, max_side_deg))
        r = _u(rng, 1.3, 2.3)
        pre = point((hips.x_m + r * math.cos(hips.yaw_rad + phi), hips.y_m + r * math.sin(hips.yaw_rad + phi)))
        if scene.walkable(densify([pre, (a.x_m, a.y_m)])):
            return pre
    raise Invalid(f"no clear approach to {seat.seat_id}")


def _facing_first(start: Pose2D, path: list[tuple[float, float]]) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts turned to face the first waypoint of ``path`` (the robot behind)."""
    return _starts(start.x_m, start.y_m, math.atan2(path[0][1] - start.y_m, path[0][0] - start.x_m))


def _hall_starts(
    scene: Scene, hall: Hall, rng: np.random.Generator, toward: tuple[float, float]
) -> tuple[Pose2D, Pose2D]:
    """The robot's and the target's starts in a hall, the target heading roughly ``toward`` a point (m)."""
    for _ in range(20):
        x, y = hall.uniform(rng, 1.0)
        robot, start = _starts(x, y, math.atan2(toward[1] - y, toward[0] - x) + _u(rng, -0.5, 0.5))
        if scene.clearance_m(np.array([[robot.x_m, robot.y_m], [start.x_m, start.y_m]])).min() >= 0.6:
            return robot, start
    raise Invalid("no clear start for the robot and the target")


def _draft(
    canvas: Canvas,
    seats: list[Seat],
    robot: Pose2D,
    target: PersonSpec,
    others: list[PersonSpec],
    summary: str,
    wall_seats: tuple[str, ...] = (),
    scene: Scene | None = None,
) -> Draft:
    """The draft of a finished draw; ``scene``: its :class:`Scene`, if made after the last change to the map."""
    seat_map = {s.seat_id: s for s in seats}
    duration = episode_length_s(target, seat_map)
    return Draft(canvas, tuple(seats), robot, target, tuple(others), duration, summary, wall_seats, scene)


def open_room(rng: np.random.Generator) -> Draft:
    """A free-standing chair or two in an open room up to 15 m x 15 m with clutter; any approach side."""
    canvas, hall = hall_canvas(_u(rng, 6.0, 15.0), _u(rng, 6.0, 15.0))
    area = (hall.x1_m - hall.x0_m) * (hall.y1_m - hall.y0_m)
    clutter = scatter_clutter(canvas, hall, rng, int(rng.integers(2, 3 + int(area // 40))))
    seats = [
        chair(f"chair{k + 1}", *hall.uniform(rng, 1.2), _u(rng, -math.pi, math.pi))
        for k in range(int(rng.integers(1, 3)))
    ]
    scene = Scene(canvas, seats)
    robot, start = _hall_starts(scene, hall, rng, ((hall.x0_m + hall.x1_m) / 2.0, (hall.y0_m + hall.y1_m) / 2.0))
    seat = seats[int(rng.integers(len(seats)))]
    pre = _approach_from(scene, seat, rng, 150.0)
    path = _hall_route(scene, hall, rng, (start.x_m, start.y_m), pre)
    robot, start = _facing_first(start, path)
    target = person("target", start, [walk(path), sit(seat.seat_id)])
    others: list[PersonSpec] = []
    for k in range(int(rng.integers(0, 3))):
        a = hall.uniform(rng, 0.6)
        if rng.uniform() < 0.5:
            others.append(person(f"person{k + 1}", pose(*a, _u(rng, -math.pi, math.pi)), [stand()]))
        else:
            b = hall.uniform(rng, 0.6)
            legs = _hall_route(scene, hall, rng, a, b)
            start_p = pose(*a, math.atan2(legs[0][1] - a[1], legs[0][0] - a[0]))
            others.append(person(f"person{k + 1}", start_p, [stand(_u(rng, 0.5, 8.0)), walk(legs), stand()]))
    summary = (
        f"{hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m room, {len(clutter)} obstacles, "
        f"{len(seats)} chair(s); the target sits on {seat.seat_id}"
    )
    return _draft(canvas, seats, robot, target, others, summary, (), scene)


def turn_back(rng: np.random.Generator) -> Draft:
    """Corridor: the target walks on, turns back and walks past the robot, then goes on or sits behind it."""
    width = _u(rng, 1.8, 3.5)
    s_seat = _u(rng, 1.0, 3.0)
    s_robot = s_seat + _u(rng, 1.5, 3.0)
    s_turn = s_robot + FOLLOW_GAP_M + _u(rng, 4.0, 8.0)
    length = s_turn + _u(rng, 1.5, 4.0)
    branches = [(0, _u(rng, s_robot + 2.0, length - 1.5), 1 if rng.uniform() < 0.5 else -1, _u(rng, 2.0, 4.0))]
    canvas, corridor = corridor_canvas(width, [length], [], branches if rng.uniform() < 0.4 else [])
    half = width / 2.0
    lane = _u(rng, -0.3, 0.3) * max(half - 0.5, 0.0)
    back_side = 1 if lane < 0 else -1  # back on the other half of the corridor, past the robot
    back_lane = back_side * max(half - _u(rng, 0.55, 0.75), 0.3)
    seat = _wall_seat(corridor, "seat1", s_seat, -back_side, None if rng.uniform() < 0.6 else _u(rng, 1.5, 2.0))
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [s_seat, s_robot, s_turn, s_turn - 0.6])
    robot, start = _corridor_starts(corridor, s_robot, lane)
    script: list[Action] = [walk(corridor.waypoints(s_robot + FOLLOW_GAP_M, s_turn, lane))]
    sits_behind = rng.uniform() < 0.5
    if sits_behind:
        script += [
            walk([corridor.point(s_turn - 0.6, back_lane), corridor.point(s_seat + 1.2, back_lane)]),
            sit("seat1"),
        ]
    else:
        script += [walk([corridor.point(s_turn - 0.6, back_lane), corridor.point(0.3, back_lane)]), stand()]
    target = person("target", start, script)
    end = "sits on the seat behind the robot" if sits_behind else "walks on past the robot"
    summary = (
        f"{width:.1f} m corridor, {length:.1f} m long; the target turns back {s_turn - s_robot - 1:.1f} m on and {end}"
    )
    return _draft(canvas, [seat], robot, target, [], summary, ("seat1",))


def stand_up(rng: np.random.Generator) -> Draft:
    """The target sits, stands up after 5-60 s, walks on and sits elsewhere."""
    width = _u(rng, 2.0, 4.0)
    legs = [_u(rng, 8.0, 14.0)]
    turns: list[int] = []
    if rng.uniform() < 0.5:
        legs.append(_u(rng, 6.0, 10.0))
        turns.append(1 if rng.uniform() < 0.5 else -1)
    canvas, corridor = corridor_canvas(width, legs, turns, [])
    length = corridor.length_m
    s_robot = 0.6
    corners = corridor.corners()

    def away_from_turns(lo: float, hi: float) -> float:
        for _ in range(10):
            s = _u(rng, lo, hi)
            if all(abs(s - c) >= width / 2.0 + 1.0 for c in corners):
                return s
        raise Invalid("a seat would stand in the turn")

    s_a = away_from_turns(4.0, max(4.5, 0.45 * length))
    s_b = away_from_turns(max(s_a + 3.0, 0.55 * length), length - 1.2)
    side_a, side_b = (1 if rng.uniform() < 0.5 else -1 for _ in range(2))
    seat_a = _wall_seat(corridor, "seat1", s_a, side_a, None if rng.uniform() < 0.5 else _u(rng, 1.5, 2.2))
    seat_b = _wall_seat(corridor, "seat2", s_b, side_b, None if rng.uniform() < 0.5 else _u(rng, 1.5, 2.2))
    seats = [seat_a, seat_b]
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [s_a, s_b, s_robot])
    robot, start = _corridor_starts(corridor, s_robot)
    seated_s = _u(rng, 5.0, 60.0)
    script: list[Action] = [
        walk(corridor.waypoints(s_robot + FOLLOW_GAP_M, s_a - _u(rng, 0.3, 1.2))),
        sit("seat1", duration_s=seated_s),
        StandUp(),
        walk([corridor.point(s_a), *corridor.waypoints(s_a + 1.0, s_b - _u(rng, 0.3, 1.2))]),
        sit("seat2"),
    ]
    target = person("target", start, script)
    summary = (
        f"{width:.1f} m corridor{' with an L-turn' if turns else ''}; the target sits on seat1 for {seated_s:.0f} s, "
        "stands up, walks on and sits on seat2"
    )
    return _draft(canvas, seats, robot, target, [], summary, ("seat1", "seat2"))


def crowd(rng: np.random.Generator) -> Draft:
    """Corridor or hall: 3-8 others walking the other way or across, some in standing groups of 2-3."""
    n_people = int(rng.integers(3, 9))
    others: list[PersonSpec] = []
    scene: Scene | None = None
    if rng.uniform() < 0.5:
        width = _u(rng, 3.0, 5.0)
        canvas, corridor = corridor_canvas(width, [_u(rng, 16.0, 25.0)], [], [])
        length = corridor.length_m
        s_seat = length - _u(rng, 1.5, 3.5)
        seat = _wall_seat(
            corridor, "seat1", s_seat, 1 if rng.uniform() < 0.5 else -1, None if rng.uniform() < 0.6 else 1.8
        )
        seats, walls = [seat], ("seat1",)
        robot, start = _corridor_starts(corridor, 0.6)
        half = width / 2.0
        target = person("target", start, [walk(corridor.waypoints(1.6, s_seat - _u(rng, 0.5, 1.5))), sit("seat1")])
        while len(others) < n_people:
            k = len(others) + 1
            roll = rng.uniform()
            if roll < 0.3 and n_people - len(others) >= 2:
                size = min(int(rng.integers(2, 4)), n_people - len(others))
                side = 1 if rng.uniform() < 0.5 else -1
                centre = corridor.point(_u(rng, 4.0, length - 4.0), side * (half - 0.75))
                others += group(f"group{k}_", centre, size, rng)
            else:
                lane = _u(rng, 0.6, half - 0.4) * (1 if rng.uniform() < 0.5 else -1)
                s0 = _u(rng, 5.0, length - 0.8)
                a, b = corridor.point(s0, lane), corridor.point(0.4, lane)
                if roll > 0.8:  # across: from one wall to the other, diagonally
                    a, b = corridor.point(s0, half - 0.4), corridor.point(s0 - _u(rng, 2, 5), -(half - 0.4))
                others.append(
                    person(
                        f"person{k}",
                        pose(*a, math.atan2(b[1] - a[1], b[0] - a[0])),
                        [stand(_u(rng, 0.5, 6.0)), walk([b]), stand()],
                        _u(rng, 0.8, 1.4),
                    )
                )
        place = f"{width:.1f} m corridor, {length:.1f} m long"
    else:
        canvas, hall = hall_canvas(_u(rng, 10.0, 15.0), _u(rng, 8.0, 15.0))
        scatter_clutter(canvas, hall, rng, int(rng.integers(0, 4)))
        x, y, yaw = hall.wall_spot(rng, 0.45, 1.0)
        seat = chair("seat1", x, y, yaw) if rng.uniform() < 0.6 else bench("seat1", x, y, yaw, 1.8)
        seats, walls = [seat], ("seat1",)
        scene = Scene(canvas, seats, walls)
        hips = seat.sitting_pose()
        robot, start = _hall_starts(scene, hall, rng, (hips.x_m, hips.y_m))
        pre = _approach_from(scene, seat, rng, 60.0)
        path = _hall_route(scene, hall, rng, (start.x_m, start.y_m), pre)
        robot, start = _facing_first(start, path)
        target = person("target", start, [walk(path), sit("seat1")])
        while len(others) < n_people:
            k = len(others) + 1
            if rng.uniform() < 0.3 and n_people - len(others) >= 2:
                size = min(int(rng.integers(2, 4)), n_people - len(others))
                others += group(f"group{k}_", hall.uniform(rng, 1.0), size, rng)
            else:
                a, b = hall.uniform(rng, 0.5), hall.uniform(rng, 0.5)
                legs = _hall_route(scene, hall, rng, a, b)
                others.append(
                    person(
                        f"person{k}",
                        pose(*a, math.atan2(legs[0][1] - a[1], legs[0][0] - a[0])),
                        [stand(_u(rng, 0.5, 6.0)), walk(legs), stand()],
                        _u(rng, 0.8, 1.4),
                    )
                )
        place = f"{hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m hall"
    summary = f"{place}, {len(others)} other people; the target walks to {seat.kind.value} seat1 and sits"
    return _draft(canvas, seats, robot, target, others, summary, walls, scene)


def bench_family(rng: np.random.Generator) -> Draft:
    """A bench against a wall with 1-2 bystanders sitting or standing at it; the target sits at an end or the middle."""
    canvas, hall = hall_canvas(_u(rng, 6.0, 12.0), _u(rng, 5.0, 10.0))
    width = _u(rng, 1.5, 2.4)
    x, y, yaw = hall.wall_spot(rng, 0.45, width / 2.0 + 0.8)
    seat = bench("bench1", x, y, yaw, width)
    seats = [seat]
    scatter_clutter(canvas, hall, rng, int(rng.integers(0, 4)))
    limit = width / 2.0 - 0.2
    places = {"left end": limit, "middle": 0.0, "right end": -limit}
    where = list(places)[int(rng.integers(3))]
    offset = places[where]
    others: list[PersonSpec] = []
    taken = [offset]
    for k in range(int(rng.integers(1, 3))):
        if rng.uniform() < 0.5:
            free = [o for o in np.linspace(-limit, limit, 7) if all(abs(o - t) >= 0.6 for t in taken)]
            if not free:
                continue
            o = float(free[int(rng.integers(len(free)))])
            taken.append(o)
            others.append(seated_start(f"bystander{k + 1}", seat, o))
        else:
            side = 1 if rng.uniform() < 0.5 else -1
            spot = seat.pose.compose(Pose2D(_u(rng, 0.1, 0.7), side * (width / 2.0 + _u(rng, 0.4, 0.9)), 0.0))
            others.append(person(f"bystander{k + 1}", pose(spot.x_m, spot.y_m, _u(rng, -math.pi, math.pi)), [stand()]))
    scene = Scene(canvas, seats, ("bench1",))
    hips = seat.sitting_pose(offset)
    robot, start = _hall_starts(scene, hall, rng, (hips.x_m, hips.y_m))
    pre = _approach_from(scene, seat, rng, 60.0, offset)
    path = _hall_route(scene, hall, rng, (start.x_m, start.y_m), pre)
    robot, start = _facing_first(start, path)
    target = person("target", start, [walk(path), sit("bench1", offset)])
    n_sit = sum(1 for p in others if isinstance(p.script[0], Sit))
    summary = (
        f"{width:.1f} m bench in a {hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m room, "
        f"{n_sit} bystander(s) sitting, {len(others) - n_sit} standing; the target sits at the {where}"
    )
    return _draft(canvas, seats, robot, target, others, summary, ("bench1",), scene)


PASS_MODES = ("slow", "close", "stop_beside")
"""How the target walks past a seat in ``pass_by``."""


def pass_by(rng: np.random.Generator) -> Draft:
    """The target walks past seats without sitting: slowing, passing within 0.3-0.5 m, or stopping beside one."""
    width = _u(rng, 2.2, 4.0)
    canvas, corridor = corridor_canvas(width, [_u(rng, 12.0, 20.0)], [], [])
    length = corridor.length_m
    s_seats = [_u(rng, 4.0, 7.0)]
    for _ in range(int(rng.integers(0, 3))):
        if s_seats[-1] + 5.0 < length - 2.5:
            s_seats.append(_u(rng, s_seats[-1] + 2.5, min(s_seats[-1] + 5.0, length - 2.5)))
    n = len(s_seats)
    sides = [1 if rng.uniform() < 0.5 else -1 for _ in range(n)]
    seats = [
        _wall_seat(corridor, f"seat{k + 1}", s, side, None if rng.uniform() < 0.6 else 1.5)
        for k, (s, side) in enumerate(zip(s_seats, sides, strict=True))
    ]
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [*s_seats, 0.6])
    robot, start = _corridor_starts(corridor, 0.6)
    k = int(rng.integers(n))
    seat, s_seat, side = seats[k], s_seats[k], sides[k]
    mode = PASS_MODES[int(rng.integers(len(PASS_MODES)))]
    half = width / 2.0
    front = half - 0.03 - 0.45  # lateral offset of the seat's front edge, on its side (m)
    script: list[Action]
    if mode == "close":
        gap = _u(rng, 0.31, 0.49)
        lane = side * (front - gap)
        script = [
            walk([corridor.point(s_seat - 1.8)]),
            walk(
                [
                    corridor.point(s_seat - seat.width_m / 2.0 - 0.2, lane),
                    corridor.point(s_seat + seat.width_m / 2.0 + 0.2, lane),
                ]
            ),
            walk([corridor.point(s_seat + 1.8), corridor.point(length - 0.4)]),
            stand(),
        ]
    elif mode == "slow":
        lane = side * (front - _u(rng, 0.5, 0.9))
        script = [
            walk([corridor.point(s_seat - 1.5, lane)]),
            walk([corridor.point(s_seat + 1.5, lane)], _u(rng, 0.3, 0.6)),
            walk([corridor.point(length - 0.4)]),
            stand(),
        ]
    else:
        # beside the seat along the wall, just past its end
        s_spot = s_seat + seat.width_m / 2.0 + _u(rng, 0.35, 0.7)
        spot = corridor.point(s_spot, side * (half - 0.35))
        script = [
            walk([corridor.point(s_seat - 1.5), corridor.point(s_spot), spot]),
            stand(_u(rng, 2.0, 8.0)),
            walk([corridor.point(length - 0.4)]),
            stand(),
        ]
    target = person("target", start, script)
    path = densify([(start.x_m, start.y_m)] + [p for a in script if isinstance(a, Walk) for p in a.waypoints_xy_m])
    closest = float(seat_distance_m(seat, path).min())
    if mode == "close" and not 0.3 <= closest <= 0.5:
        raise Invalid(f"the close pass keeps {closest:.2f} m from the seat, not 0.3-0.5 m")
    summary = f"{width:.1f} m corridor, {n} seat(s); the target passes {seat.seat_id} ({mode.replace('_', ' ')}, closest {closest:.2f} m) without sitting"
    return _draft(canvas, seats, robot, target, [], summary, tuple(s.seat_id for s in seats))


def cramped(rng: np.random.Generator) -> Draft:
    """A seat in a corner or a niche of a narrow corridor (1.8-2.5 m) with L-turns."""
    width = _u(rng, 1.8, 2.5)
    n_legs = int(rng.integers(2, 4))
    legs = [_u(rng, 5.0, 10.0) for _ in range(n_legs)]
    turn = 1 if rng.uniform() < 0.5 else -1
    turns = [turn if i % 2 == 0 or rng.uniform() < 0.5 else -turn for i in range(n_legs - 1)]
    canvas, corridor = corridor_canvas(width, legs, turns, [], border_m=1.0)
    half = width / 2.0
    corners = corridor.corners()
    in_niche = rng.uniform() < 0.5
    if in_niche:
        ends = [0.0, *corners, corridor.length_m]
        i = int(rng.integers(len(ends) - 1))
        s_seat = _u(rng, max(3.5, ends[i] + half + 0.8), ends[i + 1] - half - 0.8)
        side = 1 if rng.uniform() < 0.5 else -1
        depth = _u(rng, 0.55, 0.7)
        niche(canvas, corridor, s_seat, side, _u(rng, 0.8, 1.1), depth)
        x, y = corridor.point(s_seat, side * (half + depth - 0.03 - 0.225))
        seat = chair("seat1", x, y, corridor.heading(s_seat) - side * math.pi / 2.0)
        where = "in a niche"
    else:
        c = corners[int(rng.integers(len(corners)))]
        i = corners.index(c)
        outer = -turns[i]  # the outer wall of the turn is on the side away from it
        s_seat = c - half + 0.03 + 0.225 + 0.02  # touching the end wall of the leg before the turn
        seat = _wall_seat(corridor, "seat1", s_seat, outer, None)
        where = "in the outer corner of a turn"
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 2)) if width > 2.1 else 0, [s_seat, 0.6])
    robot, start = _corridor_starts(corridor, 0.6)
    target = person("target", start, [walk(corridor.waypoints(1.6, s_seat - _u(rng, 0.2, 0.8))), sit("seat1")])
    summary = f"{width:.1f} m corridor with {n_legs - 1} L-turn(s); the target sits on a chair {where}"
    return _draft(canvas, [seat], robot, target, [], summary, () if in_niche else ("seat1",))
