"""Does a map match a recording's scans? The share of scan end points near occupied cells at the best pose.

A replay runs the stack on a map the recording may not have been made in (another
scenario's, a map of another floor, a map at another origin). Before the stack runs,
:func:`check_map` projects the end points of one frame's scans (all scanners, through
their mounts) into the map at every candidate pose and scores each pose by the share
of end points within ``near_m`` of an occupied cell, less the share of beams that pass
through an occupied cell on their way (the scanner saw through a wall the map has). In a
matching map, walls and furniture explain most end points at the right pose (people and
clutter the rest) and no beam crosses a wall; a map that does not match explains fewer
at its best pose, and its walls stand where beams went through.

The search: every free cell on a lattice of at most ``max_positions`` positions, every
``yaw_step_deg``, with the end points rounded to cells and a tolerance widened by half
the lattice step; then the ``refine`` best poses are refined one cell and one degree at
a time. Lengths are in m, angles in rad unless named ``_deg``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from attendant.types import FloatArray, LaserScan, Pose2D
from attendant.world.grid import FREE, OccupancyGrid

MATCH_FRACTION = 0.8
"""Least share of end points near occupied cells at the best pose for the map to count as matching."""
MAX_THROUGH_FRACTION = 0.05
"""Largest share of beams through an occupied cell at the best pose for the map to count as matching."""


@dataclass(frozen=True)
class MapCheck:
    """The outcome of :func:`check_map`.

    Attributes:
        fraction: share of the frame's end points within ``near_m`` of an occupied cell at ``pose``.
        through: share of its beams that cross an occupied cell before their end point, at ``pose``.
        pose: the best pose found (map frame), None when there were no end points or no free cell.
        points: end points scored.
        near_m: the tolerance (m).
        ambiguous: another pose at least 1 m or 30 deg away scores within 0.02 of the best
            (a symmetric corridor: the pose is not a safe start for localisation).
        hint_fraction: the share at the pose the recording gives for the robot (None: none given).
    """

    fraction: float
    through: float
    pose: Pose2D | None
    points: int
    near_m: float
    ambiguous: bool = False
    hint_fraction: float | None = None

    @property
    def matches(self) -> bool:
        """Whether the map explains at least :data:`MATCH_FRACTION` of the end points, few beams through walls."""
        return self.fraction >= MATCH_FRACTION and self.through <= MAX_THROUGH_FRACTION

    def as_dict(self) -> dict[str, object]:
        """JSON-ready figures (pose as ``[x_m, y_m, yaw_rad]``)."""
        p = self.pose
        return {
            "matches": self.matches,
            "endpoint_fraction_near_occupied": round(self.fraction, 3),
            "beam_fraction_through_occupied": round(self.through, 3),
            "near_m": self.near_m,
            "best_pose": [round(p.x_m, 3), round(p.y_m, 3), round(p.yaw_rad, 3)] if p is not None else None,
            "pose_ambiguous": self.ambiguous,
            "endpoints": self.points,
            "fraction_at_recorded_pose": round(self.hint_fraction, 3) if self.hint_fraction is not None else None,
        }


def scan_endpoints(scans: Sequence[LaserScan], max_points: int = 240) -> tuple[FloatArray, FloatArray]:
    """End points ``(M, 2)`` of ``scans`` in the base frame (through each mount), at most ``max_points``,
    evenly; and the position ``(M, 2)`` of the scanner each came from."""
    ends, starts = [], []
    for s in scans:
        mount = s.mount if s.mount is not None else Pose2D(0.0, 0.0, 0.0)
        pts = mount.transform_points(s.points_xy())
        ends.append(pts)
        starts.append(np.broadcast_to(np.array([mount.x_m, mount.y_m]), pts.shape))
    pts = np.concatenate(ends, axis=0) if ends else np.zeros((0, 2))
    origins = np.concatenate(starts, axis=0) if starts else np.zeros((0, 2))
    if len(pts) > max_points:
        keep = np.linspace(0, len(pts) - 1, max_points).round().astype(np.int64)
        pts, origins = pts[keep], origins[keep]
    return pts, origins


class _Field:
    """Which cells lie within a tolerance of an occupied cell, padded so that every lookup lands inside."""

    def __init__(self, grid: OccupancyGrid, tolerance_m: float, pad_cells: int) -> None:
        occupied = grid.occupied
        if occupied.any():
            dist = ndimage.distance_transform_edt(~occupied) * grid.resolution_m
            near = np.asarray(dist <= tolerance_m)
        else:
            near = np.zeros(occupied.shape, dtype=bool)
        self.pad = pad_cells
        self.near = np.pad(near, pad_cells, constant_values=False)
        self.width = self.near.shape[1]
        self.grid = grid

    def scores(self, cells_xy: NDArray[np.int64], yaw_rad: float, pts: FloatArray) -> FloatArray:
        """Share of ``pts`` (base frame) near occupied cells for the robot at each cell ``(C, 2)`` with ``yaw_rad``."""
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        res = self.grid.resolution_m
        dx = np.rint((c * pts[:, 0] - s * pts[:, 1]) / res).astype(np.int64)
        dy = np.rint((s * pts[:, 0] + c * pts[:, 1]) / res).astype(np.int64)
        ok = (np.abs(dx) < self.pad) & (np.abs(dy) < self.pad)
        offsets = (dy[ok] * self.width + dx[ok]).astype(np.int64)
        base = (cells_xy[:, 1] + self.pad) * self.width + cells_xy[:, 0] + self.pad
        hits = self.near.reshape(-1)[base[:, None] + offsets[None, :]]
        return np.asarray(hits.sum(axis=1) / max(len(pts), 1), dtype=np.float64)


def check_map(
    grid: OccupancyGrid,
    scans: Sequence[LaserScan],
    near_m: float = 0.15,
    hint: Pose2D | None = None,
    max_positions: int = 6000,
    yaw_step_deg: float = 5.0,
    refine: int = 12,
) -> MapCheck:
    """Score how well ``grid`` explains the end points of ``scans`` (one frame) at the best pose found.

    Args:
        grid: the map; scans: one frame, each with its mount (base frame).
        near_m: an end point within this distance of an occupied cell counts as explained (m).
        hint: the robot's pose the recording gives (map frame), scored and refined as a candidate too.
        max_positions: most lattice positions of the coarse search.
        yaw_step_deg: heading step of the coarse search (deg).
        refine: how many of the best coarse poses are refined.
    """
    pts, origins = scan_endpoints(scans)
    free = np.argwhere(grid.data == FREE)[:, ::-1]  # [ix, iy]
    if len(pts) == 0 or len(free) == 0:
        return MapCheck(0.0, 0.0, None, len(pts), near_m)
    res = grid.resolution_m
    step = max(1, math.ceil(math.sqrt(len(free) / max_positions)))
    lattice = free[(free[:, 0] % step == 0) & (free[:, 1] % step == 0)]
    if len(lattice) == 0:
        lattice = free[:1]
    reach = float(np.abs(pts).max()) / res + 2 * step + 2
    pad = math.ceil(reach)
    coarse_field = _Field(grid, near_m + step * res * math.sqrt(0.5), pad)
    fine = _Field(grid, near_m, pad)
    yaws = np.radians(np.arange(0.0, 360.0, yaw_step_deg))
    coarse = np.stack([coarse_field.scores(lattice, float(y), pts) for y in yaws])  # (Y, C)
    order = np.argsort(coarse, axis=None)[::-1][: max(refine, 1)]
    starts = [(lattice[i % len(lattice)], float(yaws[i // len(lattice)])) for i in order]
    hint_fraction = None
    if hint is not None:
        cell = grid.world_to_cell(np.array([[hint.x_m, hint.y_m]]))[0]
        if 0 <= cell[0] < grid.width and 0 <= cell[1] < grid.height:
            hint_fraction = float(fine.scores(cell[None, :], hint.yaw_rad, pts)[0])
            starts.append((cell, hint.yaw_rad))
    judged = []
    for cell, yaw in starts:
        near, pose = _refine(fine, grid, cell, yaw, pts, step)
        through = _through(grid, pose, pts, origins, near_m)
        judged.append((near - through, near, through, pose))
    judged.sort(key=lambda r: -r[0])
    best, near, through, pose = judged[0]
    ambiguous = any(score >= best - 0.02 and _far(p, pose) for score, _, _, p in judged[1:] if score > 0)
    return MapCheck(near, through, pose, len(pts), near_m, ambiguous, hint_fraction)


def _through(grid: OccupancyGrid, pose: Pose2D, pts: FloatArray, origins: FloatArray, near_m: float) -> float:
    """Share of the beams (scanner to end point, robot at ``pose``) crossing an occupied cell short of ``near_m``
    of their end, sampled every half cell."""
    ends, starts = pose.transform_points(pts), pose.transform_points(origins)
    length = np.hypot(*(ends - starts).T)
    step = grid.resolution_m / 2.0
    n = int(np.ceil(length.max() / step)) + 1
    t = np.arange(n) * step  # distance along each beam (m)
    along = (ends - starts) / np.maximum(length, 1e-9)[:, None]
    samples = starts[:, None, :] + t[None, :, None] * along[:, None, :]  # (M, n, 2)
    short = t[None, :] < (length - near_m - grid.resolution_m)[:, None]
    cells = grid.world_to_cell(samples.reshape(-1, 2))
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < grid.width) & (cells[:, 1] >= 0) & (cells[:, 1] < grid.height)
    hit = np.zeros(len(cells), dtype=bool)
    hit[inside] = grid.occupied[cells[inside, 1], cells[inside, 0]]
    crossed = (hit.reshape(samples.shape[:2]) & short).any(axis=1)
    return float(crossed.mean())


def _refine(
    field: _Field, grid: OccupancyGrid, cell: NDArray[np.int64], yaw: float, pts: FloatArray, step: int
) -> tuple[float, Pose2D]:
    """The best pose within ``step`` cells and 5 deg of (``cell``, ``yaw``), on the cell lattice and a 1 deg grid."""
    span = np.arange(-step, step + 1)
    cells = np.stack(np.meshgrid(span, span), axis=-1).reshape(-1, 2) + cell
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < grid.width) & (cells[:, 1] >= 0) & (cells[:, 1] < grid.height)
    cells = cells[inside]
    best = (-1.0, Pose2D(0.0, 0.0, 0.0))
    for dyaw in np.radians(np.arange(-5.0, 6.0, 1.0)):
        scores = field.scores(cells, yaw + float(dyaw), pts)
        i = int(np.argmax(scores))
        if scores[i] > best[0]:
            xy = grid.cell_to_world(cells[i : i + 1])[0]
            best = (float(scores[i]), Pose2D(float(xy[0]), float(xy[1]), _wrap(yaw + float(dyaw))))
    return best


def _far(a: Pose2D, b: Pose2D) -> bool:
    return math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) >= 1.0 or abs(_wrap(a.yaw_rad - b.yaw_rad)) >= math.radians(30)


def _wrap(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi
