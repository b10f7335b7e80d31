"""The waiting position beside a scenario's seated target, with its figures (``attendant waiting-position``).

It is searched as the running attendant searches it: with the attendant's own waiting-position
parameters (``AttendantConfig.waiting``: robot radius 0.45 m, the planner's footprint and
clearance, by default) around the target as the attendant tracks a seated person, between the
legs (:func:`tracked_seated_target`: the simulator's seated person has their feet
``knee_forward_m``, 0.45 m at body scale 1, in front of the hips), facing the seat's way. The
bystanders are the standing people of the scenario at their start poses; the robot is at its start.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from attendant.behaviour.waiting_position import (
    WaitingConfig,
    WaitingPosition,
    WaitingPositionPlanner,
    bearing_from_front_rad,
)
from attendant.errors import AttendantError
from attendant.sim.config import HumanConfig
from attendant.system.config import AttendantConfig
from attendant.types import Pose2D
from attendant.world.scenario import Scenario

SOLVES = 6
"""Solves timed per scenario: the first in a process also pays one-time set-up; the median of the others is the time."""


TARGET_REFERENCE = "tracked legs: between the seated target's feet, {forward:.2f} m in front of the hips"
"""How the figures name the point searched around (``target_x_m``, ``target_y_m``)."""


@dataclass(frozen=True, eq=False)
class WaitingSolve:
    """One scenario's waiting position.

    Attributes:
        scenario: the scene; target: the seated target as the attendant tracks it (map frame,
        between the legs, facing the seat's way); hips: where the hips are on the seat;
        others: the standing bystanders (map frame); result: the search's outcome;
        figures: the JSON-ready figures (see :func:`solve_waiting_position`).
    """

    scenario: Scenario
    target: Pose2D
    hips: Pose2D
    others: tuple[Pose2D, ...]
    result: WaitingPosition
    figures: dict[str, Any]


def tracked_seated_target(scenario: Scenario, humans: HumanConfig | None = None) -> tuple[Pose2D, Pose2D] | None:
    """The target seated at the end of ``scenario``'s script: (as tracked, the hips), or None if it ends standing.

    As tracked: between the feet, which the simulated person plants ``knee_forward_m`` (m, times
    the target's body scale, 1 when the scenario leaves it to the draw) in front of the hips
    before lowering onto the seat; facing the seat's way, as the attendant takes a seated
    target's facing from the seat it is on.
    """
    hips = scenario.final_target_pose()
    if hips is None:
        return None
    scale = scenario.target.body_scale if scenario.target.body_scale is not None else 1.0
    forward = (humans or HumanConfig()).knee_forward_m * scale
    legs = hips.compose(Pose2D(forward, 0.0, 0.0))
    return Pose2D(legs.x_m, legs.y_m, hips.yaw_rad), hips


def solve_waiting_position(
    scenario: Scenario,
    note: Callable[[str], None],
    config: AttendantConfig | None = None,
    config_source: str = "the attendant's defaults (AttendantConfig)",
) -> WaitingSolve:
    """Solve the waiting position of ``scenario``'s seated target as the attendant would, timed.

    ``config``: the attendant's configuration (default :class:`AttendantConfig`), whose
    ``waiting`` parameters the search uses; ``config_source`` names it in the figures.
    ``figures``: the target as tracked (m) and what that reference is, the hips (m), the
    configuration and its robot radius (m), whether a position was found, the position (m,
    yaw deg), the score and its terms there (``f_ob``, ``f_pos``, ``f_sd``; ``None`` when not
    found), the distance to the target (m) and the bearing from its front (deg), the distance
    to the hips (m), the distance to the nearest bystander (m, ``None`` without one),
    ``compute_ms`` (median of the solves after the first) and ``first_call_ms``, the
    candidates and the search's reason. ``note`` hears the replayed pedestrians left out
    (they have no start pose) and, when nothing was found, why. A target that does not end
    seated is an :class:`AttendantError`.
    """
    seated = tracked_seated_target(scenario)
    if seated is None:
        raise AttendantError(
            f"{scenario.source}: field 'target.script': the target does not end seated (no final 'sit'), "
            "so there is no waiting position to compute"
        )
    target, hips = seated
    waiting: WaitingConfig = (config or AttendantConfig()).waiting
    others = [p.start for p in scenario.others if p.pedestrian is None]
    skipped = [p.person_id for p in scenario.others if p.pedestrian is not None]
    if skipped:
        note(f"ignoring replayed pedestrians without a start pose: {', '.join(skipped)}")
    scenario.grid.distance_m  # noqa: B018  (the map's distance transform, computed once per map)
    planner = WaitingPositionPlanner(waiting)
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
        "target_reference": TARGET_REFERENCE.format(forward=target.distance_to(hips)),
        "hips_x_m": round(hips.x_m, 3),
        "hips_y_m": round(hips.y_m, 3),
        "config": config_source,
        "robot_radius_m": waiting.robot_radius_m,
        "found": result.found,
        "x_m": round(x, 3),
        "y_m": round(y, 3),
        "yaw_deg": round(math.degrees(result.pose.yaw_rad), 1),
        "score": round(result.score, 4),
        **at,
        "distance_to_target_m": round(result.pose.distance_to(target), 3),
        "bearing_from_target_front_deg": round(math.degrees(bearing_from_front_rad(target, x, y)), 1),
        "distance_to_hips_m": round(result.pose.distance_to(hips), 3),
        "min_distance_to_others_m": round(min(d_others), 3) if d_others else None,
        "compute_ms": round(compute_ms, 2),
        "first_call_ms": round(times_ms[0], 2),
        "candidates": candidates,
        "reason": result.reason,
    }
    if not result.found:
        note(f"{scenario.name}: {result.reason}")
    return WaitingSolve(scenario, target, hips, tuple(others), result, figures)
