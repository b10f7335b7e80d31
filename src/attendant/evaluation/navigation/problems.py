"""The planning benchmark's seeded problems: the maps, and start, goal and people on each.

Maps: the corridor of the shipped scenarios, the corridor with every scenario's seats
drawn in, and the corridor with seeded box clutter. A problem: the robot at rest at a
start, a goal, and 0-3 people (standing, or walking at constant velocity).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.evaluation.navigation.length_reference import LengthReference, length_reference
from attendant.navigation.collision import PredictedPerson
from attendant.navigation.planner import PlannerConfig
from attendant.types import Pose2D
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import load_scenario, shipped_scenarios


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """One benchmark problem: robot at rest at ``start``, go to ``goal`` among ``people``.

    ``reference``: its :func:`length_reference` (computed on demand when None).
    """

    map_name: str
    grid: OccupancyGrid
    start: Pose2D
    goal: Pose2D
    people: tuple[PredictedPerson, ...]
    reference: LengthReference | None = None

    def length_reference(self, cfg: PlannerConfig) -> LengthReference:
        """The problem's length reference."""
        if self.reference is not None:
            return self.reference
        return length_reference(self.grid, self.goal, self.people, cfg)


def benchmark_maps(rng: np.random.Generator) -> list[tuple[str, OccupancyGrid]]:
    """The corridor, the corridor with every shipped scenario's seats, and a seeded cluttered corridor.

    The clutter: 7 boxes 0.3-0.9 m a side, centred 2.5 m or more from the map's ends and
    1.2 m or more from its sides (draws from ``rng``).
    """
    scenarios = [load_scenario(p) for p in shipped_scenarios()]
    base = scenarios[0].grid
    cells = base.cell_to_world(np.argwhere(np.ones(base.data.shape, dtype=bool))[:, ::-1])
    seats_mask = np.zeros(base.data.shape, dtype=bool)
    for sc in scenarios:
        for seat in sc.seats:
            seats_mask |= seat.contains(cells).reshape(base.data.shape)
    clutter = np.zeros(base.data.shape, dtype=bool)
    x0, x1, y0, y1 = base.extent_m
    for _ in range(7):
        w, h = rng.uniform(0.3, 0.9, 2)
        cx = rng.uniform(x0 + 2.5, x1 - 2.5)
        cy = rng.uniform(y0 + 1.2, y1 - 1.2)
        clutter |= ((np.abs(cells[:, 0] - cx) <= w / 2) & (np.abs(cells[:, 1] - cy) <= h / 2)).reshape(base.data.shape)
    return [
        ("corridor", base),
        ("corridor_seats", base.with_occupied(seats_mask)),
        ("corridor_clutter", base.with_occupied(clutter)),
    ]


def make_problems(
    maps: Sequence[tuple[str, OccupancyGrid]], per_map: int, cfg: PlannerConfig, rng: np.random.Generator
) -> list[PlanningProblem]:
    """``per_map`` seeded problems on each map, each with its :func:`length_reference`.

    Start and goal have 0.5 m clearance and are 4 m or more apart; people start 1.5 m
    or more from the start, 1.2 m from the goal, and do not come within 1.5 m of the
    start in the first 2 s. A person stands with probability 0.25, else walks at 0.5-1.3 m/s
    heading 0 or pi rad (plus normal noise, sigma 0.4 rad); radius 0.30 m. A
    problem is kept only when the goal can be reached under the common checker's rule with
    the standing people in place (its reference is finite).
    """
    problems: list[PlanningProblem] = []
    for name, grid in maps:
        free = grid.cell_to_world(np.argwhere(grid.distance_m >= 0.5)[:, ::-1])
        made = 0
        while made < per_map:
            s, g = free[rng.integers(free.shape[0], size=2)]
            if float(np.hypot(*(s - g))) < 4.0:
                continue
            people: list[PredictedPerson] = []
            for _ in range(int(rng.integers(0, 4))):
                p = free[rng.integers(free.shape[0])]
                if rng.random() < 0.25:
                    v = np.zeros(2)
                else:
                    heading = rng.choice([0.0, math.pi]) + rng.normal(0.0, 0.4)
                    v = rng.uniform(0.5, 1.3) * np.array([math.cos(heading), math.sin(heading)])
                ts = np.linspace(0.0, 2.0, 9)[:, None]
                track = p[None, :] + ts * v[None, :]
                if np.hypot(*(p - g)) < 1.2 or np.min(np.hypot(*(track - s).T)) < 1.5:
                    continue
                people.append(PredictedPerson(float(p[0]), float(p[1]), float(v[0]), float(v[1]), 0.30))
            goal = Pose2D(float(g[0]), float(g[1]), 0.0)
            ref = length_reference(grid, goal, people, cfg)
            if not math.isfinite(ref.length_from(float(s[0]), float(s[1]))):
                continue
            start = Pose2D(float(s[0]), float(s[1]), float(rng.uniform(-math.pi, math.pi)))
            problems.append(PlanningProblem(name, grid, start, goal, tuple(people), ref))
            made += 1
    return problems
