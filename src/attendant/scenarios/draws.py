"""The draws of the corridor, room and bench families: pure functions of a numpy ``Generator`` to a draft.

A draw builds the map, the seats, the robot's start (1 m behind the target, facing the
same way) and every person's script, and raises :class:`~attendant.scenarios.checks.Invalid`
for what only it can judge (a pass-by that does not pass close enough); the generic checks
(:func:`~attendant.scenarios.checks.check_draft`) run after it. The other families have their
own modules (:mod:`~attendant.scenarios.crowd`, :mod:`~attendant.scenarios.hesitate`,
:mod:`~attendant.scenarios.waiting_room`).
"""

from __future__ import annotations

import math

import numpy as np

from attendant.scenarios import replay
from attendant.scenarios.checks import Draft, Invalid, Scene, densify, seat_distance_m
from attendant.scenarios.doors import Door, corridor_door_niches, door_keep_clear, hall_door_niches, partition
from attendant.scenarios.placing import (
    FOLLOW_GAP_M,
    approach_from,
    corridor_starts,
    facing_first,
    hall_route,
    hall_starts,
    make_draft,
    room_point,
    side,
    through_door,
    uniform,
    wall_seat,
)
from attendant.scenarios.rooms import Hall, corridor_canvas, hall_canvas, niche, scatter_clutter, wall_clutter
from attendant.scenarios.scripts import (
    ROW_PITCH_M,
    bench,
    chair,
    chair_row,
    person,
    pose,
    seated_start,
    sit,
    stand,
    walk,
)
from attendant.types import Pose2D
from attendant.world.scenario import Action, PersonSpec, Sit, StandUp, Walk


def _doors_note(doors: list[Door]) -> str:
    """The summary's words on a map's closed doors ('' for none)."""
    closed = sum(not d.open for d in doors)
    return f", {closed} door(s) in the walls" if closed else ""


def open_room(rng: np.random.Generator) -> Draft:
    """Free-standing chairs (1-2, or a row of 3-4) in a room up to 15 m x 15 m with clutter; any approach side.

    In 35 % of the worlds a partition wall with a doorway splits the room in two: the target
    starts in one and walks through the doorway to the chairs in the other. 0-2 others stand
    or walk (walkers may walk a real recorded path, :mod:`~attendant.scenarios.replay`).
    """
    canvas, hall = hall_canvas(uniform(rng, 6.0, 15.0), uniform(rng, 6.0, 15.0))
    doors: list[Door] = []
    rooms = [hall]
    if rng.uniform() < 0.35:
        door, first, second = partition(canvas, hall, rng)
        doors.append(door)
        rooms = [first, second] if rng.uniform() < 0.5 else [second, first]
    keep = door_keep_clear(doors)
    clutter: list[str] = []
    for room in rooms:
        area = (room.x1_m - room.x0_m) * (room.y1_m - room.y0_m)
        least = 2 if len(rooms) == 1 else 1
        clutter += scatter_clutter(canvas, room, rng, int(rng.integers(least, least + 1 + int(area // 40))), keep)
    seat_room = rooms[-1]
    in_row = rng.uniform() < 0.3
    if in_row:
        n, pitch = int(rng.integers(3, 5)), uniform(rng, *ROW_PITCH_M)
        centre = room_point(rng, seat_room, 1.2 + n * pitch / 2.0)
        seats = chair_row("chair", *centre, uniform(rng, -math.pi, math.pi), n, pitch)
    else:
        seats = [
            chair(f"chair{k + 1}", *room_point(rng, seat_room, 1.2), uniform(rng, -math.pi, math.pi))
            for k in range(int(rng.integers(1, 3)))
        ]
    ends = [(p[0], p[1], 1.0) for d in doors for p in _partition_ends(d, hall)]
    doors += hall_door_niches(canvas, hall, rng, int(rng.integers(0, 3)), ends)
    scene = Scene(canvas, seats)
    aim = (
        (doors[0].x_m, doors[0].y_m)
        if len(rooms) > 1
        else ((hall.x0_m + hall.x1_m) / 2.0, (hall.y0_m + hall.y1_m) / 2.0)
    )
    robot, start = hall_starts(scene, rooms[0], rng, aim)
    seat = seats[int(rng.integers(len(seats)))]
    pre = approach_from(scene, seat, rng, 60.0 if in_row else 150.0)
    here = (start.x_m, start.y_m)
    if len(rooms) > 1:
        path = through_door(scene, doors[0], rng, here, rooms[0], pre, rooms[1])
    else:
        path = hall_route(scene, hall, rng, here, pre)
    robot, start = facing_first(start, path)
    target = person("target", start, [walk(path), sit(seat.seat_id)])
    replays = replay.ReplaySlots(scene, robot, target, seats)
    others: list[PersonSpec] = []
    for k in range(int(rng.integers(0, 3))):
        room = rooms[int(rng.integers(len(rooms)))]
        a = room_point(rng, room, 0.6)
        if rng.uniform() < 0.5:
            others.append(person(f"person{k + 1}", pose(*a, uniform(rng, -math.pi, math.pi)), [stand()]))
            continue
        legs = hall_route(scene, room, rng, a, room_point(rng, room, 0.6))
        start_p = pose(*a, math.atan2(legs[0][1] - a[1], legs[0][0] - a[0]))
        walker = person(f"person{k + 1}", start_p, [stand(uniform(rng, 0.5, 8.0)), walk(legs), stand()])
        place = replay.anywhere_placement(room)
        others.append(replays.maybe(rng, walker, [target, *others], place))
    chairs = f"a row of {len(seats)} chairs" if in_row else f"{len(seats)} chair(s)"
    split = f" split by a wall with a {doors[0].width_m:.1f} m doorway" if len(rooms) > 1 else ""
    summary = (
        f"{hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m room{split}{_doors_note(doors)}, "
        f"{len(clutter)} obstacles, {chairs}; the target sits on {seat.seat_id}{replays.note()}"
    )
    return make_draft(
        canvas, seats, robot, target, others, summary, (), scene, tuple(doors), replays.slots, tuple(replays.used)
    )


def _partition_ends(door: Door, hall: Hall) -> list[tuple[float, float]]:
    """Where a doorway's partition wall meets the outer walls of ``hall`` (m): no door niche goes there."""
    if abs(math.cos(door.normal_rad)) > 0.5:  # a wall parallel to y
        return [(door.x_m, hall.y0_m), (door.x_m, hall.y1_m)]
    return [(hall.x0_m, door.y_m), (hall.x1_m, door.y_m)]


def turn_back(rng: np.random.Generator) -> Draft:
    """Corridor: the target walks on, turns back and walks past the robot, then goes on or sits behind it."""
    width = uniform(rng, 1.8, 3.5)
    s_seat = uniform(rng, 1.0, 3.0)
    s_robot = s_seat + uniform(rng, 1.5, 3.0)
    s_turn = s_robot + FOLLOW_GAP_M + uniform(rng, 4.0, 8.0)
    length = s_turn + uniform(rng, 1.5, 4.0)
    branches = [
        (0, uniform(rng, s_robot + 2.0, length - 1.5), 1 if rng.uniform() < 0.5 else -1, uniform(rng, 2.0, 4.0))
    ]
    canvas, corridor = corridor_canvas(width, [length], [], branches if rng.uniform() < 0.4 else [])
    half = width / 2.0
    lane = uniform(rng, -0.3, 0.3) * max(half - 0.5, 0.0)
    back_side = 1 if lane < 0 else -1  # back on the other half of the corridor, past the robot
    back_lane = back_side * max(half - uniform(rng, 0.55, 0.75), 0.3)
    seat = wall_seat(corridor, "seat1", s_seat, -back_side, None if rng.uniform() < 0.6 else uniform(rng, 1.5, 2.0))
    doors = corridor_door_niches(canvas, corridor, rng, int(rng.integers(0, 3)), [s_seat, s_robot, s_turn])
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [s_seat, s_robot, s_turn, s_turn - 0.6])
    robot, start = corridor_starts(corridor, s_robot, lane)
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
        f"{width:.1f} m corridor, {length:.1f} m long{_doors_note(doors)}; "
        f"the target turns back {s_turn - s_robot - 1:.1f} m on and {end}"
    )
    return make_draft(canvas, [seat], robot, target, [], summary, ("seat1",), doors=tuple(doors))


def stand_up(rng: np.random.Generator) -> Draft:
    """The target sits, stands up after 5-60 s, walks on and sits elsewhere."""
    width = uniform(rng, 2.0, 4.0)
    legs = [uniform(rng, 8.0, 14.0)]
    turns: list[int] = []
    if rng.uniform() < 0.5:
        legs.append(uniform(rng, 6.0, 10.0))
        turns.append(1 if rng.uniform() < 0.5 else -1)
    canvas, corridor = corridor_canvas(width, legs, turns, [])
    length = corridor.length_m
    s_robot = 0.6
    corners = corridor.corners()

    def away_from_turns(lo: float, hi: float) -> float:
        for _ in range(10):
            s = uniform(rng, lo, hi)
            if all(abs(s - c) >= width / 2.0 + 1.0 for c in corners):
                return s
        raise Invalid("a seat would stand in the turn")

    s_a = away_from_turns(4.0, max(4.5, 0.45 * length))
    s_b = away_from_turns(max(s_a + 3.0, 0.55 * length), length - 1.2)
    side_a, side_b = (1 if rng.uniform() < 0.5 else -1 for _ in range(2))
    seat_a = wall_seat(corridor, "seat1", s_a, side_a, None if rng.uniform() < 0.5 else uniform(rng, 1.5, 2.2))
    seat_b = wall_seat(corridor, "seat2", s_b, side_b, None if rng.uniform() < 0.5 else uniform(rng, 1.5, 2.2))
    seats = [seat_a, seat_b]
    doors = corridor_door_niches(canvas, corridor, rng, int(rng.integers(0, 3)), [s_a, s_b, s_robot])
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [s_a, s_b, s_robot])
    robot, start = corridor_starts(corridor, s_robot)
    seated_s = uniform(rng, 5.0, 60.0)
    script: list[Action] = [
        walk(corridor.waypoints(s_robot + FOLLOW_GAP_M, s_a - uniform(rng, 0.3, 1.2))),
        sit("seat1", duration_s=seated_s),
        StandUp(),
        walk([corridor.point(s_a), *corridor.waypoints(s_a + 1.0, s_b - uniform(rng, 0.3, 1.2))]),
        sit("seat2"),
    ]
    target = person("target", start, script)
    summary = (
        f"{width:.1f} m corridor{' with an L-turn' if turns else ''}{_doors_note(doors)}; "
        f"the target sits on seat1 for {seated_s:.0f} s, "
        "stands up, walks on and sits on seat2"
    )
    return make_draft(canvas, seats, robot, target, [], summary, ("seat1", "seat2"), doors=tuple(doors))


def bench_family(rng: np.random.Generator) -> Draft:
    """A bench against a wall with 1-2 bystanders sitting or standing at it; the target sits at an end or the middle."""
    canvas, hall = hall_canvas(uniform(rng, 6.0, 12.0), uniform(rng, 5.0, 10.0))
    width = uniform(rng, 1.5, 2.4)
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
            end = side(rng)
            spot = seat.pose.compose(Pose2D(uniform(rng, 0.1, 0.7), end * (width / 2.0 + uniform(rng, 0.4, 0.9)), 0.0))
            others.append(
                person(f"bystander{k + 1}", pose(spot.x_m, spot.y_m, uniform(rng, -math.pi, math.pi)), [stand()])
            )
    doors = hall_door_niches(canvas, hall, rng, int(rng.integers(0, 3)), [(x, y, width / 2.0 + 0.5)])
    scene = Scene(canvas, seats, ("bench1",))
    hips = seat.sitting_pose(offset)
    robot, start = hall_starts(scene, hall, rng, (hips.x_m, hips.y_m))
    pre = approach_from(scene, seat, rng, 60.0, offset)
    path = hall_route(scene, hall, rng, (start.x_m, start.y_m), pre)
    robot, start = facing_first(start, path)
    target = person("target", start, [walk(path), sit("bench1", offset)])
    n_sit = sum(1 for p in others if isinstance(p.script[0], Sit))
    summary = (
        f"{width:.1f} m bench in a {hall.x1_m - hall.x0_m:.1f} m x {hall.y1_m - hall.y0_m:.1f} m room"
        f"{_doors_note(doors)}, {n_sit} bystander(s) sitting, {len(others) - n_sit} standing; "
        f"the target sits at the {where}"
    )
    return make_draft(canvas, seats, robot, target, others, summary, ("bench1",), scene, tuple(doors))


PASS_MODES = ("slow", "close", "stop_beside")
"""How the target walks past a seat in ``pass_by``."""


def pass_by(rng: np.random.Generator) -> Draft:
    """The target walks past seats without sitting: slowing, passing within 0.3-0.5 m, or stopping beside one."""
    width = uniform(rng, 2.2, 4.0)
    canvas, corridor = corridor_canvas(width, [uniform(rng, 12.0, 20.0)], [], [])
    length = corridor.length_m
    s_seats = [uniform(rng, 4.0, 7.0)]
    for _ in range(int(rng.integers(0, 3))):
        if s_seats[-1] + 5.0 < length - 2.5:
            s_seats.append(uniform(rng, s_seats[-1] + 2.5, min(s_seats[-1] + 5.0, length - 2.5)))
    n = len(s_seats)
    sides = [1 if rng.uniform() < 0.5 else -1 for _ in range(n)]
    seats = [
        wall_seat(corridor, f"seat{k + 1}", s, side, None if rng.uniform() < 0.6 else 1.5)
        for k, (s, side) in enumerate(zip(s_seats, sides, strict=True))
    ]
    doors = corridor_door_niches(canvas, corridor, rng, int(rng.integers(0, 3)), [*s_seats, 0.6])
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 3)), [*s_seats, 0.6])
    robot, start = corridor_starts(corridor, 0.6)
    k = int(rng.integers(n))
    seat, s_seat, side = seats[k], s_seats[k], sides[k]
    mode = PASS_MODES[int(rng.integers(len(PASS_MODES)))]
    half = width / 2.0
    front = half - 0.03 - 0.45  # lateral offset of the seat's front edge, on its side (m)
    script: list[Action]
    if mode == "close":
        gap = uniform(rng, 0.31, 0.49)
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
        lane = side * (front - uniform(rng, 0.5, 0.9))
        script = [
            walk([corridor.point(s_seat - 1.5, lane)]),
            walk([corridor.point(s_seat + 1.5, lane)], uniform(rng, 0.3, 0.6)),
            walk([corridor.point(length - 0.4)]),
            stand(),
        ]
    else:
        # beside the seat along the wall, just past its end
        s_spot = s_seat + seat.width_m / 2.0 + uniform(rng, 0.35, 0.7)
        spot = corridor.point(s_spot, side * (half - 0.35))
        script = [
            walk([corridor.point(s_seat - 1.5), corridor.point(s_spot), spot]),
            stand(uniform(rng, 2.0, 8.0)),
            walk([corridor.point(length - 0.4)]),
            stand(),
        ]
    target = person("target", start, script)
    path = densify([(start.x_m, start.y_m)] + [p for a in script if isinstance(a, Walk) for p in a.waypoints_xy_m])
    closest = float(seat_distance_m(seat, path).min())
    if mode == "close" and not 0.3 <= closest <= 0.5:
        raise Invalid(f"the close pass keeps {closest:.2f} m from the seat, not 0.3-0.5 m")
    summary = (
        f"{width:.1f} m corridor, {n} seat(s){_doors_note(doors)}; the target passes {seat.seat_id} "
        f"({mode.replace('_', ' ')}, closest {closest:.2f} m) without sitting"
    )
    walls = tuple(s.seat_id for s in seats)
    return make_draft(canvas, seats, robot, target, [], summary, walls, doors=tuple(doors))


def cramped(rng: np.random.Generator) -> Draft:
    """A seat in a corner or a niche of a narrow corridor (1.8-2.5 m) with L-turns."""
    width = uniform(rng, 1.8, 2.5)
    n_legs = int(rng.integers(2, 4))
    legs = [uniform(rng, 5.0, 10.0) for _ in range(n_legs)]
    turn = 1 if rng.uniform() < 0.5 else -1
    turns = [turn if i % 2 == 0 or rng.uniform() < 0.5 else -turn for i in range(n_legs - 1)]
    canvas, corridor = corridor_canvas(width, legs, turns, [], border_m=1.0)
    half = width / 2.0
    corners = corridor.corners()
    in_niche = rng.uniform() < 0.5
    if in_niche:
        ends = [0.0, *corners, corridor.length_m]
        i = int(rng.integers(len(ends) - 1))
        s_seat = uniform(rng, max(3.5, ends[i] + half + 0.8), ends[i + 1] - half - 0.8)
        side = 1 if rng.uniform() < 0.5 else -1
        depth = uniform(rng, 0.55, 0.7)
        niche(canvas, corridor, s_seat, side, uniform(rng, 0.8, 1.1), depth)
        x, y = corridor.point(s_seat, side * (half + depth - 0.03 - 0.225))
        seat = chair("seat1", x, y, corridor.heading(s_seat) - side * math.pi / 2.0)
        where = "in a niche"
    else:
        c = corners[int(rng.integers(len(corners)))]
        i = corners.index(c)
        outer = -turns[i]  # the outer wall of the turn is on the side away from it
        s_seat = c - half + 0.03 + 0.225 + 0.02  # touching the end wall of the leg before the turn
        seat = wall_seat(corridor, "seat1", s_seat, outer, None)
        where = "in the outer corner of a turn"
    wall_clutter(canvas, corridor, rng, int(rng.integers(0, 2)) if width > 2.1 else 0, [s_seat, 0.6])
    robot, start = corridor_starts(corridor, 0.6)
    target = person("target", start, [walk(corridor.waypoints(1.6, s_seat - uniform(rng, 0.2, 0.8))), sit("seat1")])
    summary = f"{width:.1f} m corridor with {n_legs - 1} L-turn(s); the target sits on a chair {where}"
    return make_draft(canvas, [seat], robot, target, [], summary, () if in_niche else ("seat1",))
