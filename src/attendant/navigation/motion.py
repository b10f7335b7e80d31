"""Kinodynamic motion primitives of the omnidirectional base (pure kernels; the stepwise ones compiled with numba).

The base is a double integrator in the plane with bounded speed and acceleration.
A control is a velocity target ``u`` with ``|u| <= v_max``; at each integration
step of ``dt`` the velocity moves towards the target by at most ``a_max * dt``::

    v' = v + clip(u - v, a_max * dt),   p' = p + (v + v') / 2 * dt

Because ``v'`` is a convex combination of ``v`` and ``u``, ``|v'| <= v_max`` whenever
``|v| <= v_max``, and ``|v' - v| / dt <= a_max`` by construction: every rollout is
feasible for the robot.
"""

from __future__ import annotations

import bisect
import itertools
import math

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray


@numba.njit(cache=True)
def _toward_velocity(
    px: float, py: float, vx: float, vy: float, ux: float, uy: float, dv_max: float, dt_s: float
) -> tuple[float, float, float, float]:
    """One step ``dt_s`` (s) changing velocity ``(vx, vy)`` towards ``(ux, uy)`` by at most ``dv_max``
    (m/s); position by the trapezoid rule. Returns the new ``(px, py, vx, vy)`` (m, m/s)."""
    ddx, ddy = ux - vx, uy - vy
    dn = math.hypot(ddx, ddy)
    scale = min(1.0, dv_max / dn) if dn > 1e-12 else 1.0
    nvx, nvy = vx + ddx * scale, vy + ddy * scale
    return px + 0.5 * (vx + nvx) * dt_s, py + 0.5 * (vy + nvy) * dt_s, nvx, nvy


def rollout(
    p0: FloatArray,
    v0: FloatArray,
    targets: FloatArray,
    arrive_rows: NDArray[np.bool_],
    goal_xy: FloatArray,
    n_steps: int,
    dt_s: float,
    v_max: float,
    a_max: float,
    brake_mps2: float,
) -> tuple[FloatArray, FloatArray]:
    """Simulate ``K`` controls from one state.

    Args:
        p0: start position ``(2,)`` (m).
        v0: start velocity ``(2,)`` (m/s).
        targets: velocity targets ``(K, 2)`` held for the whole rollout (m/s).
        arrive_rows: ``(K,)``; rows that follow :func:`arrive_rollout` towards
            ``goal_xy`` instead of a fixed target.
        goal_xy: goal ``(2,)`` (m).
        n_steps: integration steps.
        dt_s: step (s).
        v_max, a_max, brake_mps2: limits (m/s, m/s^2).

    Returns:
        Positions and velocities ``(K, n_steps, 2)`` after each step.
    """
    # A constant target moves the velocity along the straight line from v0 to u
    # at a_max until it gets there, so every fixed row has a closed form.
    u = np.asarray(targets, dtype=np.float64)
    du = u - v0[None, :]
    gap = np.hypot(du[:, 0], du[:, 1])
    steps = np.arange(1, n_steps + 1, dtype=np.float64)
    lam = np.minimum(1.0, (a_max * dt_s) * steps[None, :] / np.maximum(gap, 1e-12)[:, None])
    vel = v0[None, None, :] + lam[:, :, None] * du[:, None, :]
    prev = np.concatenate([np.broadcast_to(v0, (u.shape[0], 1, 2)), vel[:, :-1]], axis=1)
    pos = p0[None, None, :] + np.cumsum(0.5 * (prev + vel) * dt_s, axis=1)
    for k in np.flatnonzero(arrive_rows).tolist():
        pk, vk = arrive_rollout(p0, v0, goal_xy, n_steps, dt_s, v_max, a_max, brake_mps2)
        pos[k] = pk
        vel[k] = vk
    return pos, vel


@numba.njit(cache=True)
def arrive_rollout(
    p0: FloatArray,
    v0: FloatArray,
    goal_xy: FloatArray,
    n_steps: int,
    dt_s: float,
    v_max: float,
    a_max: float,
    brake_mps2: float,
) -> tuple[FloatArray, FloatArray]:
    """Braking arrival at ``goal_xy`` ``(2,)``: positions and velocities ``(n_steps, 2)``.

    Each step's target points at the goal at ``min(v_max, sqrt(2 * brake * d))`` for the
    distance ``d``, so the robot comes to rest there.
    """
    px, py = float(p0[0]), float(p0[1])
    vx, vy = float(v0[0]), float(v0[1])
    gx, gy = float(goal_xy[0]), float(goal_xy[1])
    dv_max = a_max * dt_s
    pos = np.empty((n_steps, 2))
    vel = np.empty((n_steps, 2))
    for i in range(n_steps):
        dx, dy = gx - px, gy - py
        dist = math.hypot(dx, dy)
        speed = min(v_max, math.sqrt(2.0 * brake_mps2 * dist))
        ux, uy = (dx * speed / dist, dy * speed / dist) if dist > 1e-9 else (0.0, 0.0)
        px, py, vx, vy = _toward_velocity(px, py, vx, vy, ux, uy, dv_max, dt_s)
        pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1] = px, py, vx, vy
    return pos, vel


def densify(polyline: FloatArray, spacing_m: float) -> FloatArray:
    """Points ``(S, 2)`` along ``polyline`` ``(M, 2)`` at most ``spacing_m`` apart (vertices kept)."""
    out = [polyline[:1]]
    for a, b in itertools.pairwise(polyline):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing_m))
        s = np.arange(1, n + 1, dtype=np.float64)[:, None] / n
        out.append(a[None, :] + s * (b - a)[None, :])
    return np.vstack(out)


def pursue_polyline(
    p0: FloatArray,
    v0: FloatArray,
    polyline: FloatArray,
    dt_s: float,
    max_steps: int,
    v_max: float,
    a_max: float,
    brake_mps2: float,
    lookahead_m: float,
    goal_tolerance_m: float,
    goal_speed_mps: float,
) -> tuple[FloatArray, FloatArray, bool]:
    """Follow ``polyline`` ``(M, 2)`` from ``(p0, v0)`` with a pure-pursuit velocity target.

    The target points at the polyline ``lookahead_m`` ahead of the robot's nearest
    point on it (searched forward only), at a speed that lets the robot stop at the
    polyline's end; over the last ``lookahead_m`` it brakes towards the end point. Ends
    once within ``goal_tolerance_m`` of the end and slower than ``goal_speed_mps``.

    Returns:
        Positions and velocities ``(S, 2)`` after each step, and whether the end was reached.
    """
    spacing = 0.05
    dense = densify(np.asarray(polyline, dtype=np.float64), spacing)
    xs = dense[:, 0].tolist()
    ys = dense[:, 1].tolist()
    steps_seg = np.hypot(np.diff(dense[:, 0]), np.diff(dense[:, 1]))
    arc = np.concatenate([[0.0], np.cumsum(steps_seg)]).tolist()
    total = arc[-1]
    n = len(xs)
    ex, ey = xs[-1], ys[-1]
    px, py = float(p0[0]), float(p0[1])
    vx, vy = float(v0[0]), float(v0[1])
    dv_max = a_max * dt_s
    window = math.ceil(2.0 * v_max * dt_s / spacing) + 3
    idx = 0
    out: list[tuple[float, float, float, float]] = []
    reached = False
    for _ in range(max_steps):
        best_d = math.inf
        best_i = idx
        for i in range(idx, min(n, idx + window)):
            d = (xs[i] - px) ** 2 + (ys[i] - py) ** 2
            if d < best_d:
                best_d, best_i = d, i
        idx = best_i
        s_here = arc[idx]
        dist_end = math.hypot(ex - px, ey - py)
        if total - s_here <= lookahead_m:
            speed = min(v_max, math.sqrt(2.0 * brake_mps2 * dist_end))
            dx, dy = ex - px, ey - py
        else:
            j = min(bisect.bisect_left(arc, s_here + lookahead_m, lo=idx), n - 1)
            speed = min(v_max, math.sqrt(2.0 * brake_mps2 * max(total - s_here, dist_end)))
            dx, dy = xs[j] - px, ys[j] - py
        norm = math.hypot(dx, dy)
        ux, uy = (dx * speed / norm, dy * speed / norm) if norm > 1e-9 else (0.0, 0.0)
        px, py, vx, vy = _toward_velocity(px, py, vx, vy, ux, uy, dv_max, dt_s)
        out.append((px, py, vx, vy))
        if math.hypot(ex - px, ey - py) <= goal_tolerance_m and math.hypot(vx, vy) <= goal_speed_mps:
            reached = True
            break
    if not out:
        return np.zeros((0, 2)), np.zeros((0, 2)), False
    arr = np.asarray(out, dtype=np.float64)
    return arr[:, :2].copy(), arr[:, 2:].copy(), reached
