"""The free space around a waiting position: cell windows, line of sight and path lengths.

Used by the waiting-position search
(:class:`~attendant.behaviour.waiting_position.WaitingPositionPlanner`): a
:class:`CellWindow` is the rectangle of map cells it searches; within it,
:func:`seed_cell` is where paths from the robot start, :func:`segment_free` and
:func:`travel_distance_m` measure paths (straight and fast-marching), and
:func:`view_limit_m` how far the seated person sees along each bearing.

Arrays over a window have shape ``(H, W)`` indexed ``[iy, ix]``, ``iy`` growing with ``y``
(like :class:`~attendant.world.grid.OccupancyGrid`); coordinates are in the map frame (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import skfmm
from numpy.typing import NDArray

from attendant.behaviour.waiting_types import BoolArray
from attendant.types import FloatArray, Pose2D
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class CellWindow:
    """A rectangle of grid cells ``[iy0:iy1, ix0:ix1]`` and its cell-centre coordinates.

    Attributes:
        ix0: first column of the window in the grid.
        ix1: one past its last column.
        iy0: first row of the window in the grid.
        iy1: one past its last row.
        xs_m: x of the cell centres (m), shape ``(1, W)``.
        ys_m: y of the cell centres (m), shape ``(H, 1)``.
    """

    ix0: int
    ix1: int
    iy0: int
    iy1: int
    xs_m: FloatArray
    ys_m: FloatArray

    def around(self, x_m: float, y_m: float, radius_m: float, res: float) -> tuple[slice, slice]:
        """Row and column slices of the window's cells within ``radius_m`` (square) of a point.

        Args:
            x_m: x of the point (m).
            y_m: y of the point (m).
            radius_m: half the edge of the square (m).
            res: cell size (m).
        """
        x0 = float(self.xs_m[0, 0]) - 0.5 * res
        y0 = float(self.ys_m[0, 0]) - 0.5 * res
        w, h = self.xs_m.shape[1], self.ys_m.shape[0]
        c0 = min(w, max(0, math.floor((x_m - radius_m - x0) / res)))
        c1 = min(w, max(0, math.ceil((x_m + radius_m - x0) / res)))
        r0 = min(h, max(0, math.floor((y_m - radius_m - y0) / res)))
        r1 = min(h, max(0, math.ceil((y_m + radius_m - y0) / res)))
        return slice(r0, r1), slice(c0, c1)

    @property
    def rows(self) -> slice:
        """The window's rows in the grid."""
        return slice(self.iy0, self.iy1)

    @property
    def cols(self) -> slice:
        """The window's columns in the grid."""
        return slice(self.ix0, self.ix1)

    def extent_m(self, res: float) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the window's cell edges (m), for cells of ``res`` (m)."""
        return (
            float(self.xs_m[0, 0] - 0.5 * res),
            float(self.xs_m[0, -1] + 0.5 * res),
            float(self.ys_m[0, 0] - 0.5 * res),
            float(self.ys_m[-1, 0] + 0.5 * res),
        )


def cell_window(grid: OccupancyGrid, x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> CellWindow:
    """The grid's cells covering ``[x_lo, x_hi] x [y_lo, y_hi]`` (m), clipped to the grid."""
    res = grid.resolution_m
    ix0 = max(0, math.floor((x_lo - grid.origin.x_m) / res))
    ix1 = min(grid.width, math.ceil((x_hi - grid.origin.x_m) / res))
    iy0 = max(0, math.floor((y_lo - grid.origin.y_m) / res))
    iy1 = min(grid.height, math.ceil((y_hi - grid.origin.y_m) / res))
    xs = grid.origin.x_m + (np.arange(ix0, ix1, dtype=np.float64) + 0.5) * res
    ys = grid.origin.y_m + (np.arange(iy0, iy1, dtype=np.float64) + 0.5) * res
    return CellWindow(ix0, ix1, iy0, iy1, xs[None, :], ys[:, None])


def segment_free(free: BoolArray, win: CellWindow, res: float, a_xy: FloatArray, b_xy: FloatArray) -> bool:
    """Whether the segment from ``a_xy`` to ``b_xy`` (m, shape ``(2,)``) stays on ``free`` cells.

    ``free`` ``(H, W)`` covers ``win``; the segment is sampled every half cell of ``res`` (m),
    and leaving the window counts as blocked.
    """
    length = float(np.hypot(*(b_xy - a_xy)))
    n = max(2, math.ceil(length / (0.5 * res)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = a_xy[None, :] + t * (b_xy - a_xy)[None, :]
    x0 = float(win.xs_m[0, 0]) - 0.5 * res
    y0 = float(win.ys_m[0, 0]) - 0.5 * res
    ix = np.floor((pts[:, 0] - x0) / res).astype(np.int64)
    iy = np.floor((pts[:, 1] - y0) / res).astype(np.int64)
    h, w = free.shape
    if ix.min() < 0 or iy.min() < 0 or ix.max() >= w or iy.max() >= h:
        return False
    return bool(free[iy, ix].all())


def travel_distance_m(passable: BoolArray, seed: tuple[int, int], res: float, pool: int) -> FloatArray:
    """Fast-marching path length (m) from cell ``seed`` ``(iy, ix)`` through ``passable`` cells.

    The passable mask ``(H, W)`` is first reduced to ``pool`` x ``pool`` blocks (a block is
    passable if any of its cells is); with the robot's inflation keeping every obstacle at
    least ``2 * robot_radius_m`` thick, this cannot open a wall as long as
    ``pool * res <= robot_radius_m``. Returns the block field ``(ceil(H / pool), ceil(W / pool))``,
    ``inf`` where unreachable (or everywhere, if the seed's block has no passable neighbour).
    """
    h, w = passable.shape
    ph, pw = -(-h // pool) * pool, -(-w // pool) * pool
    padded = np.zeros((ph, pw), dtype=bool)
    padded[:h, :w] = passable
    coarse = padded.reshape(ph // pool, pool, pw // pool, pool).any(axis=(1, 3))
    phi = np.ones(coarse.shape)
    phi[seed[0] // pool, seed[1] // pool] = -1.0
    try:
        travel = skfmm.distance(np.ma.MaskedArray(phi, ~coarse), dx=res * pool)
    except ValueError:
        return np.full(coarse.shape, np.inf)
    return np.asarray(np.ma.filled(travel, np.inf), dtype=np.float64)


def view_limit_m(grid: OccupancyGrid, origin: Pose2D, bearings_rad: FloatArray, max_range_m: float) -> FloatArray:
    """Distance (m) to the first occupied map cell seen from ``origin`` along each bearing.

    Rays are cast every degree out to ``max_range_m`` in steps of half a cell (off-map counts
    as occupied). Occupied cells a ray starts in (a seat drawn into the map under the person)
    are passed through until its first free cell. ``bearings_rad`` (rad, map frame, any shape)
    picks the nearest ray. Returns an array of that shape, ``inf`` where the ray hits nothing.
    """
    n_rays = 360
    res = grid.resolution_m
    radii = np.arange(0.0, max_range_m / res + 0.5, 0.5)  # cells
    angles = np.arange(n_rays) * (2.0 * math.pi / n_rays)
    fx = (origin.x_m - grid.origin.x_m) / res + np.cos(angles)[:, None] * radii[None, :]
    fy = (origin.y_m - grid.origin.y_m) / res + np.sin(angles)[:, None] * radii[None, :]
    on = (fx >= 0) & (fx < grid.width) & (fy >= 0) & (fy < grid.height)
    ix = np.clip(fx, 0, grid.width - 1).astype(np.intp)
    iy = np.clip(fy, 0, grid.height - 1).astype(np.intp)
    hit = grid.occupied[iy, ix] | ~on
    hit &= np.logical_or.accumulate(~hit, axis=1)
    first = np.where(hit.any(axis=1), radii[np.argmax(hit, axis=1)] * res, np.inf)
    k = np.rint(bearings_rad / (2.0 * math.pi / n_rays)).astype(np.int64) % n_rays
    return np.asarray(first[k], dtype=np.float64)


def seed_cell(
    free: BoolArray, win: CellWindow, res: float, robot: Pose2D, max_radius_m: float
) -> tuple[int, int] | None:
    """The free cell ``(iy, ix)`` of ``win`` paths start from: the robot's own, else the nearest free one.

    Args:
        free: free cells ``(H, W)`` of ``win``.
        win: the searched window.
        res: cell size (m).
        robot: the robot's pose (map frame).
        max_radius_m: how far from the robot (m) a free cell is looked for when its own is not free.

    Returns:
        The cell, or None when no free cell lies within ``max_radius_m``.
    """
    xs, ys = win.xs_m, win.ys_m
    ix = math.floor((robot.x_m - (xs[0, 0] - 0.5 * res)) / res)
    iy = math.floor((robot.y_m - (ys[0, 0] - 0.5 * res)) / res)
    if 0 <= iy < free.shape[0] and 0 <= ix < free.shape[1] and free[iy, ix]:
        return (iy, ix)
    d = np.hypot(xs - robot.x_m, ys - robot.y_m)
    d = np.where(free, d, np.inf)
    k = int(np.argmin(d))
    if not math.isfinite(float(d.flat[k])) or float(d.flat[k]) > max_radius_m:
        return None
    jy, jx = np.unravel_index(k, d.shape)
    return (int(jy), int(jx))


def nearest_by_path(
    ties: NDArray[np.intp], passable: BoolArray, win: CellWindow, res: float, seed: tuple[int, int], pool: int
) -> int:
    """The flat index among ``ties`` with the shortest path from ``seed`` through ``passable``.

    ``ties`` are flat indices into the ``(H, W)`` window ``win``. When the segment from the
    seed to the candidate nearest in straight line is free, that candidate is taken (its
    straight-line length is then its path length, and no other path is shorter); otherwise all
    ties are ranked by the fast-marching travel distance (:func:`travel_distance_m` on ``pool``
    x ``pool`` blocks; ties within a block by straight-line length).
    """
    if ties.size == 1:
        return int(ties[0])
    iy, ix = np.unravel_index(ties, passable.shape)
    cx = win.xs_m[0, ix]
    cy = win.ys_m[iy, 0]
    sx, sy = float(win.xs_m[0, seed[1]]), float(win.ys_m[seed[0], 0])
    euclid = np.hypot(cx - sx, cy - sy)
    first = int(np.argmin(euclid))
    start = np.array([sx, sy])
    if segment_free(passable, win, res, start, np.array([cx[first], cy[first]])):
        return int(ties[first])
    travel = travel_distance_m(passable, seed, res, pool)
    lengths = travel[iy // pool, ix // pool]
    return int(ties[np.lexsort((euclid, lengths))[0]])
