"""2D ray casting for a rig of laser scanners (a numba-compiled kernel).

Obstacles are oriented line segments (the occupied-cell boundaries of the map, the
edges of convex polygons such as torsos and seat boards) and circles (legs, chair
legs). Instead of testing every beam against every obstacle, each obstacle is
projected to the interval of beam indices it subtends as seen from each scanner, and
only those (beam, obstacle) pairs are intersected; a segment facing away from a
scanner is culled. The work is thus about the number of beams times the depth
complexity of the scene, not beams times obstacles. The loop over obstacles and their
beams is compiled by numba (cached on disk after the first compilation): four 1081-beam
scanners take about 0.07 ms with the obstacles assembled, against 0.5 ms in vectorised
numpy, whose small per-call cost dominated at this size.

Conventions: a segment ``[x0, y0, x1, y1]`` is seen only from its left side (the side
where ``cross(p1 - p0, o - p0) > 0``); for map boundaries the left side is free
space, for polygons the outside. A scanner ``m`` has its origin ``origins_xy[m]``, heading
``yaws_rad[m]`` and beams at ``angle_min_rad[m] + i * angle_increment_rad[m]`` for
``i < num_beams[m]`` in its own frame (a :class:`BeamTable`). Ranges are exact up to floating point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray

TWO_PI = 2.0 * math.pi
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def grid_boundary_segments(mask: BoolArray, resolution_m: float, origin_xy_m: tuple[float, float]) -> FloatArray:
    """Boundary segments ``(S, 4)`` of the ``True`` cells of ``mask`` ``(H, W)`` (indexed ``[iy, ix]``).

    Each maximal straight run of cell edges between a ``True`` cell and a ``False`` cell
    (or the outside of the grid) becomes one segment, oriented so that its left side is
    the ``False`` side. The segments are the exact outline of the cells.
    """
    m = np.pad(np.asarray(mask, dtype=bool), 1, constant_values=False)
    x0, y0 = origin_xy_m
    res = float(resolution_m)
    out: list[FloatArray] = []
    # Horizontal edges between rows r-1 and r of the padded grid, at y = (r - 1) * res.
    below, above = m[:-1, :], m[1:, :]
    for sign, edge in ((1.0, below & ~above), (-1.0, above & ~below)):
        out.append(_runs(edge, res, x0, y0, sign, horizontal=True))
    left, right = m[:, :-1], m[:, 1:]
    for sign, edge in ((1.0, right & ~left), (-1.0, left & ~right)):
        out.append(_runs(edge.T, res, x0, y0, sign, horizontal=False))
    return np.concatenate(out, axis=0)


def _runs(edge: BoolArray, res: float, x0: float, y0: float, sign: float, horizontal: bool) -> FloatArray:
    """Merge ``True`` runs along axis 1 of ``edge`` ``(L, K + 2)`` into segments ``(R, 4)``.

    Row ``l`` of ``edge`` is the grid line at coordinate ``l * res`` from the origin; column
    ``k`` is cell ``k - 1`` (the grid was padded by one cell). ``sign`` +1 orients runs so the free side is on the left.
    """
    e = np.pad(edge, ((0, 0), (1, 1)), constant_values=False).astype(np.int8)
    d = np.diff(e, axis=1)
    rows, starts = np.nonzero(d == 1)
    rows_end, ends = np.nonzero(d == -1)
    order_s = np.lexsort((starts, rows))
    order_e = np.lexsort((ends, rows_end))
    rows, starts, ends = rows[order_s], starts[order_s], ends[order_e]
    line = rows * res
    a = (starts - 1) * res
    b = (ends - 1) * res
    if horizontal:
        # sign +1: occupied below, free above (+y): run along +x to keep the free side on the left.
        p0x, p1x = (a, b) if sign > 0 else (b, a)
        seg = np.stack([x0 + p0x, y0 + line, x0 + p1x, y0 + line], axis=1)
    else:
        # sign +1: occupied on the right (+x), free on the left (-x): run along +y.
        p0y, p1y = (a, b) if sign > 0 else (b, a)
        seg = np.stack([x0 + line, y0 + p0y, x0 + line, y0 + p1y], axis=1)
    return np.asarray(seg, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class BeamTable:
    """The beams of a rig of ``M`` scanners, flattened scanner after scanner (``B`` beams in all).

    Attributes:
        angle_min_rad: ``(M,)`` angle of each scanner's first beam in its own frame.
        angle_increment_rad: ``(M,)`` angle between neighbouring beams.
        num_beams: ``(M,)`` beams per scanner.
        offsets: ``(M,)`` index of each scanner's first beam in the flat arrays.
        cos_local, sin_local: ``(B,)`` beam directions in their scanner's frame.
    """

    angle_min_rad: FloatArray
    angle_increment_rad: FloatArray
    num_beams: IntArray
    offsets: IntArray
    cos_local: FloatArray
    sin_local: FloatArray

    @property
    def total(self) -> int:
        """Number of beams ``B`` over all scanners."""
        return int(self.num_beams.sum())


def make_beam_table(angle_min_rad: FloatArray, angle_increment_rad: FloatArray, num_beams: IntArray) -> BeamTable:
    """The :class:`BeamTable` of scanners with the given ``(M,)`` beam layouts."""
    amin = np.asarray(angle_min_rad, dtype=np.float64)
    inc = np.asarray(angle_increment_rad, dtype=np.float64)
    n = np.asarray(num_beams, dtype=np.int64)
    offsets = np.cumsum(n) - n
    angles = np.concatenate([a + i * np.arange(k) for a, i, k in zip(amin, inc, n, strict=True)])
    return BeamTable(amin, inc, n, offsets, np.cos(angles), np.sin(angles))


@numba.njit(cache=True, error_model="numpy")
def _cast_kernel(
    segments: FloatArray,
    segment_visible: BoolArray,
    centres: FloatArray,
    radii: FloatArray,
    circle_visible: BoolArray,
    origins: FloatArray,
    yaws: FloatArray,
    angle_min: FloatArray,
    increments: FloatArray,
    num_beams: IntArray,
    offsets: IntArray,
    cos_local: FloatArray,
    sin_local: FloatArray,
    out: FloatArray,
) -> None:
    """The nearest hit of every beam, written into ``out`` ``(B,)`` (see :func:`cast_rays`)."""
    for m in range(origins.shape[0]):
        ox, oy, yaw = origins[m, 0], origins[m, 1], yaws[m]
        base, inc, n, off = angle_min[m] + yaw, increments[m], num_beams[m], offsets[m]
        c, s = math.cos(yaw), math.sin(yaw)
        for k in range(segments.shape[0] + centres.shape[0]):
            if k < segments.shape[0]:
                if not segment_visible[m, k]:
                    continue
                ax, ay = segments[k, 0] - ox, segments[k, 1] - oy
                bx, by = segments[k, 2] - ox, segments[k, 3] - oy
                cross = ax * by - ay * bx
                if cross <= 0.0:  # seen from behind: culled
                    continue
                u0 = (math.atan2(ay, ax) - base) % TWO_PI
                u1 = (math.atan2(by, bx) - base) % TWO_PI
                ex, ey = bx - ax, by - ay
                p1, p2, p3 = c * ey - s * ex, -(c * ex + s * ey), cross
                is_circle = False
            else:
                j = k - segments.shape[0]
                if not circle_visible[m, j]:
                    continue
                cx, cy = centres[j, 0] - ox, centres[j, 1] - oy
                d2, r2 = cx * cx + cy * cy, radii[j] * radii[j]
                if d2 <= r2:  # the scanner inside the circle does not see it
                    continue
                half = math.asin(math.sqrt(r2 / d2))
                phi = math.atan2(cy, cx) - base
                u0, u1 = (phi - half) % TWO_PI, (phi + half) % TWO_PI
                p1, p2, p3 = c * cx + s * cy, c * cy - s * cx, r2 - d2
                is_circle = True
            # the beams inside [u0, u1], counter-clockwise (through 2 pi when u1 < u0)
            for part in range(2 if u1 < u0 else 1):
                lo = u0 if part == 0 else 0.0
                hi = (TWO_PI if u1 < u0 else u1) if part == 0 else u1
                i1 = min(math.floor(hi / inc), n - 1)
                for i in range(math.ceil(lo / inc), i1 + 1):
                    q = cos_local[off + i] * p1 + sin_local[off + i] * p2
                    t = q - math.sqrt(max(p3 + q * q, 0.0)) if is_circle else p3 / q
                    if t < out[off + i]:
                        out[off + i] = t


def cast_rays(
    segments_xy_m: FloatArray,
    segment_visible: BoolArray,
    centres_xy_m: FloatArray,
    radii_m: FloatArray,
    circle_visible: BoolArray,
    origins_xy_m: FloatArray,
    yaws_rad: FloatArray,
    beams: BeamTable,
) -> FloatArray:
    """Range to the nearest segment or circle for every beam of every scanner.

    Args:
        segments_xy_m: ``(S, 4)`` oriented segments ``[x0, y0, x1, y1]`` in the world frame,
            seen only from their left side.
        segment_visible: ``(M, S)`` whether scanner ``m`` can see segment ``s`` at all (height).
        centres_xy_m: ``(C, 2)`` circle centres in the world frame; radii_m: ``(C,)``.
        circle_visible: ``(M, C)`` whether scanner ``m`` can see circle ``c``.
        origins_xy_m: ``(M, 2)`` scanner positions; yaws_rad: ``(M,)`` scanner headings.
        beams: the rig's beams.

    Returns:
        ``(B,)`` ranges (m), scanner after scanner; ``inf`` where nothing is hit. A scanner
        inside a circle does not see that circle.
    """
    out = np.full(beams.total, np.inf)
    f64, b8 = np.float64, np.bool_
    _cast_kernel(
        np.ascontiguousarray(segments_xy_m, dtype=f64).reshape(-1, 4),
        np.ascontiguousarray(segment_visible, dtype=b8),
        np.ascontiguousarray(centres_xy_m, dtype=f64).reshape(-1, 2),
        np.ascontiguousarray(radii_m, dtype=f64),
        np.ascontiguousarray(circle_visible, dtype=b8),
        np.ascontiguousarray(origins_xy_m, dtype=f64).reshape(-1, 2),
        np.ascontiguousarray(yaws_rad, dtype=f64),
        beams.angle_min_rad,
        beams.angle_increment_rad,
        beams.num_beams,
        beams.offsets,
        beams.cos_local,
        beams.sin_local,
        out,
    )
    return out


def apply_sensor_model(
    ranges_m: FloatArray,
    range_min_m: float | FloatArray,
    range_max_m: float | FloatArray,
    noise_sigma_m: float | FloatArray,
    dropout_probability: float | FloatArray,
    normal: FloatArray,
    uniform: FloatArray,
) -> FloatArray:
    """Turn exact ranges ``(N,)`` into readings ``(N,)``.

    The parameters are scalars or per-beam arrays ``(N,)``.
    ``normal`` ``(N,)`` are standard normal draws (scaled by ``noise_sigma_m``), ``uniform``
    ``(N,)`` uniform draws in ``[0, 1)`` (a beam drops out when below
    ``dropout_probability``). Beyond ``range_max_m`` or dropped: ``+inf``; closer than
    ``range_min_m``: ``-inf``.
    """
    r = ranges_m + noise_sigma_m * normal
    r = np.where(ranges_m > range_max_m, np.inf, r)
    r = np.where(ranges_m < range_min_m, -np.inf, r)
    return np.where(uniform < dropout_probability, np.inf, r)
