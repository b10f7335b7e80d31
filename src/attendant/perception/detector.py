"""Leg and person detection from laser scans.

:class:`LegDetector` segments one shin-height scan, computes the features of the
candidate clusters and classifies them (scanner frame, kind LEG). :class:`PeopleDetector`
runs it on every shin-height scan of the rig, maps the legs into the robot base frame
through each scan's mount, merges duplicates seen by two scanners, pairs legs within
``pair_distance_m`` into people (an unpaired leg is kept as a weaker person candidate)
and, where a waist-height scan sees a torso contour at the person, estimates the body
yaw (modulo pi) from it (:mod:`attendant.perception.torso`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.perception.classifier import LegClassifier, load_classifier
from attendant.perception.features import FEATURE_NAMES, CandidateConfig, candidate_clusters, cluster_features
from attendant.perception.segmentation import IntArray, Segmentation, SegmentationConfig, segment_scan
from attendant.perception.torso import TorsoModelConfig, fit_torsos
from attendant.types import Detection, DetectionKind, FloatArray, LaserScan, Pose2D

DEFAULT_MODEL_NAME = "leg_detector.npz"
_WIDTH = FEATURE_NAMES.index("width_m")
_NO_HALVES = np.zeros((0, 2, 2))
_NO_HALVES.flags.writeable = False


@dataclass(frozen=True)
class LegDetectorConfig:
    """Segmentation, candidate filter, the leg probability threshold (``threshold`` in [0, 1]).

    ``split_width_m``: a leg cluster at least this wide (first to last point) is both legs
    of a person in one cluster (legs closer than the 0.13 m breakpoint; a single leg is
    0.08-0.17 m wide): it is reported as two legs, the centroids of its points on either
    side of the middle of its chord (each within a quarter of the width of the cluster's
    centroid). ``inf`` keeps every cluster whole.
    """

    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    threshold: float = 0.5
    split_width_m: float = 0.25

    def __post_init__(self) -> None:
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError("threshold must be in [0, 1]")
        if not self.split_width_m > 0.0:
            raise ValueError("split_width_m must be > 0")


@dataclass(frozen=True, eq=False)
class ScoredClusters:
    """Every candidate cluster of one scan: centroids ``(C, 2)`` (scanner frame), leg probabilities ``(C,)``.

    ``split`` ``(C,)``: the leg clusters as wide as two legs (see :class:`LegDetectorConfig`);
    ``halves_xy_m`` ``(S, 2, 2)``: the centroids of the two halves of each of them, in order.
    """

    centroids_xy_m: FloatArray
    probabilities: FloatArray
    split: NDArray[np.bool_]
    halves_xy_m: FloatArray


def split_halves(seg: Segmentation, index: IntArray) -> FloatArray:
    """Centroids ``(K, 2, 2)`` of the two halves of the clusters ``index`` ``(K,)`` of ``seg``.

    A cluster's points are cut by the perpendicular bisector of its chord (first to last
    point): a 2-means split along the cluster for two legs side by side.
    """
    counts = seg.counts[index]
    starts = seg.starts[index]
    ar = np.arange(int(counts.max()))
    inside = ar < counts[:, None]
    z = np.ascontiguousarray(seg.points_xy_m).view(np.complex128)[
        np.minimum(ar, counts[:, None] - 1) + starts[:, None], 0
    ]
    chord = z[np.arange(index.shape[0]), counts - 1] - z[:, 0]
    along = ((z - z[:, :1]) * chord.conj()[:, None]).real  # projection on the chord times |chord|
    first = inside & (along < 0.5 * (chord * chord.conj()).real[:, None])
    second = inside & ~first
    halves = np.stack(
        [
            np.where(first, z, 0.0).sum(axis=1) / np.maximum(first.sum(axis=1), 1),
            np.where(second, z, 0.0).sum(axis=1) / np.maximum(second.sum(axis=1), 1),
        ],
        axis=1,
    )
    return np.ascontiguousarray(halves).view(np.float64).reshape(index.shape[0], 2, 2)


class LegDetector:
    """Detects legs in one scan: ``detect(scan) -> list[Detection]`` (kind LEG, scanner frame)."""

    def __init__(self, classifier: LegClassifier, config: LegDetectorConfig | None = None) -> None:
        self.classifier = classifier
        self.config = config or LegDetectorConfig()
        self._needed = frozenset(classifier.feature_names_)

    def score_clusters(self, scan: LaserScan) -> ScoredClusters:
        """Leg probability of every candidate cluster of ``scan`` (empty for an unusable scan)."""
        seg = segment_scan(scan, self.config.segmentation)
        index = candidate_clusters(seg, self.config.candidates)
        if index.shape[0] == 0:
            return ScoredClusters(np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=bool), _NO_HALVES)
        feats = cluster_features(seg, index, self._needed)
        prob = self.classifier.leg_probability(feats.values)
        # A cluster whose features are not finite (degenerate geometry) is never a leg.
        prob = np.where(np.isfinite(prob), prob, 0.0)
        split = (feats.values[:, _WIDTH] >= self.config.split_width_m) & (prob >= self.config.threshold)
        halves = split_halves(seg, index[split]) if split.any() else _NO_HALVES
        return ScoredClusters(feats.centroids_xy_m, prob, split, halves)

    def detect(self, scan: LaserScan) -> list[Detection]:
        """Legs in ``scan`` (scanner frame ``scan.frame_id``): clusters with probability >= threshold.

        A leg is the centroid of its cluster; a cluster as wide as two legs gives two
        (the centroids of its halves, both with the cluster's probability).
        """
        scored = self.score_clusters(scan)
        out: list[Detection] = []
        halves = iter(scored.halves_xy_m.tolist())
        for i in (scored.probabilities >= self.config.threshold).nonzero()[0].tolist():
            score = float(scored.probabilities[i])
            points = next(halves) if scored.split[i] else [scored.centroids_xy_m[i].tolist()]
            out.extend(
                Detection(
                    stamp_s=scan.stamp_s,
                    frame_id=scan.frame_id,
                    x_m=float(x),
                    y_m=float(y),
                    score=score,
                    kind=DetectionKind.LEG,
                )
                for x, y in points
            )
        return out


@dataclass(frozen=True)
class PeopleDetectorConfig:
    """How legs become people and where torsos are looked for.

    ``leg_scan_max_height_m``: scans mounted at most this high look for legs (a scan of
    unknown height counts as a leg scan); higher ones are waist scans for the torso.
    ``merge_distance_m``: legs from two scanners closer than this are one leg (a leg seen
    from opposite sides has centroids up to about its diameter apart); legs of one scan are
    never merged (segmentation already told them apart).
    ``pair_distance_m``: legs closer than this may belong to one person.
    ``single_leg_factor``: an unpaired leg's person score is its leg score times this.
    ``torso_search_radius_m``: waist points within this distance of a person are its torso.
    ``frame_id``: the frame of the people (the robot base frame).
    """

    legs: LegDetectorConfig = field(default_factory=LegDetectorConfig)
    torso: TorsoModelConfig = field(default_factory=TorsoModelConfig)
    leg_scan_max_height_m: float = 0.6
    merge_distance_m: float = 0.15
    pair_distance_m: float = 0.8
    single_leg_factor: float = 0.6
    torso_search_radius_m: float = 0.45
    frame_id: str = "base_link"

    def __post_init__(self) -> None:
        if not self.pair_distance_m > self.merge_distance_m >= 0.0:
            raise ValueError("need pair_distance_m > merge_distance_m >= 0")
        if not 0.0 <= self.single_leg_factor <= 1.0:
            raise ValueError("single_leg_factor must be in [0, 1]")
        if not self.torso_search_radius_m > 0.0:
            raise ValueError("torso_search_radius_m must be > 0")


def pair_legs(legs_xy_m: FloatArray, pair_distance_m: float) -> list[tuple[int, int | None]]:
    """Pair legs ``(L, 2)`` greedily by increasing distance, up to ``pair_distance_m``.

    Returns ``(i, j)`` for each pair and ``(i, None)`` for each unpaired leg, ordered by
    the first index.
    """
    pairs = greedy_pairs(legs_xy_m, pair_distance_m)
    out: list[tuple[int, int | None]] = [(int(i), int(j)) for i, j in pairs]
    out.extend((i, None) for i in unpaired(legs_xy_m.shape[0], pairs))
    return sorted(out, key=lambda p: p[0])


def greedy_pairs(xy_m: FloatArray, max_distance_m: float) -> NDArray[np.int64]:
    """Pairs ``(K, 2)`` ``[i, j]`` (``i < j``) of points ``(N, 2)``, formed greedily by increasing distance.

    Each point is in at most one pair; pairs farther apart than ``max_distance_m`` are not
    formed; ties go to the pair first in ``(i, j)`` order. The pairs are in the order formed.
    """
    return _greedy_pairs(np.ascontiguousarray(xy_m, dtype=np.float64).reshape(-1, 2), float(max_distance_m))


def unpaired(n: int, pairs: NDArray[np.int64]) -> list[int]:
    """The indices ``0 .. n - 1`` in none of ``pairs`` ``(K, 2)``, in increasing order."""
    used = np.zeros(n, dtype=bool)
    used[pairs.ravel()] = True
    return [int(i) for i in np.flatnonzero(~used)]


@numba.njit(cache=True)
def _greedy_pairs(xy: FloatArray, max_distance_m: float) -> NDArray[np.int64]:
    n = xy.shape[0]
    m = n * (n - 1) // 2
    d = np.empty(m)
    ii = np.empty(m, dtype=np.int64)
    jj = np.empty(m, dtype=np.int64)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            d[k] = math.hypot(xy[i, 0] - xy[j, 0], xy[i, 1] - xy[j, 1])
            ii[k], jj[k] = i, j
            k += 1
    order = np.argsort(d, kind="mergesort")  # stable: ties keep (i, j) order
    used = np.zeros(n, dtype=np.bool_)
    out = np.empty((n // 2, 2), dtype=np.int64)
    p = 0
    for k in order:
        if d[k] > max_distance_m:
            break
        i, j = ii[k], jj[k]
        if not (used[i] or used[j]):
            used[i] = used[j] = True
            out[p, 0], out[p, 1] = i, j
            p += 1
    return out[:p]


def merge_close(
    points_xy_m: FloatArray, scores: FloatArray, distance_m: float, groups: NDArray[np.int64] | None = None
) -> tuple[FloatArray, FloatArray]:
    """Merge points ``(L, 2)`` closer than ``distance_m`` (score-weighted mean, max score).

    The best-scored point not yet taken takes, of every other group, the nearest untaken
    point within ``distance_m`` of it (``groups``: ``(L,)`` labels, such as the scan each
    point came from; ``None``: every point its own group). Points of one group are never
    merged.
    """
    if points_xy_m.shape[0] < 2:
        return points_xy_m, scores
    labels = np.arange(points_xy_m.shape[0]) if groups is None else np.asarray(groups, dtype=np.int64)
    if labels.shape != (points_xy_m.shape[0],):
        raise ValueError(f"groups must have shape ({points_xy_m.shape[0]},), got {labels.shape}")
    labels = np.unique(labels, return_inverse=True)[1].astype(np.int64)  # 0 .. G - 1
    return _merge_close(
        np.ascontiguousarray(points_xy_m, dtype=np.float64),
        np.ascontiguousarray(scores, dtype=np.float64),
        distance_m,
        np.ascontiguousarray(labels),
    )


@numba.njit(cache=True)
def _merge_close(
    pts: FloatArray, scores: FloatArray, distance_m: float, groups: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    n = pts.shape[0]
    order = np.argsort(-scores, kind="mergesort")  # stable: ties keep the input order
    taken = np.zeros(n, dtype=np.bool_)
    out_xy = np.empty((n, 2))
    out_s = np.empty(n)
    n_groups = groups.max() + 1
    nearest = np.empty(n_groups, dtype=np.int64)
    nearest_d = np.empty(n_groups)
    k = 0
    for i in order:
        if taken[i]:
            continue
        nearest[:] = -1
        nearest_d[:] = distance_m
        for j in range(n):
            if taken[j] or j == i or groups[j] == groups[i]:
                continue
            d = math.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1])
            if d < nearest_d[groups[j]]:
                nearest[groups[j]], nearest_d[groups[j]] = j, d
        taken[i] = True
        wx, wy, ws = scores[i] * pts[i, 0], scores[i] * pts[i, 1], scores[i]
        for g in range(n_groups):
            j = nearest[g]
            if j >= 0:
                taken[j] = True
                wx += scores[j] * pts[j, 0]
                wy += scores[j] * pts[j, 1]
                ws += scores[j]
        ws = max(ws, 1e-12)
        out_xy[k, 0], out_xy[k, 1], out_s[k] = wx / ws, wy / ws, scores[i]
        k += 1
    return out_xy[:k], out_s[:k]


class PeopleDetector:
    """Detects people in one rig frame: ``detect(scans) -> list[Detection]`` (kind PERSON, base frame)."""

    def __init__(self, legs: LegDetector, config: PeopleDetectorConfig | None = None) -> None:
        self.legs = legs
        self.config = config or PeopleDetectorConfig()

    def _is_leg_scan(self, scan: LaserScan) -> bool:
        return scan.height_m is None or scan.height_m <= self.config.leg_scan_max_height_m

    def detect(self, scans: Sequence[LaserScan]) -> list[Detection]:
        """People seen by ``scans`` (one frame of the rig), in the robot base frame."""
        cfg = self.config
        leg_pts: list[FloatArray] = []
        leg_scores: list[FloatArray] = []
        leg_scan: list[NDArray[np.int64]] = []
        stamp = max((s.stamp_s for s in scans), default=0.0)
        for scan in scans:
            if not self._is_leg_scan(scan):
                continue
            dets = self.legs.detect(scan)
            if not dets:
                continue
            local = np.array([[d.x_m, d.y_m] for d in dets])
            mount = scan.mount or Pose2D(0.0, 0.0, 0.0)
            leg_pts.append(mount.transform_points(local))
            leg_scores.append(np.array([d.score for d in dets]))
            leg_scan.append(np.full(len(dets), len(leg_scan), dtype=np.int64))
        if not leg_pts:
            return []
        pts, scores = merge_close(
            np.concatenate(leg_pts), np.concatenate(leg_scores), cfg.merge_distance_m, np.concatenate(leg_scan)
        )
        people: list[tuple[float, float, float]] = []
        for i, j in pair_legs(pts, cfg.pair_distance_m):
            if j is None:
                people.append((float(pts[i, 0]), float(pts[i, 1]), float(scores[i]) * cfg.single_leg_factor))
            else:
                mid = 0.5 * (pts[i] + pts[j])
                people.append((float(mid[0]), float(mid[1]), 0.5 * float(scores[i] + scores[j])))
        waist = self._waist_points(scans)
        out: list[Detection] = []
        for (x, y, score), (yaw, yaw_std) in zip(people, self._torso_yaws(waist, people), strict=True):
            out.append(
                Detection(
                    stamp_s=stamp,
                    frame_id=cfg.frame_id,
                    x_m=x,
                    y_m=y,
                    score=score,
                    kind=DetectionKind.PERSON,
                    yaw_rad=yaw,
                    yaw_std_rad=yaw_std,
                )
            )
        return out

    def _waist_points(self, scans: Sequence[LaserScan]) -> list[tuple[Pose2D, FloatArray, NDArray[np.int64]]]:
        """Per waist scan: its mount, its points ``(M, 2)`` in the scanner's frame and their cluster ids ``(M,)``."""
        out = []
        for scan in scans:
            if self._is_leg_scan(scan):
                continue
            seg = segment_scan(scan, self.config.legs.segmentation)
            if seg.num_clusters == 0:
                continue
            mount = scan.mount or Pose2D(0.0, 0.0, 0.0)
            ids = np.repeat(np.arange(seg.num_clusters), seg.counts)
            out.append((mount, seg.points_xy_m, ids))
        return out

    def _torso_yaws(
        self, waist: list[tuple[Pose2D, FloatArray, NDArray[np.int64]]], people: Sequence[tuple[float, float, float]]
    ) -> list[tuple[float | None, float | None]]:
        """Body yaw (base frame, modulo pi) and its std for each person ``(x, y, score)`` from the waist contours.

        Of the waist scans, the one whose cluster near the person has the most points is
        fitted (the fuller view of the torso); all people's torsos are fitted in one batch.
        """
        r = self.config.torso_search_radius_m
        views: list[tuple[int, Pose2D, FloatArray]] = []  # (person, mount, contour in the scanner's frame)
        for i, (x, y, _) in enumerate(people):
            best: tuple[int, Pose2D, FloatArray] | None = None
            for mount, pts, ids in waist:
                local = mount.inverse().compose(Pose2D(x, y, 0.0))
                sel = _torso_points(pts, ids, local.x_m, local.y_m, r, self.config.torso.min_points)
                if sel.size and (best is None or sel.size > best[0]):
                    best = (sel.size, mount, pts[sel])
            if best is not None:
                views.append((i, best[1], best[2]))
        fits = fit_torsos([contour for _, _, contour in views], self.config.torso)
        out: list[tuple[float | None, float | None]] = [(None, None)] * len(people)
        for (i, mount, _), fit in zip(views, fits, strict=True):
            if fit is not None:
                out[i] = ((fit.yaw_rad + mount.yaw_rad + math.pi / 2) % math.pi - math.pi / 2, fit.yaw_std_rad)
        return out


@numba.njit(cache=True)
def _torso_points(
    pts: FloatArray, ids: NDArray[np.int64], x: float, y: float, radius_m: float, min_points: int
) -> NDArray[np.int64]:
    """Indices of the waist points ``(M, 2)`` that make the torso of a person at ``(x, y)``.

    Of the points within ``radius_m``, those of the cluster (``ids`` ``(M,)``, non-decreasing)
    that holds most of them: the torso, not a wall behind it (the first such cluster on a
    tie). None when fewer than ``min_points`` points are near.
    """
    r2 = radius_m * radius_m
    near = np.empty(pts.shape[0], dtype=np.int64)
    n = 0
    for i in range(pts.shape[0]):
        dx, dy = pts[i, 0] - x, pts[i, 1] - y
        if dx * dx + dy * dy < r2:
            near[n] = i
            n += 1
    if n < min_points:
        return near[:0]
    best_id, best_count, run_id, run_count = -1, 0, -1, 0
    for k in range(n):  # near points come in cluster order: count each cluster's run
        cid = ids[near[k]]
        run_count = run_count + 1 if cid == run_id else 1
        run_id = cid
        if run_count > best_count or (run_count == best_count and cid < best_id):
            best_id, best_count = cid, run_count
    out = np.empty(best_count, dtype=np.int64)
    m = 0
    for k in range(n):
        if ids[near[k]] == best_id:
            out[m] = near[k]
            m += 1
    return out


def default_model_path() -> Path:
    """Where the shipped default leg classifier lives inside the package."""
    return Path(str(resources.files("attendant.perception") / "models" / DEFAULT_MODEL_NAME))


def load_detector(path: str | Path, config: LegDetectorConfig | None = None) -> LegDetector:
    """A :class:`LegDetector` with the classifier saved at ``path`` (its threshold when stored)."""
    loaded = load_classifier(path, FEATURE_NAMES)
    threshold = loaded.metadata.get("threshold")
    if config is None:
        config = LegDetectorConfig(threshold=float(threshold) if isinstance(threshold, int | float) else 0.5)
    return LegDetector(loaded.classifier, config)


def load_default_detector(config: LegDetectorConfig | None = None) -> LegDetector:
    """The :class:`LegDetector` with the classifier shipped in the package."""
    return load_detector(default_model_path(), config)
