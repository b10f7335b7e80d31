"""People's scripts and seats for generated scenarios: walks, sittings, stops, groups, rows, routes, episode lengths.

Every function returns the loader's own types (:class:`~attendant.world.scenario.Walk`,
:class:`~attendant.world.scenario.Sit`, ...), with positions rounded to millimetres and
headings to whole degrees, as the scenario file keeps them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from attendant.scenarios.checks import densify
from attendant.scenarios.rooms import snap
from attendant.types import FloatArray, Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.scenario import Action, PersonSpec, Sit, Stand, StandUp, Walk

SLOWEST_MPS = 0.8
"""Slowest walking speed the simulator draws (m/s): episode lengths are estimated at it."""
SIT_S = 6.0
"""Time (s) to turn, shuffle back and sit down, with slack."""
AFTER_S = 15.0
"""Episode time (s) left after the last step of the target's script (the trial's settle time and more)."""


def pose(x_m: float, y_m: float, yaw_rad: float) -> Pose2D:
    """A pose rounded as a scenario file keeps it: mm, and whole degrees in [-180, 180)."""
    deg = (round(math.degrees(yaw_rad)) + 180) % 360 - 180
    return Pose2D(snap(x_m), snap(y_m), math.radians(deg))


def point(xy: tuple[float, float] | Sequence[float]) -> tuple[float, float]:
    """A waypoint rounded to millimetres (m)."""
    return (snap(xy[0]), snap(xy[1]))


def walk(points_xy_m: Sequence[tuple[float, float]], speed_mps: float | None = None) -> Walk:
    """Walk through ``points_xy_m`` (m), at ``speed_mps`` (None: the person's own), rounded."""
    return Walk(tuple(point(p) for p in points_xy_m), None if speed_mps is None else round(speed_mps, 2))


def chair(seat_id: str, x_m: float, y_m: float, yaw_rad: float) -> Seat:
    """A chair with the loader's defaults (0.45 m x 0.45 m, 0.85 m backrest) at a rounded pose."""
    return Seat(seat_id, SeatKind.CHAIR, pose(x_m, y_m, yaw_rad), 0.45, 0.45, 0.45, 0.85)


def bench(seat_id: str, x_m: float, y_m: float, yaw_rad: float, width_m: float) -> Seat:
    """A bench ``width_m`` wide (rounded to cm) with the loader's defaults (0.45 m deep, no backrest)."""
    return Seat(seat_id, SeatKind.BENCH, pose(x_m, y_m, yaw_rad), round(width_m, 2), 0.45, 0.45, 0.0)


ROW_PITCH_M = (0.52, 0.6)
"""Range of the distance between neighbouring chairs of a row, centre to centre (m): 7-15 cm apart."""


def chair_row(prefix: str, x_m: float, y_m: float, yaw_rad: float, count: int, pitch_m: float) -> list[Seat]:
    """``count`` chairs side by side facing ``yaw_rad``, centred on ``(x_m, y_m)``, ``pitch_m`` apart (m).

    The chairs are ``<prefix>1`` to ``<prefix><count>``, numbered from the right end as seen
    sitting in the row to its left end; each is an ordinary chair (:func:`chair`).
    """
    yaw = pose(0.0, 0.0, yaw_rad).yaw_rad  # the row's facing as the file keeps it, so the chairs line up
    left = (-math.sin(yaw), math.cos(yaw))
    out = []
    for k in range(count):
        along = (k - (count - 1) / 2.0) * pitch_m
        out.append(chair(f"{prefix}{k + 1}", x_m + along * left[0], y_m + along * left[1], yaw))
    return out


def sit(seat_id: str, offset_across_m: float = 0.0, duration_s: float = math.inf) -> Sit:
    """Sit on ``seat_id`` at ``offset_across_m`` (m, rounded) for ``duration_s`` (s, rounded to 0.1 s; inf: for good)."""
    return Sit(seat_id, snap(offset_across_m), duration_s if math.isinf(duration_s) else round(duration_s, 1))


def stand(duration_s: float = math.inf) -> Stand:
    """Stand still ``duration_s`` (s, rounded to 0.1 s, at least 0.1 s; inf: for good)."""
    if duration_s < 0.1:
        raise ValueError(f"a stand lasts at least 0.1 s, got {duration_s}")
    return Stand(duration_s if math.isinf(duration_s) else round(duration_s, 1))


def person(person_id: str, start: Pose2D, script: Sequence[Action], speed_mps: float | None = None) -> PersonSpec:
    """A person with a script (``speed_mps`` None: drawn by the simulator from the episode's seed)."""
    return PersonSpec(person_id, start, tuple(script), None if speed_mps is None else round(speed_mps, 2))


def seated_start(person_id: str, seat: Seat, offset_across_m: float) -> PersonSpec:
    """Someone already at ``seat``: starts on its approach pose and sits down there for good (about 3 s)."""
    a = seat.approach_pose(offset_across_m)
    return person(person_id, pose(a.x_m, a.y_m, a.yaw_rad), [sit(seat.seat_id, offset_across_m)])


def group(prefix: str, centre_xy_m: tuple[float, float], size: int, rng: np.random.Generator) -> list[PersonSpec]:
    """``size`` people standing on a circle of 0.35-0.45 m radius around ``centre_xy_m``, facing its centre."""
    radius = float(rng.uniform(0.35, 0.45))
    phase = float(rng.uniform(-math.pi, math.pi))
    out = []
    for k in range(size):
        a = phase + 2.0 * math.pi * k / size
        x, y = centre_xy_m[0] + radius * math.cos(a), centre_xy_m[1] + radius * math.sin(a)
        out.append(person(f"{prefix}{k + 1}", pose(x, y, a + math.pi), [stand()]))
    return out


def route(
    start_xy_m: tuple[float, float],
    goal_xy_m: tuple[float, float],
    clear: Callable[[FloatArray], bool],
    rng: np.random.Generator,
    candidates: Callable[[np.random.Generator], tuple[float, float]],
    tries: int = 40,
) -> list[tuple[float, float]] | None:
    """Waypoints after ``start_xy_m`` to ``goal_xy_m``: straight if ``clear``, else via the shortest clear via-point.

    ``clear(points (N, 2))`` says whether a sampled stretch is walkable; ``candidates(rng)``
    draws a via-point (m). None when no straight line nor any of ``tries`` via-points works.
    """
    if clear(densify([start_xy_m, goal_xy_m])):
        return [goal_xy_m]
    best: tuple[float, tuple[float, float]] | None = None
    for _ in range(tries):
        via = candidates(rng)
        if clear(densify([start_xy_m, via, goal_xy_m])):
            length = math.dist(start_xy_m, via) + math.dist(via, goal_xy_m)
            if best is None or length < best[0]:
                best = (length, via)
    return None if best is None else [best[1], goal_xy_m]


def script_time_s(spec: PersonSpec, seats: dict[str, Seat]) -> float:
    """How long ``spec``'s script takes at :data:`SLOWEST_MPS` (s; stand and sit for good count nothing)."""
    t = 0.0
    here = (spec.start.x_m, spec.start.y_m)
    for action in spec.script:
        if isinstance(action, Walk):
            speed = min(action.speed_mps or SLOWEST_MPS, SLOWEST_MPS)
            for p in action.waypoints_xy_m:
                t += math.dist(here, p) / speed
                here = p
        elif isinstance(action, Sit):
            a = seats[action.seat_id].approach_pose(action.offset_across_m)
            t += math.dist(here, (a.x_m, a.y_m)) / SLOWEST_MPS + SIT_S
            t += 0.0 if math.isinf(action.duration_s) else action.duration_s
            here = (a.x_m, a.y_m)
        elif isinstance(action, StandUp):
            t += 2.0
        elif isinstance(action, Stand) and not math.isinf(action.duration_s):
            t += action.duration_s
    return t


def episode_length_s(target: PersonSpec, seats: dict[str, Seat]) -> float:
    """The episode's ``duration_s``: the target's script at the slowest speed plus :data:`AFTER_S`, in whole 5 s."""
    return float(5 * math.ceil((script_time_s(target, seats) + AFTER_S) / 5.0))
