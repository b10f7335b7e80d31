"""Labelled cluster datasets for training and scoring the leg classifier.

A scan's candidate clusters are labelled from leg positions (scanner frame): a
cluster whose centroid lies within ``match_radius_m`` of a labelled leg is a leg
(``1``). In a scan that shows no people every cluster is a non-leg (``0``). In the
leg_tracker positive recordings only one person's legs are labelled; the other
clusters there are mostly walls and furniture and are kept as "unlabelled" (``-1``),
so that a caller decides whether to use them as negatives.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from attendant.perception.features import (
    FEATURE_NAMES,
    CandidateConfig,
    candidate_clusters,
    cluster_features,
)
from attendant.perception.segmentation import SegmentationConfig, segment_scan
from attendant.types import FloatArray, LaserScan

LEG = 1
NOT_LEG = 0
UNLABELLED = -1


@dataclass(frozen=True, eq=False)
class ClusterSet:
    """Features ``(n, F)`` and labels ``(n,)`` (``LEG``, ``NOT_LEG``, ``UNLABELLED``) of clusters.

    ``scan_index`` ``(n,)`` numbers the scan each cluster came from; ``candidate`` ``(n,)``
    says whether the cluster passed the candidate filter (the others have all-zero
    features and are never legs for the detector). ``missed_labels`` counts labelled
    legs that no cluster with >= ``min_points`` points matched.
    """

    features: FloatArray
    labels: NDArray[np.int64]
    scan_index: NDArray[np.int64]
    candidate: NDArray[np.bool_]
    missed_labels: int = 0

    @property
    def size(self) -> int:
        """Number of clusters ``n``."""
        return int(self.labels.shape[0])

    def select(self, mask: NDArray[np.bool_]) -> ClusterSet:
        """The clusters where ``mask`` ``(n,)`` is true (``missed_labels`` kept)."""
        return ClusterSet(
            self.features[mask], self.labels[mask], self.scan_index[mask], self.candidate[mask], self.missed_labels
        )

    @staticmethod
    def concatenate(sets: Iterable[ClusterSet]) -> ClusterSet:
        """All clusters of ``sets``, scan indices renumbered to stay distinct."""
        items = list(sets)
        if not items:
            return ClusterSet(
                np.zeros((0, len(FEATURE_NAMES))),
                np.zeros(0, dtype=np.int64),
                np.zeros(0, dtype=np.int64),
                np.zeros(0, dtype=bool),
            )
        offsets = np.cumsum([0] + [int(s.scan_index.max()) + 1 if s.size else 0 for s in items[:-1]])
        return ClusterSet(
            np.concatenate([s.features for s in items]),
            np.concatenate([s.labels for s in items]),
            np.concatenate([s.scan_index + o for s, o in zip(items, offsets, strict=True)]),
            np.concatenate([s.candidate for s in items]),
            sum(s.missed_labels for s in items),
        )


def label_scan_clusters(
    scan: LaserScan,
    legs_xy_m: FloatArray | None,
    segmentation: SegmentationConfig,
    candidates: CandidateConfig,
    match_radius_m: float,
    scan_index: int = 0,
) -> ClusterSet:
    """Clusters of ``scan`` (those with >= ``candidates.min_points`` points) and their labels.

    ``legs_xy_m`` ``(L, 2)`` are the labelled leg positions in the scanner frame; ``None``
    means the scan shows no people (every cluster is ``NOT_LEG``); otherwise clusters
    within ``match_radius_m`` of a leg are ``LEG`` and the rest ``UNLABELLED``.
    """
    seg = segment_scan(scan, segmentation)
    big = np.flatnonzero(seg.counts >= candidates.min_points)
    cand = candidate_clusters(seg, candidates)
    feats = cluster_features(seg, cand)
    f = len(FEATURE_NAMES)
    values = np.zeros((big.shape[0], f))
    is_cand = np.isin(big, cand)
    values[is_cand] = feats.values
    centroids = (
        np.add.reduceat(seg.points_xy_m, seg.starts, axis=0)[big] / seg.counts[big, None]
        if big.size
        else (np.zeros((0, 2)))
    )
    missed = 0
    if legs_xy_m is None:
        labels = np.full(big.shape[0], NOT_LEG, dtype=np.int64)
    else:
        labels = np.full(big.shape[0], UNLABELLED, dtype=np.int64)
        legs = np.asarray(legs_xy_m, dtype=np.float64).reshape(-1, 2)
        if legs.shape[0] and big.size:
            d = np.hypot(centroids[:, None, 0] - legs[None, :, 0], centroids[:, None, 1] - legs[None, :, 1])
            labels[(d <= match_radius_m).any(axis=1)] = LEG
            missed = int((~(d <= match_radius_m).any(axis=0)).sum())
        else:
            missed = int(legs.shape[0])
    return ClusterSet(values, labels, np.full(big.shape[0], scan_index, dtype=np.int64), is_cand, missed)


def label_scans(
    scans: Iterable[tuple[LaserScan, FloatArray | None]],
    segmentation: SegmentationConfig,
    candidates: CandidateConfig,
    match_radius_m: float,
) -> ClusterSet:
    """:func:`label_scan_clusters` over ``(scan, legs_xy_m or None)`` pairs, concatenated."""
    return ClusterSet.concatenate(
        label_scan_clusters(scan, legs, segmentation, candidates, match_radius_m, i)
        for i, (scan, legs) in enumerate(scans)
    )


@dataclass(frozen=True)
class LabellingConfig:
    """How clusters get labels: segmentation, candidates and the leg match radius (m)."""

    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    match_radius_m: float = 0.15

    def __post_init__(self) -> None:
        if not self.match_radius_m > 0.0:
            raise ValueError("match_radius_m must be > 0")
