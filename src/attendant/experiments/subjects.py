"""Simulated subjects: per-subject variants of a scenario, drawn from a seed.

The paper ran each of its four scenarios with fifteen people. A simulated subject is the
same scenario with its own walking speed and body (drawn by the simulator from the
subject's seed), its own approach path (waypoints moved by up to ``path_jitter_m``, the last
one, where the person turns to the seat, by up to ``final_jitter_m``), its own place on a bench, and, where there is a bystander, where that
person stands (moved by up to ``bystander_jitter_m``). Every variant is checked to keep its
people on free cells, and the target's path at least ``min_passing_m`` from every standing
bystander (people do not brush past a standing person; the simulated people do not avoid
each other); a draw that is not is drawn again.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from attendant.sim.clearance import point_segments_distance
from attendant.types import Pose2D
from attendant.world.furniture import SeatKind
from attendant.world.scenario import Action, PersonSpec, Scenario, Sit, Stand, Walk


@dataclass(frozen=True)
class SubjectConfig:
    """How much subjects differ (m, m/s)."""

    path_jitter_m: float = 0.3
    final_jitter_m: float = 0.1
    bystander_jitter_m: float = 0.25
    bench_offset_m: float = 0.25
    speed_range_mps: tuple[float, float] = (0.8, 1.4)
    min_passing_m: float = 0.6
    max_draws: int = 50

    def __post_init__(self) -> None:
        if min(self.path_jitter_m, self.final_jitter_m, self.bystander_jitter_m, self.bench_offset_m) < 0:
            raise ValueError("jitters must be non-negative")
        if self.min_passing_m < 0:
            raise ValueError(f"min_passing_m must be non-negative, got {self.min_passing_m}")
        lo, hi = self.speed_range_mps
        if not 0 < lo <= hi:
            raise ValueError(f"speed_range_mps must be 0 < lo <= hi, got {self.speed_range_mps}")
        if self.max_draws < 1:
            raise ValueError("max_draws must be >= 1")


@dataclass(frozen=True)
class Subject:
    """One simulated subject: the index, the seed of its episodes, and its scenario variant."""

    index: int
    seed: int
    scenario: Scenario


def _free(scenario: Scenario, xy: tuple[float, float], clearance_m: float) -> bool:
    pts = np.array([xy], dtype=np.float64)
    return bool(scenario.grid.is_free(pts)[0] and scenario.grid.clearance_m(pts)[0] >= clearance_m) and not any(
        s.contains(pts)[0] for s in scenario.seats
    )


def _path_xy(person: PersonSpec) -> np.ndarray:
    """The walking path of ``person``: its start and every walk waypoint in order, ``(K, 2)``."""
    pts = [(person.start.x_m, person.start.y_m)]
    for action in person.script:
        if isinstance(action, Walk):
            pts.extend(action.waypoints_xy_m)
    return np.asarray(pts, dtype=np.float64)


def passing_distance_m(path_xy_m: np.ndarray, point_xy_m: tuple[float, float]) -> float:
    """The closest distance (m) between the polyline ``path_xy_m`` ``(K, 2)`` and a point."""
    x, y = point_xy_m
    if path_xy_m.shape[0] == 1:
        return math.hypot(float(path_xy_m[0, 0]) - x, float(path_xy_m[0, 1]) - y)
    segments = np.concatenate([path_xy_m[:-1], path_xy_m[1:]], axis=1)  # (K - 1, 4)
    return float(point_segments_distance(x, y, segments).min())


def _jitter_script(
    scenario: Scenario, script: tuple[Action, ...], rng: np.random.Generator, cfg: SubjectConfig
) -> tuple[Action, ...]:
    out: list[Action] = []
    for action in script:
        if isinstance(action, Walk):
            n = len(action.waypoints_xy_m)
            pts = tuple(
                (x + float(rng.uniform(-1, 1)) * jit, y + float(rng.uniform(-1, 1)) * jit)
                for i, (x, y) in enumerate(action.waypoints_xy_m)
                for jit in [cfg.path_jitter_m if i < n - 1 else cfg.final_jitter_m]
            )
            out.append(Walk(pts, action.speed_mps))
        elif isinstance(action, Sit) and scenario.seat(action.seat_id).kind is SeatKind.BENCH:
            offset = action.offset_across_m + float(rng.uniform(-cfg.bench_offset_m, cfg.bench_offset_m))
            out.append(dataclasses.replace(action, offset_across_m=offset))
        else:
            out.append(action)
    return tuple(out)


def _variant(scenario: Scenario, rng: np.random.Generator, cfg: SubjectConfig) -> Scenario | None:
    lo, hi = cfg.speed_range_mps
    script = _jitter_script(scenario, scenario.target.script, rng, cfg)
    for action in script:
        if isinstance(action, Walk) and not all(_free(scenario, p, 0.3) for p in action.waypoints_xy_m):
            return None
    target = dataclasses.replace(scenario.target, script=script, speed_mps=float(rng.uniform(lo, hi)))
    others: list[PersonSpec] = []
    for person in scenario.others:
        standing = all(isinstance(a, Stand) for a in person.script) and person.pedestrian is None
        if not standing:
            others.append(person)
            continue
        ang = float(rng.uniform(-math.pi, math.pi))
        rad = cfg.bystander_jitter_m * math.sqrt(float(rng.uniform(0.0, 1.0)))
        start = Pose2D(
            person.start.x_m + rad * math.cos(ang), person.start.y_m + rad * math.sin(ang), person.start.yaw_rad
        )
        if not _free(scenario, (start.x_m, start.y_m), 0.3):
            return None
        if passing_distance_m(_path_xy(target), (start.x_m, start.y_m)) < cfg.min_passing_m:
            return None
        others.append(dataclasses.replace(person, start=start))
    return dataclasses.replace(scenario, target=target, others=tuple(others))


def make_subjects(scenario: Scenario, count: int, seed: int, cfg: SubjectConfig | None = None) -> list[Subject]:
    """``count`` subjects for ``scenario``; subject ``i`` is the same for any ``count > i``."""
    cfg = cfg or SubjectConfig()
    subjects: list[Subject] = []
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        for _ in range(cfg.max_draws):
            variant = _variant(scenario, rng, cfg)
            if variant is not None:
                break
        else:
            raise ValueError(f"{scenario.source}: no valid subject variant in {cfg.max_draws} draws")
        subjects.append(Subject(i, int(rng.integers(0, 2**31 - 1)), variant))
    return subjects
