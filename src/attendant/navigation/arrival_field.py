"""Arrival-time field: the time to reach the goal from every cell, by fast marching.

Ardiyanto and Miura guide their randomized tree with a field of arrival times
computed by the fast marching method from the goal. Here the front moves at a speed
that depends on the clearance ``c`` (m) to the nearest blocked cell::

    v(c) = v_max * (f_min + (1 - f_min) * clip((c - r) / (c_safe - r), 0, 1))   for c >= r
    v(c) = 0 (impassable)                                                        for c <  r

with ``r`` the robot radius, ``c_safe`` the clearance at which full speed is allowed
and ``f_min`` the speed fraction right at the inflated boundary. Paths that descend
the field are therefore both short and clear of obstacles. Cells the front never
reaches (impassable or cut off) have an arrival time of ``inf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import skfmm
from numpy.typing import NDArray

from attendant.navigation.errors import EmptyMapError, GoalEnclosed, GoalInCollision, GoalOffMap
from attendant.types import FloatArray
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class ArrivalFieldConfig:
    """Parameters of the arrival-time field.

    Attributes:
        max_speed_mps: front speed far from obstacles (m/s); the robot's top speed.
        robot_radius_m: cells with less clearance than this are impassable (m).
        safe_clearance_m: clearance from which the full speed applies (m).
        min_speed_fraction: speed fraction at the impassable boundary, in ``(0, 1]``.
        fmm_order: fast-marching order, 1 or 2 (scikit-fmm).
        cell_factor: the field's cells are ``cell_factor`` x ``cell_factor`` map cells
            (clearance is the smallest over the block, so coarsening only adds caution).
    """

    max_speed_mps: float = 1.0
    robot_radius_m: float = 0.30
    safe_clearance_m: float = 0.80
    min_speed_fraction: float = 0.15
    fmm_order: int = 2
    cell_factor: int = 1

    def __post_init__(self) -> None:
        if not (self.max_speed_mps > 0 and math.isfinite(self.max_speed_mps)):
            raise ValueError(f"max_speed_mps must be positive, got {self.max_speed_mps}")
        if not self.robot_radius_m >= 0:
            raise ValueError(f"robot_radius_m must be >= 0, got {self.robot_radius_m}")
        if not self.safe_clearance_m > self.robot_radius_m:
            raise ValueError("safe_clearance_m must exceed robot_radius_m")
        if not 0 < self.min_speed_fraction <= 1:
            raise ValueError(f"min_speed_fraction must be in (0, 1], got {self.min_speed_fraction}")
        if self.fmm_order not in (1, 2):
            raise ValueError(f"fmm_order must be 1 or 2, got {self.fmm_order}")
        if self.cell_factor < 1:
            raise ValueError(f"cell_factor must be >= 1, got {self.cell_factor}")


def clearance_speed(clearance_m: FloatArray, cfg: ArrivalFieldConfig) -> FloatArray:
    """Front speed (m/s) for clearances (m) of any shape; 0 where impassable."""
    c = np.asarray(clearance_m, dtype=np.float64)
    ramp = np.clip((c - cfg.robot_radius_m) / (cfg.safe_clearance_m - cfg.robot_radius_m), 0.0, 1.0)
    v = cfg.max_speed_mps * (cfg.min_speed_fraction + (1.0 - cfg.min_speed_fraction) * ramp)
    return np.asarray(np.where(c >= cfg.robot_radius_m, v, 0.0), dtype=np.float64)


@dataclass(frozen=True, eq=False)
class ArrivalField:
    """Arrival times to a goal over a grid.

    The field's cells are squares of ``resolution_m`` starting at ``origin_xy_m``
    (coarser than the map's when ``cfg.cell_factor > 1``).

    Attributes:
        grid: the map the field was computed on.
        goal_xy_m: goal position ``(2,)`` in the map frame (m).
        origin_xy_m: lower-left corner ``(2,)`` of field cell ``[0, 0]`` (m).
        resolution_m: field cell size (m).
        time_s: arrival time (s) at each cell centre, ``(H, W)``; ``inf`` where unreachable.
        speed_mps: front speed at each cell, ``(H, W)``.
        padded_s: ``time_s`` with unreachable cells set above every reachable one, ``(H, W)``.
        grad_x: d(padded_s)/dx (s/m), ``(H, W)``.
        grad_y: d(padded_s)/dy (s/m), ``(H, W)``.
        cfg: the configuration used.
    """

    grid: OccupancyGrid
    goal_xy_m: FloatArray
    origin_xy_m: FloatArray
    resolution_m: float
    time_s: FloatArray
    speed_mps: FloatArray
    padded_s: FloatArray
    grad_x: FloatArray
    grad_y: FloatArray
    cfg: ArrivalFieldConfig

    @cached_property
    def reachable(self) -> NDArray[np.bool_]:
        """Cells with a finite arrival time, ``(H, W)``."""
        return np.asarray(np.isfinite(self.time_s))

    def time_at(self, xy_m: FloatArray) -> FloatArray:
        """Arrival time (s) at points ``(N, 2)``, bilinear between cell centres; ``inf`` if unreachable.

        A point counts as reachable when the cell it lies in is reachable.
        """
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        h, w = self.time_s.shape
        g = (pts - self.origin_xy_m) / self.resolution_m
        cell = np.floor(g).astype(np.int64)
        inside = (cell[:, 0] >= 0) & (cell[:, 0] < w) & (cell[:, 1] >= 0) & (cell[:, 1] < h)
        lo = np.minimum(np.maximum(np.floor(g - 0.5).astype(np.int64), 0), [max(w - 2, 0), max(h - 2, 0)])
        a = np.minimum(np.maximum(g - 0.5 - lo, 0.0), 1.0)
        ix0, iy0 = lo[:, 0], lo[:, 1]
        ix1, iy1 = np.minimum(ix0 + 1, w - 1), np.minimum(iy0 + 1, h - 1)
        ax, ay = a[:, 0], a[:, 1]
        t = self.padded_s
        val = (t[iy0, ix0] * (1 - ax) + t[iy0, ix1] * ax) * (1 - ay) + (t[iy1, ix0] * (1 - ax) + t[iy1, ix1] * ax) * ay
        cx = np.minimum(np.maximum(cell[:, 0], 0), w - 1)
        cy = np.minimum(np.maximum(cell[:, 1], 0), h - 1)
        reach = inside & self.reachable[cy, cx]
        return np.asarray(np.where(reach, val, np.inf), dtype=np.float64)

    def gradient_at(self, xy_m: FloatArray) -> FloatArray:
        """Gradient (s/m) of the arrival time at points ``(N, 2)``, ``(N, 2)`` as ``[d/dx, d/dy]``.

        Nearest cell; unreachable cells count as slower than any reachable one, so the
        gradient points away from obstacles next to them.
        """
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        h, w = self.time_s.shape
        ix = np.clip(np.floor((pts[:, 0] - self.origin_xy_m[0]) / self.resolution_m).astype(np.int64), 0, w - 1)
        iy = np.clip(np.floor((pts[:, 1] - self.origin_xy_m[1]) / self.resolution_m).astype(np.int64), 0, h - 1)
        return np.stack([self.grad_x[iy, ix], self.grad_y[iy, ix]], axis=1)

    def descent_path(self, start_xy_m: FloatArray, step_m: float, goal_tolerance_m: float) -> FloatArray:
        """Steepest-descent path from ``start_xy_m`` ``(2,)`` to the goal, ``(K, 2)``.

        Steps of ``step_m`` along the negative (bilinear) gradient; the path ends at
        the goal once within ``goal_tolerance_m``. This is the field's optimal path:
        its length is the reference the planner's paths are measured against. An
        unreachable start gives a one-point path.
        """
        p = np.asarray(start_xy_m, dtype=np.float64).reshape(2).copy()
        pts = [p.copy()]
        if not np.isfinite(self.time_at(p)[0]):
            return np.asarray(pts)
        h = 0.5 * self.resolution_m
        rows, cols = self.time_s.shape
        max_steps = int(4 * (rows + cols) * self.resolution_m / step_m) + 10
        for _ in range(max_steps):
            if float(np.hypot(*(p - self.goal_xy_m))) <= goal_tolerance_m:
                break
            probe = np.array([[p[0] + h, p[1]], [p[0] - h, p[1]], [p[0], p[1] + h], [p[0], p[1] - h]])
            tx1, tx0, ty1, ty0 = self.time_at(probe)
            grad = np.array([tx1 - tx0, ty1 - ty0]) / (2 * h)
            norm = float(np.hypot(*grad))
            if not np.isfinite(norm) or norm < 1e-9:
                break
            p = p - step_m * grad / norm
            pts.append(p.copy())
        pts.append(self.goal_xy_m.copy())
        return np.asarray(pts)


def check_goal(grid: OccupancyGrid, goal_xy_m: FloatArray, robot_radius_m: float) -> None:
    """Raise the typed error for an unusable map or goal ``(2,)``; return None when fine."""
    if not (grid.data == 0).any():
        raise EmptyMapError("the map has no free cell")
    goal = np.asarray(goal_xy_m, dtype=np.float64).reshape(1, 2)
    if not np.all(np.isfinite(goal)) or not bool(grid.inside(goal)[0]):
        lo_x, hi_x, lo_y, hi_y = grid.extent_m
        raise GoalOffMap(
            f"goal ({goal[0, 0]:.2f}, {goal[0, 1]:.2f}) m is off the map "
            f"[{lo_x:.2f}, {hi_x:.2f}] x [{lo_y:.2f}, {hi_y:.2f}] m"
        )
    clearance = float(grid.clearance_m(goal)[0])
    if clearance < robot_radius_m:
        raise GoalInCollision(
            f"goal ({goal[0, 0]:.2f}, {goal[0, 1]:.2f}) m has clearance {clearance:.2f} m "
            f"< robot radius {robot_radius_m:.2f} m"
        )


def arrival_time_field(grid: OccupancyGrid, goal_xy_m: FloatArray, cfg: ArrivalFieldConfig) -> ArrivalField:
    """Fast-marching arrival times from ``goal_xy_m`` ``(2,)`` over ``grid``.

    The zero level set is a circle of one cell radius around the goal, so the
    field is sub-cell accurate: in free space ``time_s == distance / max_speed``.
    Raises :class:`EmptyMapError`, :class:`GoalOffMap`, :class:`GoalInCollision` or
    :class:`GoalEnclosed`.
    """
    goal = np.asarray(goal_xy_m, dtype=np.float64).reshape(2)
    check_goal(grid, goal, cfg.robot_radius_m)
    f = cfg.cell_factor
    res = grid.resolution_m * f
    rows, cols = -(-grid.height // f), -(-grid.width // f)
    clearance = np.zeros((rows * f, cols * f))
    clearance[: grid.height, : grid.width] = grid.distance_m
    clearance = clearance.reshape(rows, f, cols, f).min(axis=(1, 3))
    origin = np.array([grid.origin.x_m, grid.origin.y_m])
    xs = origin[0] + (np.arange(cols) + 0.5) * res
    ys = origin[1] + (np.arange(rows) + 0.5) * res
    dist = np.hypot(xs[None, :] - goal[0], ys[:, None] - goal[1])
    seed_radius = res
    speed = clearance_speed(clearance, cfg)
    impassable: NDArray[np.bool_] = np.asarray(speed <= 0.0)
    near_goal = dist <= seed_radius
    phi = np.ma.MaskedArray(dist - seed_radius, mask=impassable & ~near_goal)
    fmm_speed = np.where(impassable, cfg.max_speed_mps * cfg.min_speed_fraction, speed)
    goal_speed = float(clearance_speed(grid.clearance_m(goal.reshape(1, 2)), cfg)[0])
    try:
        travel = skfmm.travel_time(phi, fmm_speed, dx=res, order=cfg.fmm_order)
    except ValueError as exc:  # scikit-fmm: "the array phi contains no zero contour" (every neighbour masked)
        raise GoalEnclosed(
            f"goal ({goal[0]:.2f}, {goal[1]:.2f}) m is walled in at the field's {res:.2f} m cells: {exc}"
        ) from None
    from_seed = np.ma.filled(np.ma.masked_invalid(travel), np.inf).astype(np.float64)
    time_s = np.where(near_goal, dist / goal_speed, np.abs(from_seed) + seed_radius / goal_speed)
    time_s[impassable & ~near_goal] = np.inf
    finite = np.isfinite(time_s)
    top = float(time_s[finite].max()) if finite.any() else 0.0
    padded = np.where(finite, time_s, 2.0 * top + 10.0)
    grad_y, grad_x = np.gradient(padded, res)
    return ArrivalField(
        grid, goal.copy(), origin, res, time_s, speed, padded, np.asarray(grad_x), np.asarray(grad_y), cfg
    )
