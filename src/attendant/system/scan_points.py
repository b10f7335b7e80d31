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


def scan_points_map(scans: Sequence[LaserScan], pose: Pose2D, beams_per_scan: int) -> FloatArray:
    """End points ``(M, 2)`` (map frame) of ``beams_per_scan`` evenly spread beams of each scan.

    ``pose`` is the robot's pose in the map; each scan's ``mount`` places it on the robot.
    """
    chunks = []
    for scan in scans:
        if scan.mount is None or scan.num_beams == 0:
            continue
        idx, cos_a, sin_a = _layout(scan.num_beams, scan.angle_min_rad, scan.angle_increment_rad, beams_per_scan)
        r = scan.ranges_m[idx]
        ok = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m)
        r, cos_a, sin_a = r[ok], cos_a[ok], sin_a[ok]
        # the scanner's pose in the map: the robot's pose composed with the mount; the beam
        # directions are rotated by it directly (no (N, 2) local array on this 40 Hz path)
        sensor = pose.compose(scan.mount)
        c, s = math.cos(sensor.yaw_rad), math.sin(sensor.yaw_rad)
        out = np.empty((r.size, 2))
        out[:, 0] = sensor.x_m + r * (c * cos_a - s * sin_a)
        out[:, 1] = sensor.y_m + r * (s * cos_a + c * sin_a)
        chunks.append(out)
    if not chunks:
        return np.zeros((0, 2))
    return np.vstack(chunks) if len(chunks) > 1 else chunks[0]
