"""Beam geometry of laser scans: beam directions, even beam subsets and end points in the base frame.

Angles in radians, ranges and positions in metres.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from attendant.navigation.errors import UnknownMountError
from attendant.types import FloatArray, LaserScan, Pose2D


@functools.lru_cache(maxsize=32)
def beam_directions(num_beams: int, angle_min_rad: float, angle_increment_rad: float) -> tuple[FloatArray, FloatArray]:
    """Cosines and sines ``(N,)`` of a scanner's beam angles ``angle_min_rad + k * angle_increment_rad``.

    Cached, as a scanner's layout never changes: the arrays are shared and must not be written to.
    """
    a = angle_min_rad + angle_increment_rad * np.arange(num_beams, dtype=np.float64)
    return np.cos(a), np.sin(a)


def even_subset(count: int, keep: int) -> NDArray[np.int64]:
    """``keep`` indices spread evenly over ``range(count)`` (first and last included), ``(keep,)``."""
    if keep <= 1:
        return np.zeros(min(keep, count), dtype=np.int64)
    i = np.arange(keep, dtype=np.int64)
    return (2 * i * (count - 1) + (keep - 1)) // (2 * (keep - 1))


def scan_endpoints_base(
    scans: Sequence[LaserScan], max_beams_per_scan: int, mounts: Mapping[str, Pose2D]
) -> FloatArray:
    """End points ``(B, 2)`` of the valid beams of ``scans`` in the base frame, subsampled per scan.

    Of each scan's valid beams at most ``max_beams_per_scan``, spread evenly, are kept.
    Raises :class:`UnknownMountError` for a scan whose mount is neither on the scan
    nor in ``mounts``.
    """
    chunks = []
    for scan in scans:
        mount = scan.mount if scan.mount is not None else mounts.get(scan.frame_id)
        if mount is None:
            raise UnknownMountError(scan.frame_id)
        valid = np.flatnonzero(scan.valid_mask())
        if valid.size == 0:
            continue
        if valid.size > max_beams_per_scan:
            valid = valid[even_subset(valid.size, max_beams_per_scan)]
        cos_a, sin_a = beam_directions(scan.num_beams, scan.angle_min_rad, scan.angle_increment_rad)
        r = scan.ranges_m[valid]
        x, y = r * cos_a[valid], r * sin_a[valid]
        c, s = math.cos(mount.yaw_rad), math.sin(mount.yaw_rad)
        out = np.empty((valid.size, 2))
        out[:, 0] = mount.x_m + c * x - s * y
        out[:, 1] = mount.y_m + s * x + c * y
        chunks.append(out)
    if not chunks:
        return np.zeros((0, 2))
    return np.vstack(chunks) if len(chunks) > 1 else chunks[0]
