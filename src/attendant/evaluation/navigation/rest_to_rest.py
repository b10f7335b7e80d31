"""Rest-to-rest edges in space-time: how the benchmark's RRT* drives, checks and executes its edges.

An edge from ``(x0, y0)`` at ``t0`` to ``(x1, y1)`` at ``t1`` is driven along its straight
segment from rest to rest in exactly ``t1 - t0`` seconds: accelerate at ``max_accel_mps2``,
cruise, brake at the same rate, never faster than ``max_speed_mps``. An edge that cannot
is invalid.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.navigation.collision import CollisionChecker
from attendant.navigation.planner import PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray

EDGE_CHECK_STEP_S = 0.05
"""An RRT* edge is checked at least every this many seconds (s) and every map cell along it."""


def rest_to_rest_min_time(distance_m: float, cfg: PlannerConfig) -> float:
    """Shortest time (s) to move ``distance_m`` from rest to rest under ``max_speed_mps`` and ``max_accel_mps2``."""
    a, v = cfg.max_accel_mps2, cfg.max_speed_mps
    if distance_m <= v * v / a:
        return 2.0 * math.sqrt(max(distance_m, 0.0) / a)
    return distance_m / v + v / a


def rest_to_rest_profile(
    distance_m: float, duration_s: float, t_s: FloatArray, cfg: PlannerConfig
) -> tuple[FloatArray, FloatArray]:
    """Distance (m) and speed (m/s) at times ``t_s`` ``(N,)`` of a rest-to-rest move taking exactly ``duration_s``.

    Accelerate at ``max_accel_mps2`` to the peak speed ``v_p``, cruise, brake at the same
    rate: ``v_p = (a T - sqrt(a^2 T^2 - 4 a d)) / 2``. Needs ``duration_s >=``
    :func:`rest_to_rest_min_time` (then ``v_p <= max_speed_mps``). Both outputs ``(N,)``.
    """
    a = cfg.max_accel_mps2
    disc = max(a * a * duration_s * duration_s - 4.0 * a * distance_m, 0.0)
    vp = 0.5 * (a * duration_s - math.sqrt(disc))
    ta = vp / a
    t = np.clip(np.asarray(t_s, dtype=np.float64), 0.0, duration_s)
    acc = np.minimum(t, ta)
    dec = np.clip(t - (duration_s - ta), 0.0, ta)
    dist = 0.5 * a * acc**2 + vp * np.clip(t - ta, 0.0, duration_s - 2.0 * ta) + vp * dec - 0.5 * a * dec**2
    speed = np.where(t < ta, a * t, np.where(t < duration_s - ta, vp, vp - a * dec))
    return np.minimum(dist, distance_m), np.maximum(speed, 0.0)


def edge_motion(
    start_xy: tuple[float, float],
    end_xy: tuple[float, float],
    t0_s: float,
    t1_s: float,
    t_s: FloatArray,
    cfg: PlannerConfig,
) -> tuple[FloatArray, FloatArray]:
    """Positions ``(N, 2)`` (m) and velocities ``(N, 2)`` (m/s) at absolute times ``t_s`` ``(N,)`` of a rest-to-rest edge."""
    dx, dy = end_xy[0] - start_xy[0], end_xy[1] - start_xy[1]
    d = math.hypot(dx, dy)
    if d < 1e-12:
        n = np.asarray(t_s).shape[0]
        return np.tile(start_xy, (n, 1)).astype(np.float64), np.zeros((n, 2))
    s, v = rest_to_rest_profile(d, t1_s - t0_s, np.asarray(t_s) - t0_s, cfg)
    u = np.array([dx / d, dy / d])
    return np.asarray(start_xy) + s[:, None] * u, v[:, None] * u


def edge_valid(
    checker: CollisionChecker,
    start_xy: tuple[float, float],
    end_xy: tuple[float, float],
    t0_s: float,
    t1_s: float,
    cfg: PlannerConfig,
) -> bool:
    """Whether the rest-to-rest edge from ``start_xy`` at ``t0_s`` to ``end_xy`` at ``t1_s`` is feasible and clear.

    Feasible: time runs forward and the move fits the speed and acceleration limits.
    Clear: every ``EDGE_CHECK_STEP_S`` and every map cell along it the checker accepts
    the position at its time.
    """
    d = math.hypot(end_xy[0] - start_xy[0], end_xy[1] - start_xy[1])
    duration = t1_s - t0_s
    if not duration > 0.0 or duration < rest_to_rest_min_time(d, cfg) - 1e-9:
        return False
    n = max(math.ceil(d / checker.grid.resolution_m), math.ceil(duration / EDGE_CHECK_STEP_S)) + 1
    t = np.linspace(t0_s, t1_s, n)
    pts, _ = edge_motion(start_xy, end_xy, t0_s, t1_s, t, cfg)
    return bool(np.all(checker.valid(pts, t)))


def scheduled_trajectory(waypoints_xy: FloatArray, times_s: FloatArray, cfg: PlannerConfig) -> Trajectory:
    """The rest-to-rest edges through ``waypoints_xy`` ``(M, 2)`` (m) at ``times_s`` ``(M,)`` (s), sampled every integration step.

    The trajectory's clock starts at 0 at the first waypoint.
    """
    ts, pos, vel = [np.array([times_s[0]])], [waypoints_xy[:1]], [np.zeros((1, 2))]
    for k in range(waypoints_xy.shape[0] - 1):
        t0, t1 = float(times_s[k]), float(times_s[k + 1])
        t = np.append(np.arange(t0 + cfg.integration_step_s, t1 - 1e-9, cfg.integration_step_s), t1)
        p, v = edge_motion(tuple(waypoints_xy[k]), tuple(waypoints_xy[k + 1]), t0, t1, t, cfg)
        v[-1] = 0.0
        ts.append(t)
        pos.append(p)
        vel.append(v)
    t_all, p_all, v_all = np.concatenate(ts), np.concatenate(pos), np.concatenate(vel)
    return Trajectory(t_all - t_all[0], p_all[:, 0], p_all[:, 1], v_all[:, 0], v_all[:, 1])
