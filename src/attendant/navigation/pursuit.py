"""Pursuit of a moving goal: the reference a follower tracks when the way to its goal is clear.

A planner that plans to rest at its goal always brakes towards a goal that walks on, and
falls behind. Near the goal and with nothing in between, the follower instead tracks the
goal's own motion: the goal moves at constant velocity ``v_g`` from ``g``, and the robot's
reference converges on it exponentially with rate ``k`` (1/s)::

    p_ref(t) = g + v_g t + (p - g) e^{-k t}
    v_ref(t) = v_g - k (p - g) e^{-k t}

so that ``v_ref(0) = v_g + k (g - p)``: the person's velocity plus a proportional
correction, the classic following law. As a :class:`Trajectory` it goes through the same
controller (speed and acceleration limits, the stop check along the next second) as a plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray
from attendant.validation import require_non_negative, require_positive
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class PursuitConfig:
    """When and how the follower pursues its goal directly.

    Attributes:
        range_m: pursue only when the goal is at most this far from the robot (m); 0 disables.
        gain_per_s: the convergence rate ``k`` (1/s).
        horizon_s: length of the reference trajectory (s; at least the controller's check horizon).
        step_s: spacing of its samples (s).
        clearance_m: the straight segment to the goal must keep at least this far from the
            map's obstacles (m; the robot's radius plus a margin).
    """

    range_m: float = 2.0
    gain_per_s: float = 2.0
    horizon_s: float = 1.5
    step_s: float = 0.05
    clearance_m: float = 0.4

    def __post_init__(self) -> None:
        require_positive(self, "gain_per_s", "horizon_s", "step_s")
        require_non_negative(self, "range_m", "clearance_m")


def pursuit_trajectory(
    robot_xy_m: FloatArray, goal_xy_m: FloatArray, goal_velocity_mps: FloatArray, cfg: PursuitConfig
) -> Trajectory:
    """The reference from the robot's position ``(2,)`` onto the goal ``(2,)`` moving at ``(2,)`` m/s.

    Sampled every ``cfg.step_s`` over ``cfg.horizon_s`` from time 0 (now).
    """
    t = np.arange(0.0, cfg.horizon_s + 1e-9, cfg.step_s)
    decay = np.exp(-cfg.gain_per_s * t)
    e = np.asarray(robot_xy_m, dtype=np.float64) - np.asarray(goal_xy_m, dtype=np.float64)
    vg = np.asarray(goal_velocity_mps, dtype=np.float64)
    x = goal_xy_m[0] + vg[0] * t + e[0] * decay
    y = goal_xy_m[1] + vg[1] * t + e[1] * decay
    vx = vg[0] - cfg.gain_per_s * e[0] * decay
    vy = vg[1] - cfg.gain_per_s * e[1] * decay
    return Trajectory(t, x, y, vx, vy)


def segment_clear(grid: OccupancyGrid, a_xy_m: FloatArray, b_xy_m: FloatArray, clearance_m: float) -> bool:
    """Whether every point of the segment from ``a`` ``(2,)`` to ``b`` ``(2,)`` keeps ``clearance_m`` from obstacles.

    Sampled at half the grid's resolution; a point off the map is not clear.
    """
    a = np.asarray(a_xy_m, dtype=np.float64)
    b = np.asarray(b_xy_m, dtype=np.float64)
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / (0.5 * grid.resolution_m)) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    pts = a[None, :] + s * (b - a)[None, :]
    if not np.all(grid.clearance_m(pts) >= clearance_m):
        return False
    # off the grid the clearance reads 0, which only a zero clearance would accept
    return clearance_m > 0.0 or bool(np.all(grid.inside(pts)))
