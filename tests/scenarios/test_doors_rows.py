"""Doors and rows of seats: the map has the openings the draft records, the checks refuse a blocked doorway, rows line up."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from attendant.scenarios.checks import Draft, Invalid, Scene, check_draft, path_points
from attendant.scenarios.doors import Door, corridor_door_niches, hall_door_niches, partition
from attendant.scenarios.generate import generate
from attendant.scenarios.rooms import corridor_canvas, hall_canvas
from attendant.scenarios.scripts import ROW_PITCH_M, chair, chair_row, person, pose, sit, walk
from attendant.world.scenario import Sit


def _free(draft_or_canvas, xy: tuple[float, float]) -> bool:
    canvas = getattr(draft_or_canvas, "canvas", draft_or_canvas)
    return not bool(canvas.occupied[math.floor(xy[1] / 0.05), math.floor(xy[0] / 0.05)])


def test_a_partition_is_a_wall_with_one_doorway_between_two_rooms():
    canvas, hall = hall_canvas(10.0, 6.0)
    door, first, second = partition(canvas, hall, np.random.default_rng(3))
    assert door.open and 0.9 <= door.width_m <= 1.3 and 0.12 <= door.depth_m <= 0.25
    assert door.normal_rad == 0.0  # the wall runs across the longer side: parallel to y
    assert first.x1_m < door.x_m < second.x0_m and first.y0_m == second.y0_m == hall.y0_m
    ys = np.arange(hall.y0_m + 0.03, hall.y1_m, 0.05)
    through = [_free(canvas, (door.x_m, y)) for y in ys]
    assert sum(through) * 0.05 == pytest.approx(door.width_m, abs=0.1)  # open only at the doorway
    assert all(abs(y - door.y_m) <= door.width_m / 2.0 + 0.05 for y, f in zip(ys, through, strict=True) if f)
    before, after = door.sides(0.4)
    assert first.x0_m < before[0] < first.x1_m and second.x0_m < after[0] < second.x1_m


def _two_rooms(door_blocked: bool) -> Draft:
    """Robot and target in the first room, the chair in the second; a table in the doorway if ``door_blocked``."""
    canvas, hall = hall_canvas(10.0, 6.0)
    door, _, second = partition(canvas, hall, np.random.default_rng(3))
    seat = chair("chair1", second.x0_m + 2.0, 3.0, math.pi)
    robot, start = pose(1.0, 3.0, 0.0), pose(2.0, 3.0, 0.0)
    a, b = door.sides(0.6)
    target = person("target", start, [walk([a, b]), sit("chair1")])
    if door_blocked:
        canvas.block_box(door.x_m + 0.35, door.y_m, 0.5, 0.8, 0.0)  # a table just past the doorway
    return Draft(canvas, (seat,), robot, target, (), 40.0, "two rooms", (), None, (door,))


def test_the_checks_refuse_a_doorway_the_robot_cannot_pass():
    check_draft(_two_rooms(False))
    with pytest.raises(Invalid, match=r"doorway|cannot reach|walk passes"):
        check_draft(_two_rooms(True))
    blocked = _two_rooms(True)
    empty = Draft(
        blocked.canvas,
        (),
        blocked.robot_start,
        person("target", blocked.target.start, []),
        (),
        40.0,
        "x",
        (),
        None,
        blocked.doors,
    )
    with pytest.raises(Invalid, match="doorway at"):
        check_draft(empty)  # nothing to reach behind it: only the doorway rule says why


def test_door_niches_are_recesses_in_the_walls_away_from_seats():
    canvas, corridor = corridor_canvas(2.5, [20.0], [], [])
    doors = corridor_door_niches(canvas, corridor, np.random.default_rng(0), 8, [5.0, 12.0])
    assert doors and all(not d.open for d in doors)
    for d in doors:
        s = d.x_m - corridor.legs[0].start[0]
        assert min(abs(s - 5.0), abs(s - 12.0)) >= 1.5 and 1.0 <= s <= 19.0
        into = (d.x_m - 0.05 * math.cos(d.normal_rad), d.y_m - 0.05 * math.sin(d.normal_rad))
        beyond = (d.x_m - 0.19 * math.cos(d.normal_rad), d.y_m - 0.19 * math.sin(d.normal_rad))
        assert _free(canvas, into) and not _free(canvas, beyond)  # a recess, never a hole through the wall
    canvas, hall = hall_canvas(8.0, 6.0)
    keep = [(4.0, hall.y0_m, 2.0)]
    for d in hall_door_niches(canvas, hall, np.random.default_rng(1), 12, keep):
        assert math.dist((d.x_m, d.y_m), keep[0][:2]) >= 2.0
        assert hall.x0_m <= d.x_m <= hall.x1_m and hall.y0_m <= d.y_m <= hall.y1_m


@pytest.mark.parametrize("name", ["open_room", "turn_back", "stand_up", "crowd", "bench", "pass_by", "waiting_room"])
def test_families_with_doors_draw_them_into_their_maps(name):
    counts = {"open": 0, "closed": 0}
    for seed in range(25):
        d = generate(name, "train", seed).draft
        for door in d.doors:
            counts["open" if door.open else "closed"] += 1
            c, s = math.cos(door.normal_rad), math.sin(door.normal_rad)
            if door.open:
                assert _free(d, (door.x_m, door.y_m))
                jamb = door.width_m / 2.0 + 0.1  # the wall stands on either side of the opening
                assert not _free(d, (door.x_m - s * jamb, door.y_m + c * jamb))
                assert not _free(d, (door.x_m + s * jamb, door.y_m - c * jamb))
            else:
                assert _free(d, (door.x_m - 0.04 * c, door.y_m - 0.04 * s))
    assert counts["closed"] >= 5
    if name in ("open_room", "waiting_room"):
        assert counts["open"] >= (20 if name == "waiting_room" else 4)


def _crosses(path: np.ndarray, door: Door) -> bool:
    """Whether a sampled path passes through the doorway (within its width, across the wall)."""
    c, s = math.cos(door.normal_rad), math.sin(door.normal_rad)
    along = (path[:, 0] - door.x_m) * c + (path[:, 1] - door.y_m) * s
    across = -(path[:, 0] - door.x_m) * s + (path[:, 1] - door.y_m) * c
    at_wall = np.abs(along) < door.depth_m / 2.0 + 0.05
    return bool(at_wall.any() and (np.abs(across[at_wall]) < door.width_m / 2.0).all())


def test_the_target_walks_through_the_doorway_to_the_seat_behind_it():
    seen = 0
    for name in ("open_room", "waiting_room"):
        for seed in range(30):
            d = generate(name, "train", seed).draft
            doorways = [door for door in d.doors if door.open]
            if not doorways:
                continue
            seen += 1
            path = path_points(d.target, {s.seat_id: s for s in d.seats})
            assert _crosses(path, doorways[0]), f"{name} {seed}"
    assert seen >= 35


def test_a_row_of_chairs_stands_side_by_side():
    row = chair_row("row1_", 5.0, 4.0, math.radians(30.0), 5, 0.55)
    assert [s.seat_id for s in row] == [f"row1_{k}" for k in range(1, 6)]
    assert len({s.pose.yaw_rad for s in row}) == 1
    xy = np.array([[s.pose.x_m, s.pose.y_m] for s in row])
    assert np.allclose(np.hypot(*np.diff(xy, axis=0).T), 0.55, atol=0.002)
    assert np.allclose(xy.mean(axis=0), [5.0, 4.0], atol=0.002)
    step = np.diff(xy, axis=0)[0]
    assert math.atan2(step[1], step[0]) == pytest.approx(math.radians(120.0), abs=0.01)  # along the sitter's left
    canvas, _ = hall_canvas(10.0, 8.0)
    Scene(canvas, row)  # side by side, not on one another


def _rows(seats) -> dict[str, list]:
    rows: dict[str, list] = {}
    for s in seats:
        rows.setdefault(s.seat_id.split("_")[0], []).append(s)
    return rows


def _side_of(door: Door, xy: tuple[float, float]) -> float:
    """How far ``xy`` lies along the doorway's normal from its centre (m): the sign says which room."""
    return (xy[0] - door.x_m) * math.cos(door.normal_rad) + (xy[1] - door.y_m) * math.sin(door.normal_rad)


def test_waiting_rooms_have_rows_sitters_and_a_free_chair_for_the_target():
    hard = 0
    for seed in range(40):
        gen = generate("waiting_room", "validation", 10_000 + seed)
        d = gen.draft
        rows = _rows(d.seats)
        assert 1 <= len(rows) <= 3
        for row in rows.values():
            assert 3 <= len(row) <= 6 and len({s.pose.yaw_rad for s in row}) == 1
            gaps = [math.dist((a.pose.x_m, a.pose.y_m), (b.pose.x_m, b.pose.y_m)) for a, b in itertools.pairwise(row)]
            assert all(ROW_PITCH_M[0] - 0.003 <= g <= ROW_PITCH_M[1] + 0.003 for g in gaps)
        taken = [p.script[0].seat_id for p in d.others if isinstance(p.script[0], Sit)]
        assert len(taken) == len(set(taken)) <= 4
        (sitting,) = [a for a in d.target.script if isinstance(a, Sit)]
        assert sitting.seat_id not in taken
        hard += "(0 neighbour(s) taken)" not in d.summary
        doorway = next(door for door in d.doors if door.open)
        seat = next(s for s in d.seats if s.seat_id == sitting.seat_id)
        start = (d.target.start.x_m, d.target.start.y_m)
        assert _side_of(doorway, start) * _side_of(doorway, (seat.pose.x_m, seat.pose.y_m)) < 0  # the other room
    assert hard >= 8


def test_open_rooms_sometimes_have_a_row_and_sometimes_two_rooms():
    summaries = [generate("open_room", "train", s).draft.summary for s in range(40)]
    assert sum("a row of" in s for s in summaries) >= 5
    assert sum("doorway" in s for s in summaries) >= 6
