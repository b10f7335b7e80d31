"""Scoring the planning benchmark's trajectories: one (x, y, t) checker for both planners, and the summaries.

Every trajectory is judged by the same :class:`CollisionChecker` (map and people
predicted at constant velocity) and the goal tolerance; a valid one's length is divided
by the problem's length reference (a lower bound, so ratios are ``>= 1`` up to the grid).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.navigation.collision import CollisionChecker
from attendant.navigation.planner import PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import Pose2D


@dataclass(frozen=True)
class TrajectoryScore:
    """How one trajectory fares under the common checker.

    Attributes:
        valid: collision-free in (x, y, t) and ends at rest within tolerance of the goal.
        length_m: path length (m).
        duration_s: time from the start to the end of the trajectory, at rest at the goal (s).
        map_gap_m: smallest gap between the footprint and a blocked cell's surface (m).
        people_gap_m: smallest gap between the footprint and a person's disc (m), inf without people.
    """

    valid: bool
    length_m: float
    duration_s: float
    map_gap_m: float
    people_gap_m: float


def score_trajectory(traj: Trajectory, goal: Pose2D, checker: CollisionChecker, cfg: PlannerConfig) -> TrajectoryScore:
    """Judge ``traj`` against ``checker`` (map and people in (x, y, t)) and the goal tolerance."""
    pts = traj.positions
    ok = bool(np.all(checker.valid(pts[1:], traj.t_s[1:])))
    end_ok = (
        float(np.hypot(pts[-1, 0] - goal.x_m, pts[-1, 1] - goal.y_m)) <= cfg.goal_tolerance_m + 1e-9
        and float(np.hypot(traj.vx_mps[-1], traj.vy_mps[-1])) <= cfg.goal_speed_mps + 1e-9
    )
    map_gap = float(checker.map_clearance(pts).min()) - 0.5 * checker.grid.resolution_m - checker.robot_radius_m
    pos, vel, rad = checker.people_pos, checker.people_vel, checker.people_radius
    people_gap = math.inf
    if pos.shape[0]:
        t = traj.t_s[:, None]
        inside = t <= checker.people_horizon[None, :]
        d = np.hypot(pts[:, 0, None] - (pos[:, 0] + vel[:, 0] * t), pts[:, 1, None] - (pos[:, 1] + vel[:, 1] * t))
        gaps = (d - rad[None, :] - checker.robot_radius_m)[inside]
        people_gap = float(gaps.min()) if gaps.size else math.inf
    return TrajectoryScore(ok and end_ok, traj.length_m, traj.duration_s, map_gap, people_gap)


@dataclass(frozen=True)
class ColdResult:
    """One problem's cold plan: length over the reference and duration (None: failed), CPU and wall time (s)."""

    ratio: float | None
    duration_s: float | None
    cpu_s: float
    wall_s: float = 0.0


def summary(
    successes: list[bool],
    times_ms: list[float],
    cpu_ms: list[float],
    ratios: list[float],
    map_gaps: list[float],
    people_gaps: list[float],
) -> dict[str, Any]:
    """One planner's plans: success rate, wall and CPU time (ms), length ratio, smallest map and people gaps (m).

    ``successes``, ``times_ms`` and ``cpu_ms``: one entry per plan; ``ratios``, ``map_gaps``
    and ``people_gaps``: one per valid plan (a people gap of inf, no people, is left out).
    Medians and 95th percentiles; None where there is nothing to summarise.
    """

    def stat(values: list[float], q: float) -> float | None:
        return float(np.percentile(values, q)) if values else None

    finite_people = [g for g in people_gaps if math.isfinite(g)]
    return {
        "plans": len(successes),
        "success_rate": float(np.mean(successes)) if successes else None,
        "plan_ms_median": stat(times_ms, 50),
        "plan_ms_p95": stat(times_ms, 95),
        "plan_cpu_ms_median": stat(cpu_ms, 50),
        "plan_cpu_ms_p95": stat(cpu_ms, 95),
        "length_ratio_median": stat(ratios, 50),
        "length_ratio_p95": stat(ratios, 95),
        "min_clearance_m": min(map_gaps) if map_gaps else None,
        "min_people_gap_m": min(finite_people) if finite_people else None,
    }


def median_p95(prefix: str, values: Sequence[float]) -> dict[str, float | None]:
    """``{prefix}_median`` and ``{prefix}_p95`` of ``values`` (None when empty)."""
    return {
        f"{prefix}_median": float(np.percentile(values, 50)) if len(values) else None,
        f"{prefix}_p95": float(np.percentile(values, 95)) if len(values) else None,
    }


def paired_comparison(ours: Sequence[ColdResult], theirs: Sequence[ColdResult]) -> dict[str, Any]:
    """Cold plans of both planners on the same problems: success, and length and duration where both succeeded."""
    both = [(a, b) for a, b in zip(ours, theirs, strict=True) if a.ratio is not None and b.ratio is not None]
    out: dict[str, Any] = {
        "problems": len(ours),
        "ours_success_rate": float(np.mean([a.ratio is not None for a in ours])) if ours else None,
        "rrtstar_success_rate": float(np.mean([b.ratio is not None for b in theirs])) if theirs else None,
        "both_succeeded": len(both),
    }
    if both:
        ratio = np.array([[a.ratio, b.ratio] for a, b in both], dtype=np.float64)
        dur = np.array([[a.duration_s, b.duration_s] for a, b in both], dtype=np.float64)
        out.update(
            {
                "ours_length_ratio_median": float(np.median(ratio[:, 0])),
                "rrtstar_length_ratio_median": float(np.median(ratio[:, 1])),
                "ours_length_ratio_mean": float(np.mean(ratio[:, 0])),
                "rrtstar_length_ratio_mean": float(np.mean(ratio[:, 1])),
                "ours_shorter_fraction": float(np.mean(ratio[:, 0] < ratio[:, 1])),
                "ours_duration_s_median": float(np.median(dur[:, 0])),
                "rrtstar_duration_s_median": float(np.median(dur[:, 1])),
                "duration_ratio_median": float(np.median(dur[:, 0] / dur[:, 1])),
                "ours_faster_fraction": float(np.mean(dur[:, 0] < dur[:, 1])),
                "rrtstar_faster_fraction": float(np.mean(dur[:, 1] < dur[:, 0])),
            }
        )
    return out
