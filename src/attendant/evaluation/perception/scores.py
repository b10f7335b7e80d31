"""Scoring: cluster-level precision, recall and F1 of a leg classifier; body-yaw error.

Every cluster with at least ``min_points`` points is scored: a candidate is a detected
leg when its probability reaches the detector's threshold; a non-candidate is never a
leg. Positives are the clusters labelled ``LEG``; negatives the ``NOT_LEG`` ones, plus
the ``UNLABELLED`` ones when ``unlabelled_as_negative`` is set (otherwise those are
left out, as leg_tracker's own training tool does).

F1 depends on how many non-legs the test holds per leg. leg_tracker's own trainer
(``train_leg_detector.cpp``) tests on every 50th cluster of its negative bags at random
(``undersample_negative_factor`` = 50, applied to the test negatives as well) and prints
the error rate of each class. :class:`DetectionScores` therefore also reports the
prior-independent rates (``false_positive_rate``, the share of non-legs called legs)
and ``f1_negatives_1_in_50``, the expected F1 at leg_tracker's test balance (false
positives counted 1/50 times). The plain ``f1`` keeps every non-leg of the test scans:
the balance the detector meets on a real scan, and the default figure.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from attendant.evaluation.perception.dataset import LEG, UNLABELLED, ClusterSet
from attendant.perception.classifier import LegClassifier

LEG_TRACKER_NEGATIVE_SUBSAMPLING = 50
"""leg_tracker's trainer keeps one in this many negative clusters, for training and testing."""

if TYPE_CHECKING:
    from attendant.evaluation.perception.sim_data import SimFrame
    from attendant.perception.detector import PeopleDetector


@dataclass(frozen=True)
class DetectionScores:
    """Counts and rates of a cluster-level evaluation."""

    precision: float
    recall: float
    f1: float
    clusters: int
    true_positives: int
    false_positives: int
    false_negatives: int

    @property
    def negatives(self) -> int:
        """Number of scored non-leg clusters."""
        return self.clusters - self.true_positives - self.false_negatives

    @property
    def false_positive_rate(self) -> float:
        """Share of the non-legs classified as legs (leg_tracker's negative error), in [0, 1]."""
        return self.false_positives / self.negatives if self.negatives else 0.0

    def f1_negatives_weighted(self, weight: float) -> float:
        """F1 with each non-leg counted ``weight`` times (``1/50``: leg_tracker's test subsampling)."""
        fp = weight * self.false_positives
        denominator = 2 * self.true_positives + fp + self.false_negatives
        return 2.0 * self.true_positives / denominator if denominator else 0.0

    def as_dict(self) -> dict[str, float | int]:
        """The scores as a JSON-ready dict."""
        return {
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
            "clusters": self.clusters,
            "true_positives": self.true_positives,
            "false_positives": self.false_positives,
            "false_negatives": self.false_negatives,
            "false_positive_rate": self.false_positive_rate,
            "f1_negatives_1_in_50": self.f1_negatives_weighted(1.0 / LEG_TRACKER_NEGATIVE_SUBSAMPLING),
        }


def scores_from_predictions(truth: np.ndarray, predicted: np.ndarray) -> DetectionScores:
    """Scores of boolean predictions ``(n,)`` against boolean truth ``(n,)``."""
    tp = int(np.sum(truth & predicted))
    fp = int(np.sum(~truth & predicted))
    fn = int(np.sum(truth & ~predicted))
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2.0 * precision * recall / (precision + recall) if precision + recall else 0.0
    return DetectionScores(precision, recall, f1, int(truth.shape[0]), tp, fp, fn)


def scores_from_counts(parts: Iterable[DetectionScores]) -> DetectionScores:
    """The scores of several evaluations pooled (counts summed, rates recomputed)."""
    items = list(parts)
    tp = sum(p.true_positives for p in items)
    fp = sum(p.false_positives for p in items)
    fn = sum(p.false_negatives for p in items)
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2.0 * precision * recall / (precision + recall) if precision + recall else 0.0
    return DetectionScores(precision, recall, f1, sum(p.clusters for p in items), tp, fp, fn)


def leg_predictions(classifier: LegClassifier, data: ClusterSet, threshold: float) -> np.ndarray:
    """Boolean leg predictions ``(n,)`` for every cluster of ``data``."""
    predicted = np.zeros(data.size, dtype=bool)
    if data.candidate.any():
        prob = classifier.leg_probability(data.features[data.candidate])
        predicted[data.candidate] = np.isfinite(prob) & (prob >= threshold)
    return predicted


def evaluate_clusters(
    classifier: LegClassifier, data: ClusterSet, threshold: float, unlabelled_as_negative: bool = False
) -> DetectionScores:
    """Cluster-level scores of ``classifier`` at ``threshold`` on ``data`` (see the module docstring)."""
    keep = (data.labels != UNLABELLED) | unlabelled_as_negative
    used = data.select(keep)
    return scores_from_predictions(used.labels == LEG, leg_predictions(classifier, used, threshold))


def best_f1_threshold(probabilities: np.ndarray, truth: np.ndarray, negative_weight: float = 1.0) -> float:
    """The threshold ``(0, 1)`` maximising F1 of ``probabilities >= t`` ``(n,)`` against boolean ``truth`` ``(n,)``.

    Each negative counts ``negative_weight`` times (to undo a subsampling of negatives).
    """
    order = np.argsort(-probabilities, kind="stable")
    p = probabilities[order]
    t = truth[order].astype(np.float64)
    tp = np.cumsum(t)
    fp = np.cumsum(1.0 - t) * negative_weight
    total = max(float(t.sum()), 1.0)
    f1 = 2.0 * tp / (tp + fp + total)
    # Only cut between distinct probabilities.
    last_of_value = np.r_[p[1:] != p[:-1], True]
    f1 = np.where(last_of_value, f1, -1.0)
    k = int(np.argmax(f1))
    return float(min(max(p[k], 1e-6), 1.0 - 1e-6))


@dataclass(frozen=True)
class OrientationScores:
    """Body-yaw errors (modulo pi, degrees) over simulated walking people.

    ``people``: walking people within range; ``detected``: matched by a person detection
    within ``match_radius_m``; ``with_yaw``: of those, detections that carry a yaw.
    """

    median_error_deg: float
    p90_error_deg: float
    people: int
    detected: int
    with_yaw: int

    def as_dict(self) -> dict[str, float | int]:
        """The scores as a JSON-ready dict."""
        return {
            "orientation_median_error_deg": self.median_error_deg,
            "orientation_p90_error_deg": self.p90_error_deg,
            "walking_people": self.people,
            "detected": self.detected,
            "with_yaw": self.with_yaw,
        }


def yaw_error_mod_pi(estimate_rad: float, truth_rad: float) -> float:
    """Absolute difference of two yaws modulo pi (front/back ambiguity), in ``[0, pi/2]``."""
    return abs((estimate_rad - truth_rad + math.pi / 2) % math.pi - math.pi / 2)


def evaluate_orientation(
    detector: PeopleDetector, frames: Iterable[SimFrame], max_range_m: float = 6.0, match_radius_m: float = 0.5
) -> OrientationScores:
    """Median body-yaw error of ``detector`` against the simulator's truth for walking people.

    For each walking person within ``max_range_m`` of the robot, the nearest person
    detection within ``match_radius_m`` is taken; its yaw (base frame, modulo pi) is
    compared with the true body yaw seen from the robot.
    """
    errors: list[float] = []
    people = detected = 0
    for frame in frames:
        dets = detector.detect(frame.scans)
        inverse = frame.robot.inverse()
        for pose, walking in zip(frame.people, frame.walking, strict=True):
            if not walking:
                continue
            local = inverse.transform_points(np.array([[pose.x_m, pose.y_m]]))[0]
            if math.hypot(local[0], local[1]) > max_range_m:
                continue
            people += 1
            near = [(math.hypot(d.x_m - local[0], d.y_m - local[1]), d) for d in dets]
            near = [nd for nd in near if nd[0] <= match_radius_m]
            if not near:
                continue
            detected += 1
            best = min(near, key=lambda nd: nd[0])[1]
            if best.yaw_rad is not None:
                errors.append(yaw_error_mod_pi(best.yaw_rad, pose.yaw_rad - frame.robot.yaw_rad))
    if not errors:
        return OrientationScores(math.nan, math.nan, people, detected, 0)
    deg = np.degrees(np.array(errors))
    return OrientationScores(float(np.median(deg)), float(np.quantile(deg, 0.9)), people, detected, len(errors))


@dataclass(frozen=True)
class PointScores:
    """Detections against labelled positions, within the match radius.

    The issue-style rule: a detection is right when within the radius of a label
    (``at_label``), a label is found when a detection is within it (``found``); duplicate
    detections of one leg all count as right. ``matched`` pairs detections and labels one to
    one instead (greedily, nearest first): the usual detection precision and recall.
    """

    detections: int
    at_label: int
    labels: int
    found: int
    matched: int
    radius_m: float

    @property
    def precision(self) -> float:
        """Share of the detections at a label (NaN without detections)."""
        return _ratio(self.at_label, self.detections)

    @property
    def recall(self) -> float:
        """Share of the labels found (NaN without labels)."""
        return _ratio(self.found, self.labels)

    @property
    def f1(self) -> float:
        """Harmonic mean of precision and recall (0 when both are 0, NaN when either is undefined)."""
        return _f1(self.precision, self.recall)

    @property
    def f1_one_to_one(self) -> float:
        """F1 of the one-to-one matching."""
        return _f1(_ratio(self.matched, self.detections), _ratio(self.matched, self.labels))

    def as_dict(self) -> dict[str, float | int]:
        """JSON-ready figures."""
        return {
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
            "precision_one_to_one": _ratio(self.matched, self.detections),
            "recall_one_to_one": _ratio(self.matched, self.labels),
            "f1_one_to_one": self.f1_one_to_one,
            "detections": self.detections,
            "at_label": self.at_label,
            "labels": self.labels,
            "found": self.found,
            "matched": self.matched,
            "radius_m": self.radius_m,
        }


def _ratio(a: int, b: int) -> float:
    return a / b if b else math.nan


def _f1(p: float, r: float) -> float:
    if math.isnan(p) or math.isnan(r):
        return math.nan
    return 2.0 * p * r / (p + r) if p + r > 0 else 0.0


def _points(value: ArrayLike, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.size == 0:
        return np.zeros((0, 2))
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2), got {a.shape}")
    return a


def score_points(frames: Iterable[tuple[ArrayLike, ArrayLike]], radius_m: float = 0.15) -> PointScores:
    """Score detections ``(D, 2)`` against labels ``(L, 2)`` frame by frame (same frame, m).

    Give every labelled frame, also one whose label lists no position (its detections are
    all wrong); frames that were never labelled must be left out.
    """
    if not radius_m > 0.0:
        raise ValueError(f"radius_m must be > 0, got {radius_m}")
    n_det = n_at = n_lab = n_found = n_matched = 0
    for detections, labels in frames:
        d = _points(detections, "detections")
        g = _points(labels, "labels")
        n_det += d.shape[0]
        n_lab += g.shape[0]
        if d.shape[0] and g.shape[0]:
            dist = np.hypot(d[:, None, 0] - g[None, :, 0], d[:, None, 1] - g[None, :, 1])
            near = dist <= radius_m
            n_at += int(near.any(axis=1).sum())
            n_found += int(near.any(axis=0).sum())
            free_d = np.ones(d.shape[0], dtype=bool)
            free_g = np.ones(g.shape[0], dtype=bool)
            for k in np.argsort(dist, axis=None, kind="stable"):
                i, j = divmod(int(k), g.shape[0])
                if dist[i, j] > radius_m:
                    break
                if free_d[i] and free_g[j]:
                    free_d[i] = free_g[j] = False
                    n_matched += 1
    return PointScores(n_det, n_at, n_lab, n_found, n_matched, radius_m)
