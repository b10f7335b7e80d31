"""Timing of the per-scan perception work (segmentation + features + classification).

Benchmarks may read the wall clock; algorithms never do.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from attendant.perception.detector import LegDetector
from attendant.perception.features import candidate_clusters, cluster_features
from attendant.perception.segmentation import segment_scan
from attendant.types import LaserScan


@dataclass(frozen=True)
class PerceptionTiming:
    """Wall-clock milliseconds per scan: whole ``LegDetector.detect`` (median, p95) and per stage (medians)."""

    perception_ms_median: float
    perception_ms_p95: float
    segmentation_ms_median: float
    features_ms_median: float
    classification_ms_median: float
    beams: int
    clusters: int
    candidates: int
    legs: int

    def as_dict(self) -> dict[str, float | int]:
        """The timing as a JSON-ready dict."""
        return dict(self.__dict__)


def _median_ms(samples: list[float]) -> float:
    return float(np.median(samples) * 1e3)


def time_perception(detector: LegDetector, scan: LaserScan, repeats: int) -> PerceptionTiming:
    """Time ``detector`` on ``scan`` ``repeats`` times (after a warm-up), whole and by stage."""
    cfg = detector.config
    for _ in range(10):
        detector.detect(scan)
    whole: list[float] = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        detector.detect(scan)
        whole.append(time.perf_counter() - t0)
    seg_t: list[float] = []
    feat_t: list[float] = []
    clf_t: list[float] = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        seg = segment_scan(scan, cfg.segmentation)
        t1 = time.perf_counter()
        index = candidate_clusters(seg, cfg.candidates)
        feats = cluster_features(seg, index, detector.classifier.feature_names_)
        t2 = time.perf_counter()
        detector.classifier.leg_probability(feats.values)
        t3 = time.perf_counter()
        seg_t.append(t1 - t0)
        feat_t.append(t2 - t1)
        clf_t.append(t3 - t2)
    return PerceptionTiming(
        perception_ms_median=_median_ms(whole),
        perception_ms_p95=float(np.quantile(whole, 0.95) * 1e3),
        segmentation_ms_median=_median_ms(seg_t),
        features_ms_median=_median_ms(feat_t),
        classification_ms_median=_median_ms(clf_t),
        beams=scan.num_beams,
        clusters=seg.num_clusters,
        candidates=int(index.shape[0]),
        legs=len(detector.detect(scan)),
    )
