"""The follow rule alone against an ideal robot, on a scenario's scripted walk (``attendant follow-demo``, Fig. 5).

The target walks the waypoints of the walks that open its script at their speed, then
stands still; :func:`~attendant.behaviour.rollout.follow_rollout` drives an ideal robot
from the scenario's start toward the follower's goals, with the scenario's map.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.behaviour.follow import FollowConfig, Follower
from attendant.behaviour.rollout import FollowTrace, follow_rollout, walk_positions
from attendant.errors import AttendantError
from attendant.types import FloatArray
from attendant.world.scenario import Scenario, Walk

DT_S = 0.025
"""Step of the rollout (s): the attendant's 40 Hz cycle."""
SETTLE_S = 3.0
"""The follow distance while walking is measured from this time on (s), once the robot has closed up."""
DEFAULT_SPEED_MPS = 1.0
"""The target's walking speed when neither the person nor its walks give one (m/s)."""


@dataclass(frozen=True, eq=False)
class FollowDemo:
    """A follow rollout and its figures.

    Attributes:
        trace: the rollout, one row per step of :data:`DT_S`.
        config: the follower's settings.
        snapshot: the step to draw as one instant: the middle of the settled walk with the
            robot not holding (the middle of the rollout when there is none).
        figures: the JSON-ready figures (see :func:`follow_demo`).
    """

    trace: FollowTrace
    config: FollowConfig
    snapshot: int
    figures: dict[str, Any]


def scripted_walk(scenario: Scenario) -> tuple[FloatArray, float]:
    """The target's opening walk: waypoints ``(K, 2)`` (m, from its start) and the speed (m/s) of the last walk giving one.

    A script that does not start with a walk is an :class:`AttendantError`.
    """
    spec = scenario.target
    waypoints = [(spec.start.x_m, spec.start.y_m)]
    speed = spec.speed_mps if spec.speed_mps is not None else DEFAULT_SPEED_MPS
    for action in spec.script:
        if not isinstance(action, Walk):
            break
        waypoints.extend(action.waypoints_xy_m)
        if action.speed_mps is not None:
            speed = action.speed_mps
    if len(waypoints) < 2:
        raise AttendantError(
            f"{scenario.source}: field 'target.script': the target's script does not start with a walk"
        )
    return np.array(waypoints), speed


def follow_demo(scenario: Scenario, dwell_s: float) -> FollowDemo:
    """Follow ``scenario``'s opening walk, then ``dwell_s`` (s) standing still, with an ideal robot.

    ``figures``: the steps, the walking speed (m/s), the median robot-target distance while
    the target walks after :data:`SETTLE_S` (m; ``None`` if it never does), the minimum and
    final distances (m), the share of steps holding and whether the robot holds at the end,
    the largest step of the goal (m; ``None`` without two goals in a row) and the follower's
    time per step (us, wall clock).
    """
    waypoints, speed = scripted_walk(scenario)
    cfg = FollowConfig()
    walk = walk_positions(waypoints, speed, DT_S, dwell_s)
    t0 = time.perf_counter()
    trace = follow_rollout(Follower(cfg), walk, scenario.robot_start, DT_S, grid=scenario.grid)
    step_us = (time.perf_counter() - t0) / len(walk) * 1e6
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    walking = np.r_[False, np.hypot(*np.diff(trace.target_xy_m, axis=0).T) > 1e-9]
    jumps = np.hypot(*np.diff(trace.goal_xy_m, axis=0).T)
    jumps = jumps[np.isfinite(jumps)]
    settle = walking & (trace.stamps_s > SETTLE_S)
    figures: dict[str, Any] = {
        "scenario": scenario.name,
        "steps": len(walk),
        "walk_speed_mps": speed,
        "median_distance_walking_m": round(float(np.median(gap[settle])), 3) if settle.any() else None,
        "min_distance_m": round(float(gap.min()), 3),
        "final_distance_m": round(float(gap[-1]), 3),
        "holding_fraction": round(float(trace.holding.mean()), 3),
        "holding_at_end": bool(trace.holding[-1]),
        "max_goal_step_m": round(float(jumps.max()), 3) if jumps.size else None,
        "follower_step_us": round(step_us, 1),
    }
    ahead = np.flatnonzero(settle & ~trace.holding)
    snapshot = int(ahead[len(ahead) // 2]) if ahead.size else len(walk) // 2
    return FollowDemo(trace, cfg, snapshot, figures)
