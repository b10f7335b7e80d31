"""Warm starts of the kinodynamic planner from the previous cycle's trajectory.

Positions are ``(2,)`` or ``(K, 2)`` arrays in the map frame (m), velocities likewise
(m/s), times in seconds from now.
"""

from __future__ import annotations

import numpy as np

from attendant.navigation.collision import CollisionChecker
from attendant.navigation.planner_config import PlannerConfig
from attendant.navigation.planner_refinement import (
    pursuit_timing,
    tighten_polyline,
    trajectory_valid,
    waypoint_stride,
)
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray


def warm_candidate(
    cfg: PlannerConfig,
    prev: Trajectory,
    p0: FloatArray,
    v0: FloatArray,
    goal_xy: FloatArray,
    checker: CollisionChecker,
) -> Trajectory | None:
    """The warm plan from the robot's state ``(p0, v0)`` along the tail of ``prev``; None if there is none.

    ``prev`` qualifies when it ends within 0.5 m of ``goal_xy`` and passes within 0.5 m of
    ``p0``; its tail starts after the sample nearest ``p0``. Two candidates are tried: the
    tail blended onto the current state (:func:`reuse_tail`), and the tail's waypoints (every
    :func:`waypoint_stride` samples) tightened and re-timed by pure pursuit; the faster valid
    one wins. If neither is valid, the whole tail is followed with half the lookahead. Every
    rollout runs for at most ``2 * max(duration, 1) + 5`` s and must pass ``checker``.
    """
    pts = prev.positions
    if float(np.hypot(*(pts[-1] - goal_xy))) > 0.5:
        return None
    nearest = int(np.argmin(np.hypot(*(pts - p0).T)))
    if float(np.hypot(*(pts[nearest] - p0))) > 0.5:
        return None
    stride = waypoint_stride(cfg)
    tail = np.vstack([p0[None, :], pts[nearest + 1 :: stride], goal_xy[None, :]])
    max_time = 2.0 * max(prev.duration_s, 1.0) + 5.0
    reused = reuse_tail(cfg, prev, nearest, p0, v0, goal_xy, checker)
    found = [reused] if reused is not None else []
    short = pursuit_timing(cfg, p0, v0, tighten_polyline(tail, checker, cfg.pull_iterations), max_time, cfg.lookahead_m)
    if short is not None and trajectory_valid(short, checker):
        found.append(short)
    if not found:
        dense = np.vstack([p0[None, :], pts[nearest + 1 :], goal_xy[None, :]])
        close = pursuit_timing(cfg, p0, v0, dense, max_time, 0.5 * cfg.lookahead_m)
        if close is not None and trajectory_valid(close, checker):
            found.append(close)
    return min(found, key=lambda t: t.duration_s) if found else None


def reuse_tail(
    cfg: PlannerConfig,
    prev: Trajectory,
    index: int,
    p0: FloatArray,
    v0: FloatArray,
    goal_xy: FloatArray,
    checker: CollisionChecker,
) -> Trajectory | None:
    """The previous trajectory from sample ``index`` on, blended onto the current state ``(p0, v0)``.

    The offsets in position ``e_p = p0 - p[index]`` and velocity ``e_v = v0 - v[index]`` decay
    over ``T = k * dt`` (``k = round(cfg.reuse_blend_s / dt)``, clipped to the tail) by a cubic
    Hermite correction of the velocity: with ``s = min(i / k, 1)`` at sample ``i``::

        v_i += h00'(s) e_p / T + h10'(s) e_v   (while s < 1),
        h00'(s) = 6 s^2 - 6 s,   h10'(s) = 3 s^2 - 4 s + 1,

    i.e. the derivative of ``e(s) = h00(s) e_p + h10(s) T e_v``; positions are re-integrated
    from ``p0`` by the trapezoid rule. Rejected (None) when ``|e_p| > reuse_position_tolerance_m``
    or ``|e_v| > 0.3`` m/s, the tail has fewer than 2 samples, a speed or acceleration limit is
    exceeded, the end is not at rest at the goal, or ``checker`` fails.
    """
    dt = cfg.integration_step_s
    e_p = p0 - prev.positions[index]
    e_v = v0 - prev.velocities[index]
    if float(np.hypot(*e_p)) > cfg.reuse_position_tolerance_m or float(np.hypot(*e_v)) > 0.3:
        return None
    vel = prev.velocities[index:].copy()
    n = vel.shape[0]
    if n < 2:
        return None
    k = max(1, min(n - 1, round(cfg.reuse_blend_s / dt)))
    span = k * dt
    sfrac = np.minimum(np.arange(n, dtype=np.float64) / k, 1.0)[:, None]
    dh00 = 6.0 * sfrac**2 - 6.0 * sfrac
    dh10 = 3.0 * sfrac**2 - 4.0 * sfrac + 1.0
    vel += np.where(sfrac < 1.0, dh00 * e_p[None, :] / span + dh10 * e_v[None, :], 0.0)
    pos = p0[None, :] + np.vstack([np.zeros((1, 2)), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])
    speed_ok = float(np.hypot(vel[:, 0], vel[:, 1]).max()) <= cfg.max_speed_mps + 1e-9
    acc = np.diff(vel, axis=0) / dt
    acc_ok = float(np.hypot(acc[:, 0], acc[:, 1]).max()) <= cfg.max_accel_mps2 + 1e-9
    end_ok = (
        float(np.hypot(*(pos[-1] - goal_xy))) <= cfg.goal_tolerance_m
        and float(np.hypot(*vel[-1])) <= cfg.goal_speed_mps
    )
    if not (speed_ok and acc_ok and end_ok):
        return None
    traj = Trajectory(dt * np.arange(n, dtype=np.float64), pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1])
    return traj if trajectory_valid(traj, checker) else None
