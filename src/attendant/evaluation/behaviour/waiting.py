"""The waiting position beside a scenario's seated target, with its figures (``attendant waiting-position``).

The target is placed as the scenario seats it, hips on the seat (the running attendant
searches around the tracked legs, about 0.45 m further in front); the bystanders are the
standing people of the scenario at their start poses; the robot is at its start.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from attendant.behaviour.waiting_position import WaitingPosition, WaitingPositionPlanner, bearing_from_front_rad
from attendant.errors import AttendantError
from attendant.types import Pose2D
from attendant.world.scenario import Scenario

SOLVES = 6
"""Solves timed per scenario: the first in a process also pays one-time set-up; the median of the others is the time."""


@dataclass(frozen=True, eq=False)
class WaitingSolve:
    """One scenario's waiting position.

    Attributes:
        scenario: the scene; target: the seated target (map frame, hips on the seat);
        others: the standing bystanders (map frame); result: the search's outcome;
        figures: the JSON-ready figures (see :func:`solve_waiting_position`).
    """

    scenario: Scenario
    target: Pose2D
    others: tuple[Pose2D, ...]
    result: WaitingPosition
    figures: dict[str, Any]


def solve_waiting_position(scenario: Scenario, note: Callable[[str], None]) -> WaitingSolve:
    """Solve the waiting position of ``scenario``'s seated target, timed.

    ``figures``: the target (m), whether a position was found, the position (m, yaw deg),
    the score and its terms there (``f_ob``, ``f_pos``, ``f_sd``; ``None`` when not found),
    the distance to the target (m) and the bearing from its front (deg), the distance to
    the nearest bystander (m, ``None`` without one), ``compute_ms`` (median of the solves
    after the first) and ``first_call_ms``, the candidates and the search's reason.
    ``note`` hears the replayed pedestrians left out (they have no start pose) and, when
    nothing was found, why. A target that does not end seated is an :class:`AttendantError`.
    """
    target = scenario.final_target_pose()
    if target is None:
        raise AttendantError(
            f"{scenario.source}: field 'target.script': the target does not end seated (no final 'sit'), "
            "so there is no waiting position to compute"
        )
    others = [p.start for p in scenario.others if p.pedestrian is None]
    skipped = [p.person_id for p in scenario.others if p.pedestrian is not None]
    if skipped:
        note(f"ignoring replayed pedestrians without a start pose: {', '.join(skipped)}")
    scenario.grid.distance_m  # noqa: B018  (the map's distance transform, computed once per map)
    planner = WaitingPositionPlanner()
    times_ms = []
    for _ in range(SOLVES):
        t0 = time.perf_counter()
        result = planner.solve(scenario.grid, scenario.seats, target, others, scenario.robot_start)
        times_ms.append((time.perf_counter() - t0) * 1e3)
    compute_ms = sorted(times_ms[1:])[len(times_ms[1:]) // 2]
    x, y = result.pose.x_m, result.pose.y_m
    d_others = [math.hypot(x - p.x_m, y - p.y_m) for p in others]
    at: dict[str, float | None] = {"f_ob": None, "f_pos": None, "f_sd": None}
    candidates = 0
    if result.maps is not None:
        candidates = int(result.maps.candidates.sum())
        if result.found:
            x0, _, y0, _ = result.maps.extent_m
            res = scenario.grid.resolution_m
            ix, iy = math.floor((x - x0) / res), math.floor((y - y0) / res)
            for key in at:
                at[key] = round(float(getattr(result.maps, key)[iy, ix]), 4)
    figures: dict[str, Any] = {
        "scenario": scenario.name,
        "target_x_m": round(target.x_m, 3),
        "target_y_m": round(target.y_m, 3),
        "target_reference": "hips on the seat",
        "found": result.found,
        "x_m": round(x, 3),
        "y_m": round(y, 3),
        "yaw_deg": round(math.degrees(result.pose.yaw_rad), 1),
        "score": round(result.score, 4),
        **at,
        "distance_to_target_m": round(result.pose.distance_to(target), 3),
        "bearing_from_target_front_deg": round(math.degrees(bearing_from_front_rad(target, x, y)), 1),
        "min_distance_to_others_m": round(min(d_others), 3) if d_others else None,
        "compute_ms": round(compute_ms, 2),
        "first_call_ms": round(times_ms[0], 2),
        "candidates": candidates,
        "reason": result.reason,
    }
    if not result.found:
        note(f"{scenario.name}: {result.reason}")
    return WaitingSolve(scenario, target, tuple(others), result, figures)
