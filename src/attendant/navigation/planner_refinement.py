"""Heuristic refinement of planned paths: shortcutting, string-pulling and pure-pursuit re-timing.

A planned node sequence is thinned to waypoints, shortcut where the straight line is
clear of the map (:func:`shortcut_polyline`), string-pulled (:func:`pull_polyline`) and
re-timed by a pure-pursuit rollout under the planner's speed and acceleration limits
(:func:`pursuit_timing`). Positions are ``(2,)`` or ``(K, 2)`` arrays in the map frame (m),
velocities likewise (m/s), times in seconds.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.navigation.collision import CollisionChecker
from attendant.navigation.motion import pursue_polyline
from attendant.navigation.planner_config import PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray


def trajectory_from_samples(
    p0: FloatArray, v0: FloatArray, pos: FloatArray, vel: FloatArray, dt_s: float
) -> Trajectory:
    """A trajectory starting at ``(p0, v0)`` followed by samples ``(S, 2)`` every ``dt_s``."""
    p = np.vstack([p0[None, :], pos])
    v = np.vstack([v0[None, :], vel])
    t = dt_s * np.arange(p.shape[0], dtype=np.float64)
    return Trajectory(t, p[:, 0].copy(), p[:, 1].copy(), v[:, 0].copy(), v[:, 1].copy())


def trajectory_valid(traj: Trajectory, checker: CollisionChecker) -> bool:
    """Whether every sample of ``traj`` after the first passes ``checker`` in (x, y, t)."""
    return bool(np.all(checker.valid(traj.positions[1:], traj.t_s[1:])))


def waypoint_stride(cfg: PlannerConfig) -> int:
    """Samples between waypoints taken from a trajectory: one per control duration (at least 1)."""
    return max(1, round(cfg.control_duration_s / cfg.integration_step_s))


def pursuit_timing(
    cfg: PlannerConfig, p0: FloatArray, v0: FloatArray, polyline: FloatArray, max_time_s: float, lookahead_m: float
) -> Trajectory | None:
    """The pure-pursuit rollout along ``polyline`` ``(M, 2)`` from ``(p0, v0)`` under ``cfg``'s limits.

    Stepped every ``cfg.integration_step_s`` for at most ``max_time_s``; None when it does not
    come to rest at the polyline's end within that time.
    """
    steps = math.ceil(max_time_s / cfg.integration_step_s)
    pos, vel, reached = pursue_polyline(
        p0,
        v0,
        polyline,
        cfg.integration_step_s,
        steps,
        cfg.max_speed_mps,
        cfg.max_accel_mps2,
        cfg.brake_mps2,
        lookahead_m,
        cfg.goal_tolerance_m,
        cfg.goal_speed_mps,
    )
    if not reached:
        return None
    return trajectory_from_samples(p0, v0, pos, vel, cfg.integration_step_s)


def segment_clear(a: FloatArray, b: FloatArray, checker: CollisionChecker, step_m: float) -> bool:
    """Whether points every ``step_m`` from ``a`` to ``b`` (both ``(2,)``) have the checker's map clearance."""
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / step_m) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return bool(np.all(checker.map_clearance(a[None, :] + s * (b - a)[None, :]) >= checker.map_clearance_m))


def pull_polyline(points: FloatArray, checker: CollisionChecker, step_m: float, iterations: int) -> FloatArray:
    """String-pulling of ``points`` ``(K, 2)``: move each inner vertex towards its neighbours' midpoint.

    Each vertex tries the full move, then half, then a quarter, and keeps the first
    whose two segments are map-clear; ends are fixed. Returns ``(K, 2)``.
    """
    pts = np.array(points, dtype=np.float64)
    for _ in range(iterations):
        for i in range(1, pts.shape[0] - 1):
            target = 0.5 * (pts[i - 1] + pts[i + 1])
            for frac in (1.0, 0.5, 0.25):
                cand = pts[i] + frac * (target - pts[i])
                if segment_clear(pts[i - 1], cand, checker, step_m) and segment_clear(
                    cand, pts[i + 1], checker, step_m
                ):
                    pts[i] = cand
                    break
    return pts


def shortcut_polyline(points: FloatArray, checker: CollisionChecker, step_m: float) -> FloatArray:
    """Greedy shortcut of ``points`` ``(M, 2)``: from each kept point, jump to the farthest point in map-clear view.

    A segment is clear when points every ``step_m`` along it have the checker's map
    clearance. Returns the kept points ``(K, 2)`` (first and last always kept).
    """
    kept = [0]
    i = 0
    m = points.shape[0]
    while i < m - 1:
        nxt = i + 1
        for j in range(m - 1, i + 1, -1):
            if segment_clear(points[i], points[j], checker, step_m):
                nxt = j
                break
        kept.append(nxt)
        i = nxt
    return np.asarray(points[kept])


def tighten_polyline(points: FloatArray, checker: CollisionChecker, iterations: int) -> FloatArray:
    """Greedy shortcut, then ``iterations`` string-pulling passes of a path ``(K, 2)``.

    Segments are checked every half map cell. Returns ``(K', 2)`` with ``K' <= K``.
    """
    step = 0.5 * checker.grid.resolution_m
    return pull_polyline(shortcut_polyline(points, checker, step), checker, step, iterations)


def refine_trajectory(
    cfg: PlannerConfig,
    traj: Trajectory,
    p0: FloatArray,
    v0: FloatArray,
    goal_xy: FloatArray,
    checker: CollisionChecker,
) -> Trajectory | None:
    """The tree's trajectory ``traj`` shortcut, string-pulled and re-timed from ``(p0, v0)`` to ``goal_xy``.

    Waypoints are ``traj``'s positions every :func:`waypoint_stride` samples (before its last
    sample), then ``goal_xy``, tightened by :func:`tighten_polyline`. The pure-pursuit rollout
    runs for at most ``1.5 * duration + 2`` s with ``cfg.lookahead_m``, then, if that does not
    arrive or fails ``checker``, with half of it. None when neither is valid.
    """
    stride = waypoint_stride(cfg)
    pts = traj.positions
    wp = np.vstack([pts[:-1:stride], goal_xy[None, :]])
    poly = tighten_polyline(wp, checker, cfg.pull_iterations)
    for lookahead in (cfg.lookahead_m, 0.5 * cfg.lookahead_m):
        refined = pursuit_timing(cfg, p0, v0, poly, 1.5 * traj.duration_s + 2.0, lookahead)
        if refined is not None and trajectory_valid(refined, checker):
            return refined
    return None
