"""The planning benchmark's length reference: the shortest path for the footprint, computed by neither planner.

Fast marching at uniform speed on a grid finer than the map, around the map and the
standing people, from the start into the goal's tolerance disc. Walking people are left
out (waiting for them costs no length), so it is a lower bound of every valid path's length.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import skfmm

from attendant.navigation.collision import PredictedPerson
from attendant.navigation.planner import PlannerConfig
from attendant.types import FloatArray, Pose2D
from attendant.world.grid import OccupancyGrid

REFERENCE_REFINE = 2
"""The length reference's grid has this many cells per map cell a side."""


@dataclass(frozen=True, eq=False)
class LengthReference:
    """Shortest-path lengths to a goal on a fine grid (see :func:`length_reference`).

    Attributes:
        distance_m: ``(H, W)`` geodesic distance (m) to the goal's tolerance disc, ``inf`` where blocked.
        origin_xy_m: world position of the grid's corner (m).
        cell_m: cell size (m).
    """

    distance_m: FloatArray
    origin_xy_m: tuple[float, float]
    cell_m: float

    def length_from(self, x_m: float, y_m: float) -> float:
        """The reference length (m) from ``(x_m, y_m)``: bilinear between free cell centres, else the cell's own."""
        d = self.distance_m
        u = (x_m - self.origin_xy_m[0]) / self.cell_m - 0.5
        v = (y_m - self.origin_xy_m[1]) / self.cell_m - 0.5
        i0, j0 = math.floor(v), math.floor(u)
        if 0 <= i0 < d.shape[0] - 1 and 0 <= j0 < d.shape[1] - 1:
            block = d[i0 : i0 + 2, j0 : j0 + 2]
            if np.all(np.isfinite(block)):
                fu, fv = u - j0, v - i0
                top = block[0, 0] * (1 - fu) + block[0, 1] * fu
                bottom = block[1, 0] * (1 - fu) + block[1, 1] * fu
                return float(top * (1 - fv) + bottom * fv)
        i = min(max(math.floor(v + 0.5), 0), d.shape[0] - 1)
        j = min(max(math.floor(u + 0.5), 0), d.shape[1] - 1)
        return float(d[i, j])


def length_reference(
    grid: OccupancyGrid,
    goal: Pose2D,
    people: Sequence[PredictedPerson],
    cfg: PlannerConfig,
    refine: int = REFERENCE_REFINE,
) -> LengthReference:
    """The shortest path for the robot's footprint to the goal, independent of both planners.

    Free space is what the common checker accepts without people: a point whose map cell
    has clearance ``>= robot_radius_m + map_margin_m``, and that is at least ``robot_radius_m
    + radius + person_margin_m`` from every standing person (speed ``<=
    static_person_speed_mps``). On a grid ``refine`` times finer than the map, fast
    marching at uniform speed (scikit-fmm ``distance``, second order) gives the geodesic
    distance from the disc of ``goal_tolerance_m`` around the goal. Walking people are not
    in it: a valid path can wait for them, which costs no length, so the reference is a
    lower bound of every valid path's length (up to the grid's discretisation).
    """
    h = grid.resolution_m / refine
    rows, cols = grid.height * refine, grid.width * refine
    xs = grid.origin.x_m + (np.arange(cols) + 0.5) * h
    ys = grid.origin.y_m + (np.arange(rows) + 0.5) * h
    clear = np.repeat(np.repeat(grid.distance_m, refine, axis=0), refine, axis=1)
    free = clear >= cfg.robot_radius_m + cfg.map_margin_m
    gx, gy = np.meshgrid(xs, ys)
    for p in people:
        if math.hypot(p.vx_mps, p.vy_mps) <= cfg.static_person_speed_mps:
            free &= np.hypot(gx - p.x_m, gy - p.y_m) >= cfg.robot_radius_m + p.radius_m + cfg.person_margin_m
    phi = np.ma.MaskedArray(np.hypot(gx - goal.x_m, gy - goal.y_m) - cfg.goal_tolerance_m, mask=~free)
    dist = skfmm.distance(phi, dx=h, order=2)
    out = np.asarray(np.ma.filled(dist, np.inf), dtype=np.float64)
    out = np.where(free, np.maximum(out, 0.0), np.inf)  # inside the tolerance disc: 0
    return LengthReference(out, (grid.origin.x_m, grid.origin.y_m), h)
