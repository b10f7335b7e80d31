"""Geometric features of scan clusters, vectorised across clusters.

The feature set joins the paper's (length, mean curvature, PCA variance ratio; after
Zainudin et al. 2010) with those of Arras et al. 2007 and leg_tracker (Leigh et al.
2015), and adds range-normalised ones: the number of points and the point spacing
depend on the range (a leg at 1.4 m has twice the points of one at 2.8 m), so they are
also given relative to the beam spacing at the cluster's range, ``r * dphi``. All are computed for every candidate cluster at once from per-cluster sums
over padded ``(C, L)`` arrays of the clusters' points as complex numbers ``x + iy``;
no Python loop over clusters.

Candidate clusters are those with at least ``min_points`` points and a width
(first-to-last point distance) of at most ``max_width_m``; only they get features.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from attendant.perception.segmentation import IntArray, Segmentation
from attendant.types import FloatArray

FEATURE_NAMES: tuple[str, ...] = (
    "points",
    "width_m",
    "length_m",
    "std_m",
    "linearity_m2",
    "pca_ratio",
    "circularity_m2",
    "radius_m",
    "mean_curvature_1pm",
    "boundary_regularity_m",
    "mean_angular_difference_rad",
    "inscribed_angle_mean_rad",
    "inscribed_angle_std_rad",
    "distance_m",
    "jump_before_m",
    "jump_after_m",
    "neighbour_distance_m",
    "beam_arc_m",
    "spacing_ratio",
    "regularity_ratio",
    "centre_behind_ratio",
    "second_neighbour_distance_m",
    "neighbour_width_ratio",
    "third_neighbour_distance_m",
)
"""Names of the columns returned by :func:`cluster_features`, in order."""

_MAX_RADIUS_M = 2.0
_MAX_JUMP_M = 1.0
_MAX_NEIGHBOUR_M = 1.0
_MIN_WIDTH_M = 1e-3


@dataclass(frozen=True)
class CandidateConfig:
    """Which clusters are leg candidates: ``min_points`` <= points, width <= ``max_width_m``."""

    min_points: int = 3
    max_width_m: float = 0.5

    def __post_init__(self) -> None:
        if self.min_points < 3:
            raise ValueError("min_points must be >= 3 (curvature needs three points)")
        if not self.max_width_m > 0.0:
            raise ValueError("max_width_m must be > 0")


@dataclass(frozen=True, eq=False)
class ClusterFeatures:
    """Features of the candidate clusters of one scan.

    ``index`` ``(C,)``: the candidates' cluster indices in the segmentation;
    ``centroids_xy_m`` ``(C, 2)``; ``values`` ``(C, F)`` with columns :data:`FEATURE_NAMES`.
    """

    index: IntArray
    centroids_xy_m: FloatArray
    values: FloatArray


def candidate_clusters(seg: Segmentation, config: CandidateConfig) -> IntArray:
    """Indices ``(C,)`` of the clusters of ``seg`` that pass the size and width filter."""
    if seg.num_clusters == 0:
        return np.zeros(0, dtype=np.int64)
    z = np.ascontiguousarray(seg.points_xy_m).view(np.complex128)[:, 0]
    d = z[seg.starts] - z[seg.starts + seg.counts - 1]
    width_sq = (d * d.conj()).real
    keep = (seg.counts >= config.min_points) & (width_sq <= config.max_width_m * config.max_width_m)
    kept: IntArray = keep.nonzero()[0]
    return kept


_TURNING = frozenset({"mean_curvature_1pm", "mean_angular_difference_rad"})
_INSCRIBED = frozenset({"inscribed_angle_mean_rad", "inscribed_angle_std_rad"})


def cluster_features(seg: Segmentation, index: IntArray, needed: Collection[str] | None = None) -> ClusterFeatures:
    """Features of the clusters ``index`` ``(C,)`` of ``seg`` (each with >= 3 points).

    ``needed``: the feature names a caller uses (``None``: all). The point-to-point
    turning features (``mean_curvature_1pm``, ``mean_angular_difference_rad``) and the
    inscribed angles are only computed when needed (else ``nan``): the per-scan path
    skips work its classifier does not read.

    Returns :class:`ClusterFeatures` with ``values`` ``(C, F)``, ``F = len(FEATURE_NAMES)``:

    - ``points``: number of points ``n``; ``width_m``: first-to-last point distance;
      ``length_m``: polyline length; ``boundary_regularity_m``: standard deviation of the
      distances between consecutive points;
    - ``std_m``: RMS distance to the centroid; ``linearity_m2``: sum of squared distances to
      the total-least-squares line ``n * l_min``; ``pca_ratio``: ``l_min / l_max`` of the
      point covariance;
    - ``circularity_m2``, ``radius_m``: residual sum of squares and radius of the algebraic
      (Kasa) circle fit, the radius clipped to 2 m;
    - ``mean_curvature_1pm``: mean Menger curvature ``4 A / (|ab| |bc| |ca|)`` of consecutive
      point triples; ``mean_angular_difference_rad``: mean turning angle between consecutive
      segments;
    - ``inscribed_angle_mean_rad`` / ``_std_rad``: angle at each interior point subtended by
      the first and last points (``pi`` on a line, constant on a circle arc);
    - ``distance_m``: centroid range; ``jump_before_m`` / ``jump_after_m``: how much nearer
      the cluster is than its neighbours in the range profile, clipped to +-1 m;
    - ``neighbour_distance_m``: distance to the nearest other candidate's centroid (a leg
      usually has its partner close by), clipped to 1 m; ``second_neighbour_distance_m``,
      ``third_neighbour_distance_m``: the same for the second and third nearest (1 m when
      there are fewer candidates): a person's leg has one near partner, a chair or table
      leg two or three (the other legs of its piece of furniture);
      ``neighbour_width_ratio``: the nearest candidate's width over the cluster's own
      (the two legs of a person are alike), 0 when no candidate lies within 1 m;
    - range-normalised, with ``s = distance_m * seg.beam_step_rad`` the beam spacing at the
      cluster: ``beam_arc_m`` ``n * s`` (the width the cluster's beams span: the point
      count in metres, the same at every range), ``spacing_ratio`` mean point spacing over
      ``s`` (1 for a surface facing the scanner, more for an oblique one),
      ``regularity_ratio`` ``boundary_regularity_m / s``;
    - ``centre_behind_ratio``: how far the fitted circle's centre lies behind the centroid
      along the line of sight, over the radius (in [-1, 1]: positive for an arc bulging
      towards the scanner such as a leg, 0.64-0.8 for a half circle, negative for a
      hollow; 0 when there is no circle fit).
    """
    c = index.shape[0]
    f = len(FEATURE_NAMES)
    if c == 0:
        return ClusterFeatures(index, np.zeros((0, 2)), np.zeros((0, f)))
    counts = seg.counts[index]
    starts = seg.starts[index]
    # Padded (C, L) views of the clusters as complex numbers x + iy; the last point is
    # repeated past a cluster's end, so that padded segments have zero length and the
    # padded angles vanish.
    ar = np.arange(int(counts.max()))
    last = counts - 1
    gather = np.minimum(ar, last[:, None]) + starts[:, None]
    inside = ar < counts[:, None]
    z = np.ascontiguousarray(seg.points_xy_m).view(np.complex128)[gather, 0]
    n = counts.astype(np.float64)
    values = np.empty((c, f))
    values[:, 0] = n

    z_last = z[:, -1]  # the padding repeats the last point
    zc = (z.sum(axis=1) - (ar.shape[0] - n) * z_last) / n
    q = np.where(inside, z - zc[:, None], 0.0)
    qq = (q * q.conj()).real
    total = qq.sum(axis=1)  # sxx + syy
    s2 = (q * q).sum(axis=1)  # (sxx - syy) + 2i sxy
    s3 = (qq * q).sum(axis=1)  # sum |q|^2 q
    # Covariance eigenvalues (times n).
    disc = 0.5 * np.abs(s2)
    l_max = 0.5 * total + disc
    l_min_raw = 0.5 * total - disc
    l_min = np.maximum(l_min_raw, 0.0)
    values[:, 3] = np.sqrt(total / n)
    values[:, 4] = l_min
    values[:, 5] = l_min / np.maximum(l_max, 1e-18)
    # Kasa circle fit in centred coordinates, [sxx sxy; sxy syy] [a b] = 0.5 [Re s3, Im s3],
    # solved as a complex 2x2 system: centre = (total s3 - s2 conj(s3)) / (4 det), with
    # det = (total^2 - |s2|^2) / 4 = l_max l_min (the covariance determinant times n^2).
    det = l_max * l_min_raw
    ok = det > 1e-12 * l_max * l_max + 1e-30
    centre = (total * s3 - s2 * s3.conj()) * (0.25 / np.where(ok, det, np.inf))
    raw_radius = np.sqrt((centre * centre.conj()).real + total / n)
    radius = np.where(ok, np.minimum(raw_radius, _MAX_RADIUS_M), _MAX_RADIUS_M)
    dc = np.where(inside, np.abs(q - centre[:, None]) - radius[:, None], 0.0)
    values[:, 6] = np.where(ok, (dc * dc).sum(axis=1), l_min)
    values[:, 7] = radius

    # Consecutive segments (zero length in the padding).
    d = z[:, 1:] - z[:, :-1]
    seg_len = np.abs(d)
    length = seg_len.sum(axis=1)
    n_seg = n - 1.0
    values[:, 2] = length
    mean_len = length / n_seg
    values[:, 9] = np.sqrt(np.maximum((seg_len * seg_len).sum(axis=1) / n_seg - mean_len * mean_len, 0.0))

    n_in = n - 2.0
    if needed is None or not _TURNING.isdisjoint(needed):
        # Interior points: segments a = p[j] - p[j-1], b = p[j+1] - p[j]; conj(a) b = a.b + i a x b.
        # (``+ 0.0`` turns the -0.0 of vanishing products into +0.0: arctan2(-0, -0) is -pi.)
        w = d[:, :-1].conj() * d[:, 1:] + 0.0
        denom = seg_len[:, :-1] * seg_len[:, 1:] * np.abs(d[:, :-1] + d[:, 1:])
        values[:, 8] = (2.0 * np.abs(w.imag) / np.where(denom > 1e-15, denom, np.inf)).sum(axis=1) / n_in
        values[:, 10] = np.abs(np.arctan2(w.imag, w.real)).sum(axis=1) / n_in
    else:
        values[:, 8] = np.nan
        values[:, 10] = np.nan
    z_first = z[:, :1]
    if needed is None or not _INSCRIBED.isdisjoint(needed):
        # Inscribed angle at every point between the first and the last point: zero at both
        # ends (and in the padding), where one of the two vectors vanishes.
        t = (z_first - z).conj() * (z_last[:, None] - z) + 0.0
        ang = np.abs(np.arctan2(t.imag, t.real))
        ang_mean = ang.sum(axis=1) / n_in
        values[:, 11] = ang_mean
        values[:, 12] = np.sqrt(np.maximum((ang * ang).sum(axis=1) / n_in - ang_mean * ang_mean, 0.0))
    else:
        values[:, 11:13] = np.nan
    values[:, 1] = np.abs(z_first[:, 0] - z_last)
    dist = np.abs(zc)
    values[:, 13] = dist
    ends = gather[:, :: max(ar.shape[0] - 1, 1)]  # the first and the last point of each cluster
    jumps = values[:, 14:16]
    jumps[:, 0] = seg.range_before_m[index]
    jumps[:, 1] = seg.range_after_m[index]
    jumps -= seg.ranges_m[ends]
    np.minimum(np.maximum(jumps, -_MAX_JUMP_M, out=jumps), _MAX_JUMP_M, out=jumps)
    # Distances to the nearest, second and third nearest other candidates (a cluster's
    # distance to itself counts as the clip value, as do missing neighbours).
    dd = np.abs(zc[:, None] - zc)
    dd.flat[:: c + 1] = _MAX_NEIGHBOUR_M
    nearest = dd.argmin(axis=1)
    near = np.minimum(np.sort(dd, axis=1), _MAX_NEIGHBOUR_M)
    values[:, 16] = near[:, 0]
    values[:, 21] = near[:, 1] if c > 2 else _MAX_NEIGHBOUR_M
    values[:, 23] = near[:, 2] if c > 3 else _MAX_NEIGHBOUR_M
    width = values[:, 1]
    values[:, 22] = np.where(near[:, 0] < _MAX_NEIGHBOUR_M, width[nearest] / np.maximum(width, _MIN_WIDTH_M), 0.0)
    spacing = np.maximum(dist * seg.beam_step_rad, 1e-12)
    values[:, 17] = n * spacing
    values[:, 18] = mean_len / spacing
    values[:, 19] = values[:, 9] / spacing
    # Centre (centred coordinates) projected on the line of sight: Re(centre conj(zc)) / |zc|.
    along = (centre * zc.conj()).real / np.maximum(dist * raw_radius, 1e-12)
    values[:, 20] = np.where(ok, np.minimum(np.maximum(along, -1.0), 1.0), 0.0)
    centroid = np.ascontiguousarray(zc).view(np.float64).reshape(c, 2)
    return ClusterFeatures(index, centroid, values)
