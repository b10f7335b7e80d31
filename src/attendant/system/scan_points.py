"""Scan end points in the map frame for the safety checks, at a fixed angular spacing.

The stop check and the speed limits look at every ``stride``-th beam of each scan (a
fixed subset per scanner layout, so the spacing does not depend on how many beams are
valid); invalid beams (``nan``, ``inf``, out of range) are dropped. A scan without a
mount is skipped (its points cannot be placed), the others still count.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.navigation.localization import beam_directions, even_subset
from attendant.types import FloatArray, LaserScan, Pose2D


@functools.lru_cache(maxsize=32)
def _layout(
    num_beams: int, angle_min_rad: float, angle_increment_rad: float, keep: int
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """The kept beam indices ``(K,)`` of a scanner layout and their cosines and sines ``(K,)``."""
    idx = even_subset(num_beams, min(keep, num_beams))
    cos_a, sin_a = beam_directions(num_beams, angle_min_rad, angle_increment_rad)
    return idx, cos_a[idx], sin_a[idx]


_Rig = tuple[tuple[NDArray[np.int64], ...], FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.int64]]


@functools.lru_cache(maxsize=32)
def _rig(geometry: tuple[tuple[int, float, float, float, float], ...], keep: int) -> _Rig:
    """The kept beams of several scanners end to end.

    ``geometry``: per scanner ``(num_beams, angle_min_rad, angle_increment_rad, range_min_m,
    range_max_m)``. Returns each scanner's kept beam indices, and over all kept beams ``(K,)``
    their cosines, sines, range limits and scanner index.
    """
    layouts = [_layout(n, a0, inc, keep) for n, a0, inc, _, _ in geometry]
    which = np.repeat(np.arange(len(layouts)), [lay[0].size for lay in layouts])
    lo = np.array([g[3] for g in geometry])[which]
    hi = np.array([g[4] for g in geometry])[which]
    cos_a = np.concatenate([lay[1] for lay in layouts])
    sin_a = np.concatenate([lay[2] for lay in layouts])
    return tuple(lay[0] for lay in layouts), cos_a, sin_a, lo, hi, which


def scan_points_map(
    scans: Sequence[LaserScan], pose: Pose2D, beams_per_scan: int, max_range_m: float = math.inf
) -> FloatArray:
    """End points ``(M, 2)`` (map frame) of ``beams_per_scan`` evenly spread beams of each scan.

    ``pose`` is the robot's pose in the map; each scan's ``mount`` places it on the robot.
    Beams longer than ``max_range_m`` are left out with the invalid ones.
    All scans are handled in one set of array operations (this runs every 40 Hz frame).
    """
    used = [(s, s.mount) for s in scans if s.mount is not None and s.num_beams > 0]
    if not used:
        return np.zeros((0, 2))
    geometry = tuple(
        (s.num_beams, s.angle_min_rad, s.angle_increment_rad, s.range_min_m, min(s.range_max_m, max_range_m))
        for s, _ in used
    )
    idx, cos_a, sin_a, rmin, rmax, which = _rig(geometry, beams_per_scan)
    r = np.concatenate([s.ranges_m[i] for (s, _), i in zip(used, idx, strict=True)])
    # each scanner's pose in the map (the robot's pose composed with its mount), one row per beam
    sensors = [pose.compose(mount) for _, mount in used]
    sx = np.array([p.x_m for p in sensors])[which]
    sy = np.array([p.y_m for p in sensors])[which]
    c = np.array([math.cos(p.yaw_rad) for p in sensors])[which]
    s = np.array([math.sin(p.yaw_rad) for p in sensors])[which]
    ok = np.isfinite(r) & (r >= rmin) & (r <= rmax)
    r = np.where(ok, r, 0.0)  # no inf or nan arithmetic on the beams that are dropped anyway
    out = np.empty((r.size, 2))
    out[:, 0] = sx + r * (c * cos_a - s * sin_a)
    out[:, 1] = sy + r * (s * cos_a + c * sin_a)
    return out[ok]


@numba.njit(cache=True)
def far_from(
    points_xy_m: FloatArray, centres_xy_m: FloatArray, radius_m: float
) -> NDArray[np.bool_]:  # pragma: no cover
    """Whether each point ``(M, 2)`` is farther than ``radius_m`` from every centre ``(P, 2)``: ``(M,)``."""
    r2 = radius_m * radius_m
    out = np.ones(points_xy_m.shape[0], dtype=np.bool_)
    for i in range(points_xy_m.shape[0]):
        for j in range(centres_xy_m.shape[0]):
            dx, dy = points_xy_m[i, 0] - centres_xy_m[j, 0], points_xy_m[i, 1] - centres_xy_m[j, 1]
            if dx * dx + dy * dy <= r2:
                out[i] = False
                break
    return out
