"""Scan end points in the map frame for the safety checks, at a fixed angular spacing.

The stop check and the speed limits look at a fixed, evenly spread subset of each scan's
beams (per scanner layout, so the spacing does not depend on how many beams are valid);
invalid beams (``nan``, ``inf``, out of range) are dropped. A scan without a mount is
skipped (its points cannot be placed), the others still count. :class:`ScanPoints` holds
one frame's points and, memoised, the subsets of them away from given people.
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


def scan_points_map(
    scans: Sequence[LaserScan], pose: Pose2D, beams_per_scan: int, max_range_m: float = math.inf
) -> FloatArray:
    """End points ``(M, 2)`` (map frame) of ``beams_per_scan`` evenly spread beams of each scan.

    ``pose`` is the robot's pose in the map; each scan's ``mount`` places it on the robot.
    Beams longer than ``max_range_m`` are left out with the invalid ones.
    """
    used = [(s, s.mount) for s in scans if s.mount is not None and s.num_beams > 0]
    layouts = [_layout(s.num_beams, s.angle_min_rad, s.angle_increment_rad, beams_per_scan) for s, _ in used]
    out = np.empty((sum(lay[0].size for lay in layouts), 2))
    n = 0
    for (scan, mount), (idx, cos_a, sin_a) in zip(used, layouts, strict=True):
        # the scanner's pose in the map: the robot's pose composed with the mount
        sensor = pose.compose(mount)
        n = _end_points(
            np.ascontiguousarray(scan.ranges_m, dtype=np.float64),
            idx,
            cos_a,
            sin_a,
            scan.range_min_m,
            min(scan.range_max_m, max_range_m),
            sensor.x_m,
            sensor.y_m,
            math.cos(sensor.yaw_rad),
            math.sin(sensor.yaw_rad),
            out,
            n,
        )
    return out[:n]


class ScanPoints:
    """One frame's scan end points (map frame) and, memoised, the ones away from given people.

    Args:
        xy_m: the end points ``(M, 2)`` (map frame, m), e.g. from :func:`scan_points_map`.
        person_radius_m: points within this distance of a person are that person's (m).
    """

    def __init__(self, xy_m: FloatArray, person_radius_m: float) -> None:
        self.xy_m = xy_m
        self.person_radius_m = person_radius_m
        self._away: dict[bytes, FloatArray] = {}

    def away_from(self, people_xy_m: FloatArray) -> FloatArray:
        """The points ``(K, 2)`` farther than ``person_radius_m`` from every position ``(P, 2)`` (map frame, m).

        Memoised on the positions: the controller's stop check and the safety layer often
        ask for the same people within a frame.
        """
        pts = self.xy_m
        if not (people_xy_m.shape[0] and pts.size):
            return pts
        key = people_xy_m.tobytes()
        kept = self._away.get(key)
        if kept is None:
            kept = pts[far_from(pts, np.ascontiguousarray(people_xy_m), self.person_radius_m)]
            self._away[key] = kept
        return kept


@numba.njit(cache=True)
def _end_points(
    ranges: FloatArray,
    idx: NDArray[np.int64],
    cos_a: FloatArray,
    sin_a: FloatArray,
    range_min: float,
    range_max: float,
    x: float,
    y: float,
    c: float,
    s: float,
    out: FloatArray,
    n: int,
) -> int:
    """Write the valid beams ``idx`` of one scan into ``out`` from row ``n`` on; return the next free row."""
    for k in range(idx.shape[0]):
        r = ranges[idx[k]]
        if range_min <= r <= range_max and math.isfinite(r):  # false for nan, inf and -inf
            out[n, 0] = x + r * (c * cos_a[k] - s * sin_a[k])
            out[n, 1] = y + r * (s * cos_a[k] + c * sin_a[k])
            n += 1
    return n


@numba.njit(cache=True)
def far_from(points_xy_m: FloatArray, centres_xy_m: FloatArray, radius_m: float) -> NDArray[np.bool_]:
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
