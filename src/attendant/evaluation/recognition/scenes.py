"""Random scenes for recognition data: a corridor or a room, seats, people sitting or passing by.

Each scene is a :class:`~attendant.world.scenario.Scenario` built in memory from a
seeded generator: the map (a room 11-15 m x 8-11 m, 70 %, or a corridor 16-20 m x
3.5-4.5 m), 4-6 seats in a room, 3-4 in a corridor (chairs, or benches 1.2-1.8 m wide)
against the walls facing inwards, or free-standing at any yaw in rooms, and 4-5 people
in a room, 2-3 in a corridor, all moving at once. A subject either walks 3-7 m to a
seat and sits (passing near another seat on the way half of the time; standing up and
walking off again in a fifth of the cases), or passes by one to three seats at
0.3-1.5 m and walks on to a point away from every seat (pausing 1-3 s next to a seat in
a quarter of the cases). Paths are checked against the walls and the seat footprints
(people do not avoid each other); speeds are drawn per person by the simulator. The
robot starts behind the first subject (the target) and follows it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from attendant.types import FloatArray, Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import Action, PersonSpec, Scenario, Sit, Stand, StandUp, Walk

RESOLUTION_M = 0.05
WALL_M = 0.3


@dataclass(frozen=True)
class SceneConfig:
    """Ranges of the random scenes (lengths in m, durations in s, probabilities in [0, 1]).

    Attributes:
        max_subjects: people in a room (this many or one fewer; in a corridor two fewer).
        room_probability: a scene is a room (else a corridor).
        sit_probability: a subject sits (else passes by).
        stand_up_probability: a seated subject stands up and leaves after ``seated_s``.
        pause_probability: a passer-by pauses next to a seat.
        seated_s: how long a subject who stands up again stays seated (s).
        pass_distance_m: distance range of a passer-by's closest point to a seat's front.
        clearance_m: minimum distance of paths to walls and seat footprints.
    """

    max_subjects: int = 5
    room_probability: float = 0.7
    sit_probability: float = 0.6
    stand_up_probability: float = 0.2
    pause_probability: float = 0.25
    seated_s: float = 2.5
    pass_distance_m: tuple[float, float] = (0.3, 1.5)
    clearance_m: float = 0.35

    def __post_init__(self) -> None:
        if self.max_subjects < 1:
            raise ValueError(f"max_subjects must be >= 1, got {self.max_subjects}")
        for name in ("sit_probability", "stand_up_probability", "pause_probability", "room_probability"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        lo, hi = self.pass_distance_m
        if not 0.0 < lo <= hi:
            raise ValueError(f"pass_distance_m must be (low, high) with 0 < low <= high, got {self.pass_distance_m}")
        if not (self.seated_s > 0 and self.clearance_m > 0):
            raise ValueError("seated_s and clearance_m must be positive")


def room_grid(width_m: float, height_m: float) -> OccupancyGrid:
    """A rectangular free area ``width_m x height_m`` (m) inside walls ``WALL_M`` thick; origin at (0, 0)."""
    nx = round((width_m + 2 * WALL_M) / RESOLUTION_M)
    ny = round((height_m + 2 * WALL_M) / RESOLUTION_M)
    data = np.full((ny, nx), 100, dtype=np.int8)
    w = round(WALL_M / RESOLUTION_M)
    data[w : ny - w, w : nx - w] = 0
    return OccupancyGrid(data, RESOLUTION_M)


def _free_box(width_m: float, height_m: float) -> tuple[float, float, float, float]:
    return WALL_M, WALL_M + width_m, WALL_M, WALL_M + height_m


def _segment_clear(a: FloatArray, b: FloatArray, grid: OccupancyGrid, seats: list[Seat], clearance_m: float) -> bool:
    n = max(2, int(np.hypot(*(b - a)) / 0.1) + 1)
    pts = a[None, :] + np.linspace(0.0, 1.0, n)[:, None] * (b - a)[None, :]
    if not np.all(grid.inside(pts)) or np.any(grid.clearance_m(pts) < clearance_m):
        return False
    for seat in seats:
        grown = Seat(seat.seat_id, seat.kind, seat.pose, seat.width_m + 2 * clearance_m, seat.depth_m + 2 * clearance_m)
        if np.any(grown.contains(pts)):
            return False
    return True


def _path_clear(points: list[FloatArray], grid: OccupancyGrid, seats: list[Seat], clearance_m: float) -> bool:
    return all(_segment_clear(a, b, grid, seats, clearance_m) for a, b in itertools.pairwise(points))


def _random_seats(rng: np.random.Generator, box: tuple[float, float, float, float], room: bool) -> list[Seat]:
    x0, x1, y0, y1 = box
    seats: list[Seat] = []
    target = int(rng.integers(4, 7)) if room else int(rng.integers(3, 5))
    for _ in range(60):
        if len(seats) == target:
            break
        bench = rng.random() < 0.3
        width = float(rng.uniform(1.2, 1.8)) if bench else 0.45
        depth = 0.45
        wall = int(rng.integers(0, 4)) if not room or rng.random() < 0.7 else -1
        if wall == -1:  # free-standing, any yaw
            yaw = float(rng.uniform(-math.pi, math.pi))
            x = float(rng.uniform(x0 + 2.0, x1 - 2.0))
            y = float(rng.uniform(y0 + 2.0, y1 - 2.0))
        else:
            along = rng.uniform(0.15, 0.85)
            gap = depth / 2 + 0.05
            x, y, yaw = [
                (x0 + along * (x1 - x0), y0 + gap, math.pi / 2),
                (x0 + along * (x1 - x0), y1 - gap, -math.pi / 2),
                (x0 + gap, y0 + along * (y1 - y0), 0.0),
                (x1 - gap, y0 + along * (y1 - y0), math.pi),
            ][wall]
        seat = Seat(
            f"seat{len(seats) + 1}",
            SeatKind.BENCH if bench else SeatKind.CHAIR,
            Pose2D(float(x), float(y), yaw),
            width_m=width,
            depth_m=depth,
            backrest_height_m=0.0 if bench else 0.85,
        )
        corners = seat.corners_xy()
        inside = np.all((corners[:, 0] > x0) & (corners[:, 0] < x1) & (corners[:, 1] > y0) & (corners[:, 1] < y1))
        far = all(
            np.hypot(seat.pose.x_m - s.pose.x_m, seat.pose.y_m - s.pose.y_m) > 2.5 + (width + s.width_m) / 2
            for s in seats
        )
        front = seat.pose.compose(Pose2D(depth / 2 + 1.0, 0.0, 0.0))
        roomy = x0 + 0.4 < front.x_m < x1 - 0.4 and y0 + 0.4 < front.y_m < y1 - 0.4
        if inside and far and roomy:
            seats.append(seat)
    return seats


def _random_point(rng: np.random.Generator, box: tuple[float, float, float, float], margin_m: float) -> FloatArray:
    x0, x1, y0, y1 = box
    return np.array([rng.uniform(x0 + margin_m, x1 - margin_m), rng.uniform(y0 + margin_m, y1 - margin_m)])


def _near_seat_point(rng: np.random.Generator, seat: Seat, cfg: SceneConfig) -> FloatArray:
    """A point in front of ``seat`` at the pass distance from its front-centre."""
    dist = float(rng.uniform(*cfg.pass_distance_m))
    across = float(rng.uniform(-0.5, 0.5) * (seat.width_m + 0.6))
    p = seat.pose.compose(Pose2D(seat.depth_m / 2 + dist, across, 0.0))
    return np.array([p.x_m, p.y_m])


def _subject(
    rng: np.random.Generator,
    index: int,
    grid: OccupancyGrid,
    box: tuple[float, float, float, float],
    seats: list[Seat],
    free_seats: list[Seat],
    cfg: SceneConfig,
) -> tuple[PersonSpec, Seat | None] | None:
    """One subject's script; None if no clear path was found."""
    sits = bool(free_seats) and rng.random() < cfg.sit_probability
    for _ in range(40):
        start = _random_point(rng, box, 0.6)
        actions: list[Action] = []
        points = [start]
        chosen: Seat | None = None
        if sits:
            chosen = free_seats[int(rng.integers(len(free_seats)))]
            offset = float(rng.uniform(-0.4, 0.4)) if chosen.kind is SeatKind.BENCH else 0.0
            approach = chosen.approach_pose(offset)
            goal = np.array([approach.x_m, approach.y_m])
            others = [s for s in seats if s is not chosen]
            if others and rng.random() < 0.5:
                points.append(_near_seat_point(rng, others[int(rng.integers(len(others)))], cfg))
            elif rng.random() < 0.5:
                points.append(_random_point(rng, box, 0.6))
            if not 3.0 <= np.hypot(*(goal - start)) <= 7.0:
                continue
            blockers = [s for s in seats if s is not chosen]
            if not _path_clear([*points, goal], grid, blockers, cfg.clearance_m):
                continue
            if not _segment_clear(points[-1], goal, grid, [chosen], 0.05):
                continue
            if len(points) > 1:
                actions.append(Walk(tuple((float(p[0]), float(p[1])) for p in points[1:])))
            stand_up = rng.random() < cfg.stand_up_probability
            actions.append(Sit(chosen.seat_id, offset, cfg.seated_s if stand_up else math.inf))
            if stand_up:
                leave = _random_point(rng, box, 0.6)
                front = chosen.pose.compose(Pose2D(chosen.depth_m / 2 + 0.6, 0.0, 0.0))
                leg = [np.array([front.x_m, front.y_m]), leave]
                if not 2.5 <= np.hypot(*(leave - leg[0])) <= 5.0 or not _path_clear(leg, grid, seats, cfg.clearance_m):
                    continue
                actions.append(StandUp())
                actions.append(Walk(tuple((float(p[0]), float(p[1])) for p in leg)))
        else:
            candidates = list(seats)
            rng.shuffle(candidates)
            passed = candidates[: int(rng.integers(1, 4))]
            for seat in passed:
                points.append(_near_seat_point(rng, seat, cfg))
            end = _random_point(rng, box, 0.6)
            if min(np.hypot(*(end - np.array([s.pose.x_m, s.pose.y_m]))) for s in seats) < 2.5:
                continue
            points.append(end)
            if not _path_clear(points, grid, seats, cfg.clearance_m):
                continue
            if not 4.0 <= sum(np.hypot(*(b - a)) for a, b in itertools.pairwise(points)) <= 10.0:
                continue
            pause = rng.random() < cfg.pause_probability
            pause_at = 1 + int(rng.integers(len(passed)))
            walk = [(float(p[0]), float(p[1])) for p in points[1:]]
            if pause:
                actions.append(Walk(tuple(walk[:pause_at])))
                actions.append(Stand(float(rng.uniform(1.0, 3.0))))
                actions.append(Walk(tuple(walk[pause_at:])))
            else:
                actions.append(Walk(tuple(walk)))
        heading = points[1] - points[0] if len(points) > 1 else np.array([1.0, 0.0])
        if chosen is not None and len(points) == 1:
            approach = chosen.approach_pose()
            heading = np.array([approach.x_m, approach.y_m]) - start
        yaw = float(math.atan2(heading[1], heading[0]))
        spec = PersonSpec(f"subject{index}", Pose2D(float(start[0]), float(start[1]), yaw), tuple(actions))
        return spec, chosen
    return None


def random_scene(rng: np.random.Generator, cfg: SceneConfig, name: str) -> Scenario:
    """A random scene (see the module docstring); the first subject is the target."""
    for _ in range(50):
        room = bool(rng.random() < cfg.room_probability)
        if room:
            width, height = float(rng.uniform(11.0, 15.0)), float(rng.uniform(8.0, 11.0))
        else:
            width, height = float(rng.uniform(16.0, 20.0)), float(rng.uniform(3.5, 4.5))
        grid = room_grid(width, height)
        box = _free_box(width, height)
        seats = _random_seats(rng, box, room)
        if len(seats) < 2:
            continue
        most = cfg.max_subjects if room else max(1, cfg.max_subjects - 2)
        n_subjects = int(rng.integers(max(1, most - 1), most + 1))
        specs: list[PersonSpec] = []
        free = list(seats)
        for i in range(n_subjects):
            made = _subject(rng, i, grid, box, seats, free, cfg)
            if made is None:
                continue
            spec, taken = made
            specs.append(spec)
            if taken is not None:
                free = [s for s in free if s is not taken]
        if not specs:
            continue
        target = specs[0]
        behind = target.start.compose(Pose2D(-1.2, 0.0, 0.0))
        robot = Pose2D(behind.x_m, behind.y_m, target.start.yaw_rad)
        if grid.clearance_m(np.array([[robot.x_m, robot.y_m]]))[0] < 0.4:
            spot = _random_point(rng, box, 0.6)
            robot = Pose2D(float(spot[0]), float(spot[1]), target.start.yaw_rad)
        robot_xy = np.array([[robot.x_m, robot.y_m]])
        grown = [Seat(s.seat_id, s.kind, s.pose, s.width_m + 0.8, s.depth_m + 0.8) for s in seats]
        if any(g.contains(robot_xy)[0] for g in grown):
            continue
        return Scenario(
            name=name,
            description="random recognition scene",
            source=Path(f"<{name}>"),
            map_path=Path(f"<{name}>"),
            grid=grid,
            seats=tuple(seats),
            robot_start=robot,
            target=target,
            others=tuple(specs[1:]),
            duration_s=60.0,
        )
    raise RuntimeError("could not draw a valid scene in 50 attempts")
