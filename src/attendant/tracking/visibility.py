"""Could the scanner have seen a person at a point? Field of view, range and occlusion.

A person the scanner could not see (outside its field of view or range, or behind
something nearer on every beam across the person's width) is no evidence against the
track's existence when it is not detected (see :mod:`attendant.tracking.existence`).
Invalid beams (``nan``, ``0``) occlude nothing; ``inf`` (no return) sees through.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, LaserScan, Pose2D

PERSON_HALF_WIDTH_M = 0.2
"""Half the width of a person's legs seen from the scanner (m)."""

_ACROSS = np.linspace(-1.0, 1.0, 11)
"""Beams sampled across the person's width, as fractions of the half width."""


def in_view(scan: LaserScan, sensor_pose: Pose2D | None, xy_m: FloatArray, margin_m: float) -> NDArray[np.bool_]:
    """Whether a person at each point ``(N, 2)`` (fixed frame) was visible in ``scan``, ``(N,)``.

    Args:
        scan: the scan; sensor_pose: the scanner's pose in the fixed frame (``None``: the
            points are in the scanner frame).
        xy_m: ``(N, 2)`` points.
        margin_m: a beam ending more than this short of the point is blocked.

    A point is visible when its bearing lies in the scan's field of view, its range in
    ``[range_min_m, range_max_m]``, and at least one of 11 beams spread across
    ``PERSON_HALF_WIDTH_M`` either side of it reaches within ``margin_m`` of it (or further).
    A scan with no beams sees nothing; one with a zero or non-finite angle increment is
    taken to see everything (no evidence either way is drawn from it).
    """
    n = xy_m.shape[0]
    inc = scan.angle_increment_rad
    if n == 0 or scan.num_beams == 0:
        return np.zeros(n, dtype=bool)
    if not (math.isfinite(inc) and inc != 0.0 and math.isfinite(scan.angle_min_rad)):
        return np.ones(n, dtype=bool)  # a malformed scan says nothing about what it saw
    local = sensor_pose.inverse().transform_points(xy_m) if sensor_pose is not None else xy_m
    rng = np.hypot(local[:, 0], local[:, 1])
    bearing = np.arctan2(local[:, 1], local[:, 0])
    centre = np.rint((bearing - scan.angle_min_rad) / inc).astype(np.int64)
    nb = scan.num_beams
    visible = (centre >= 0) & (centre < nb) & (rng >= scan.range_min_m) & (rng <= scan.range_max_m)
    half = np.arctan2(PERSON_HALF_WIDTH_M, np.maximum(rng, 1e-3)) / abs(inc)
    beams = centre[:, None] + np.rint(half[:, None] * _ACROSS[None, :]).astype(np.int64)
    ranges = np.where(np.isnan(scan.ranges_m) | (scan.ranges_m <= 0.0), math.inf, scan.ranges_m)
    on_scan = (beams >= 0) & (beams < nb)
    reaches = on_scan & (ranges[np.clip(beams, 0, nb - 1)] >= (rng - margin_m)[:, None])
    return np.asarray(visible & reaches.any(axis=1))
