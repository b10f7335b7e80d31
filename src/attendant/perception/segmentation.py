"""Segmentation of a 2D laser scan into clusters of consecutive beams.

Consecutive valid beams stay in one cluster while the gap between their points is
below an adaptive breakpoint distance (Borges and Aldon 2004),

    d_max = max(jump_distance_m, r_prev * sin(dphi) / sin(lambda - dphi) + 3 * sigma_r),

where ``dphi`` is the angle between the two beams (several increments when invalid
beams lie between them) and ``lambda`` the smallest incidence angle at which a
surface still counts as continuous. Invalid readings (``nan``, ``inf``, ``-inf``,
``0`` and anything outside ``[range_min_m, range_max_m]``) never join a cluster; a
run of more than ``max_gap_beams`` of them breaks it. A scan that covers the full
circle is closed: its last and first beams are neighbours.

Each cluster also records how far it stands in front of its neighbours in the range
profile (Schulz et al. 2003: people cause local minima of the range profile): the
range of the valid beam just before it minus its first range, and likewise after its
last beam; an invalid or missing neighbour counts as ``range_max_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, LaserScan

IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class SegmentationConfig:
    """Parameters of :func:`segment_scan`.

    ``jump_distance_m``: smallest breakpoint distance (leg_tracker uses 0.13 m).
    ``lambda_rad``: Borges-Aldon incidence angle of the adaptive breakpoint.
    ``range_sigma_m``: range noise, 3 sigma are added to the breakpoint.
    ``max_gap_beams``: a run of more invalid beams than this always breaks a cluster.
    ``split_prominence_m``: a cluster is also cut at an interior local maximum of its
    range profile that stands this much above the lowest range on each side (two legs
    side by side: two local minima of the range profile, Schulz et al.); 0 (the
    default, chosen by measurement on the leg_tracker recordings) disables it.
    ``split_min_points``: both parts of such a cut keep at least this many points.
    ``split_max_width_m``: only clusters at most this wide (first to last point) are cut.
    """

    jump_distance_m: float = 0.13
    lambda_rad: float = math.radians(80.0)
    range_sigma_m: float = 0.01
    max_gap_beams: int = 6
    split_prominence_m: float = 0.0
    split_min_points: int = 3
    split_max_width_m: float = 0.6

    def __post_init__(self) -> None:
        if not self.jump_distance_m > 0.0:
            raise ValueError("jump_distance_m must be > 0")
        if not 0.0 < self.lambda_rad < math.pi / 2:
            raise ValueError("lambda_rad must be in (0, pi/2)")
        if self.range_sigma_m < 0.0:
            raise ValueError("range_sigma_m must be >= 0")
        if self.max_gap_beams < 0:
            raise ValueError("max_gap_beams must be >= 0")
        if self.split_prominence_m < 0.0:
            raise ValueError("split_prominence_m must be >= 0")
        if self.split_min_points < 1:
            raise ValueError("split_min_points must be >= 1")
        if not self.split_max_width_m > 0.0:
            raise ValueError("split_max_width_m must be > 0")


@dataclass(frozen=True, eq=False)
class Segmentation:
    """Clusters of one scan.

    ``points_xy_m`` ``(M, 2)``: the valid points in the scanner frame, in cluster order
    (each cluster's points are contiguous and in beam order); ``ranges_m`` ``(M,)``;
    ``beams`` ``(M,)`` their beam indices. Cluster ``k`` is points
    ``starts[k] : starts[k] + counts[k]``. ``range_before_m`` / ``range_after_m`` ``(K,)``
    are the ranges of the neighbouring beams in the range profile (``range_max_m`` when
    invalid or absent). ``beam_step_rad`` is the scanner's angle between neighbouring
    beams (positive), which range-normalised features use.
    """

    points_xy_m: FloatArray
    ranges_m: FloatArray
    beams: IntArray
    starts: IntArray
    counts: IntArray
    range_before_m: FloatArray
    range_after_m: FloatArray
    beam_step_rad: float

    @property
    def num_clusters(self) -> int:
        """Number of clusters ``K``."""
        return int(self.starts.shape[0])


def _empty() -> Segmentation:
    z = np.zeros(0, dtype=np.float64)
    zi = np.zeros(0, dtype=np.int64)
    return Segmentation(np.zeros((0, 2)), z, zi, zi, zi, z, z, 0.0)


@lru_cache(maxsize=16)
def _beam_table(angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> NDArray[np.complex128]:
    """Beam directions ``cos + i sin`` ``(N,)`` of one scanner geometry (cached, read-only)."""
    a = angle_min_rad + angle_increment_rad * np.arange(num_beams, dtype=np.float64)
    e: NDArray[np.complex128] = np.exp(1j * a)
    e.flags.writeable = False
    return e


@lru_cache(maxsize=16)
def _breakpoint_ratio(step_rad: float, lambda_rad: float, max_gap_beams: int) -> FloatArray:
    """``sin(g dphi) / sin(lambda - g dphi)`` for beam gaps ``g = 0 .. max_gap + 1``, ``nan`` beyond lambda."""
    g = np.arange(max_gap_beams + 3, dtype=np.float64)
    dphi = g * step_rad
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(dphi < lambda_rad, np.sin(dphi) / np.sin(lambda_rad - dphi), np.nan)
    ratio[-1] = np.nan  # gaps longer than max_gap_beams + 1 never link
    ratio.flags.writeable = False
    return ratio


def segment_scan(scan: LaserScan, config: SegmentationConfig) -> Segmentation:
    """Split ``scan`` into clusters (see the module docstring); never raises on bad ranges.

    A scan whose ranges are not a 1-D array, or whose angle increment is not a finite
    non-zero number, has no clusters.
    """
    ranges = np.asarray(scan.ranges_m)
    inc = float(scan.angle_increment_rad)
    if ranges.ndim != 1 or ranges.shape[0] == 0 or not math.isfinite(inc) or inc == 0.0:
        return _empty()
    if not (math.isfinite(scan.angle_min_rad) and math.isfinite(scan.range_max_m)):
        return _empty()
    if ranges.dtype != np.float64:
        ranges = ranges.astype(np.float64)
    r_lo = max(float(scan.range_min_m) if math.isfinite(scan.range_min_m) else 0.0, 1e-9)
    r_max = float(scan.range_max_m)
    beams = ((ranges >= r_lo) & (ranges <= r_max)).nonzero()[0]  # nan compares False, silently
    m = beams.shape[0]
    if m == 0:
        return _empty()
    n_beams = ranges.shape[0]
    step = abs(inc)
    directions = _beam_table(float(scan.angle_min_rad), inc, n_beams)
    ratio = _breakpoint_ratio(step, config.lambda_rad, config.max_gap_beams)
    g_cap = ratio.shape[0] - 1
    closed = step * n_beams >= 2.0 * math.pi - 1.5 * step and m > 1
    r = ranges[beams]
    z = r * directions[beams]  # points as x + iy
    sigma3 = 3.0 * config.range_sigma_m
    if closed:
        # Rotate the ring so that it starts just after a break (or after its widest link).
        gap_all = np.empty(m, dtype=np.int64)
        gap_all[:-1] = beams[1:] - beams[:-1]
        gap_all[-1] = beams[0] + n_beams - beams[-1]
        d_all = np.roll(z, -1) - z
        d2_all = (d_all * d_all.conj()).real
        thr_all = np.maximum(r * ratio[np.minimum(gap_all, g_cap)] + sigma3, config.jump_distance_m)
        broken = ~(d2_all <= thr_all * thr_all)
        first = (int(np.argmax(broken)) if broken.any() else int(np.argmax(d2_all))) + 1
        first %= m
        wrap_near = bool(gap_all[first - 1] <= config.max_gap_beams + 1)
        beams = np.roll(beams, -first)
        r = np.roll(r, -first)
        z = np.roll(z, -first)
        gap = np.roll(gap_all, -first)[:-1]
    else:
        wrap_near = False
        gap = beams[1:] - beams[:-1]
    d = z[1:] - z[:-1]
    thr = np.maximum(r[:-1] * ratio[np.minimum(gap, g_cap)] + sigma3, config.jump_distance_m)
    link = (d * d.conj()).real <= thr * thr
    pts = z.view(np.float64).reshape(m, 2)
    if config.split_prominence_m > 0.0 and m >= 2 * config.split_min_points:
        link &= ~_range_profile_cuts(r, pts[:, 0], pts[:, 1], link, config)
    cut = (~link).nonzero()[0]
    starts = np.empty(cut.shape[0] + 1, dtype=np.int64)
    starts[0] = 0
    starts[1:] = cut + 1
    ends = np.empty_like(starts)
    ends[:-1] = cut
    ends[-1] = m - 1
    counts = ends - starts + 1
    # Neighbouring points in the range profile: the previous / next valid beam, unless
    # too many invalid beams lie between (then the background counts as range_max_m).
    near = gap[cut] <= config.max_gap_beams + 1  # between cluster k and k + 1
    rb = np.full(starts.shape[0], r_max)
    ra = np.full(starts.shape[0], r_max)
    rb[1:] = np.where(near, r[cut], r_max)
    ra[:-1] = np.where(near, r[cut + 1], r_max)
    if wrap_near:
        rb[0] = r[-1]
        ra[-1] = r[0]
    return Segmentation(pts, r, beams, starts, counts, rb, ra, step)


def _range_profile_cuts(
    r: FloatArray, x: FloatArray, y: FloatArray, link: NDArray[np.bool_], config: SegmentationConfig
) -> NDArray[np.bool_]:
    """Links ``(M - 1,)`` to cut at prominent interior local maxima of each cluster's range profile.

    ``r``, ``x``, ``y`` ``(M,)``: ranges and points in cluster order; ``link`` ``(M - 1,)``:
    whether point ``j`` and ``j + 1`` are in one cluster. Only clusters at most
    ``split_max_width_m`` wide are considered. A point ``j`` with ``r[j-1] <= r[j] > r[j+1]`` inside a
    cluster is cut after when the lowest range of the cluster on its left and on its
    right both lie ``split_prominence_m`` below it and both parts keep
    ``split_min_points`` points.
    """
    m = r.shape[0]
    cluster = np.zeros(m, dtype=np.int64)
    cluster[1:] = np.cumsum(~link)
    # Running minima that restart at every cluster: shift each cluster far below the previous one.
    big = 2.0 * (float(r.max()) + 1.0)
    shift = cluster * big
    left_min = np.minimum.accumulate(r - shift) + shift
    right_min = (np.minimum.accumulate((r + shift)[::-1]) - shift[::-1])[::-1]
    first = np.zeros(m, dtype=np.int64)
    starts = np.flatnonzero(np.r_[True, ~link])
    first[starts] = starts
    first = np.maximum.accumulate(first)
    ends = np.r_[np.flatnonzero(~link), m - 1]
    last = ends[cluster]
    j = np.arange(m)
    narrow = np.hypot(x[ends] - x[starts], y[ends] - y[starts]) <= config.split_max_width_m
    peak = np.zeros(m, dtype=bool)
    peak[1:-1] = (r[1:-1] >= r[:-2]) & (r[1:-1] > r[2:]) & link[:-1] & link[1:]
    p = config.split_prominence_m
    k = config.split_min_points
    cut_after = (
        peak
        & narrow[cluster]
        & (r - left_min >= p)
        & (r - np.r_[right_min[1:], np.inf] >= p)
        & (j - first + 1 >= k)
        & (last - j >= k)
    )
    cuts: NDArray[np.bool_] = cut_after[:-1]
    return cuts
