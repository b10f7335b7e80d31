"""Distances between a point (the robot's centre) and the scene, for collision ground truth.

The simulator asks these every 25 ms step for a few dozen segments; the loops are compiled
by numba (one call each instead of a dozen small numpy operations).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from attendant.types import FloatArray


def point_segments_distance(x_m: float, y_m: float, segments_xy_m: FloatArray) -> FloatArray:
    """Distance (m) from the point ``(x_m, y_m)`` to each segment ``(..., 4)``: shape ``(...)``."""
    segs = np.ascontiguousarray(segments_xy_m, dtype=np.float64)
    return _segments_distance(float(x_m), float(y_m), segs.reshape(-1, 4)).reshape(segs.shape[:-1])


def point_polygons_distance(x_m: float, y_m: float, edges_xy_m: FloatArray, inner_bound_m: FloatArray) -> FloatArray:
    """Distance (m) from a point to each of ``P`` convex polygons, 0 inside: ``(P,)``.

    ``edges_xy_m`` ``(P, V, 4)``: each polygon's edges in clockwise order (outside on the
    left). ``inner_bound_m`` ``(P,)``: an upper bound of the distance from any interior point
    to the polygon's boundary (half its smallest width will do); the inside test runs only
    for polygons whose boundary is closer than that.
    """
    edges = np.ascontiguousarray(edges_xy_m, dtype=np.float64)
    if edges.shape[0] == 0:
        return np.zeros(0)
    return _polygons_distance(float(x_m), float(y_m), edges, np.ascontiguousarray(inner_bound_m, dtype=np.float64))


def point_circles_distance(x_m: float, y_m: float, centres_xy_m: FloatArray, radii_m: FloatArray) -> FloatArray:
    """Distance (m) from a point to each circle ``(C, 2)``/``(C,)``, 0 inside: ``(C,)``."""
    d = np.hypot(centres_xy_m[:, 0] - x_m, centres_xy_m[:, 1] - y_m) - radii_m
    return np.asarray(np.maximum(d, 0.0), dtype=np.float64)


@numba.njit(cache=True)
def _segment_distance(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> float:
    ex, ey = bx - ax, by - ay
    px, py = x - ax, y - ay
    t = min(max((px * ex + py * ey) / max(ex * ex + ey * ey, 1e-18), 0.0), 1.0)
    return math.hypot(px - t * ex, py - t * ey)


@numba.njit(cache=True)
def _segments_distance(x: float, y: float, segs: FloatArray) -> FloatArray:
    out = np.empty(segs.shape[0])
    for i in range(segs.shape[0]):
        out[i] = _segment_distance(x, y, segs[i, 0], segs[i, 1], segs[i, 2], segs[i, 3])
    return out


@numba.njit(cache=True)
def _polygons_distance(x: float, y: float, edges: FloatArray, inner: FloatArray) -> FloatArray:
    out = np.empty(edges.shape[0])
    for p in range(edges.shape[0]):
        d = math.inf
        for v in range(edges.shape[1]):
            e = edges[p, v]
            d = min(d, _segment_distance(x, y, e[0], e[1], e[2], e[3]))
        if d <= inner[p]:  # near enough to be inside: inside when right of (or on) every edge
            inside = True
            for v in range(edges.shape[1]):
                e = edges[p, v]
                if (e[2] - e[0]) * (y - e[1]) - (e[3] - e[1]) * (x - e[0]) > 0.0:
                    inside = False
                    break
            if inside:
                d = 0.0
        out[p] = d
    return out
