"""CLEAR-MOT multi-object tracking metrics (Bernardin and Stiefelhagen 2008), as Leigh et al. use them.

Per annotated frame, with a match threshold ``threshold_m`` (0.75 m):

1. A ground-truth person keeps last frame's correspondence when that hypothesis (track)
   is present and still within the threshold.
2. The remaining people and tracks are matched by the Hungarian method on distance,
   pairs farther than the threshold excluded.
3. A person matched to a track other than the one it last corresponded to is an ID switch.
4. Unmatched people are misses; unmatched tracks are false positives (unless ignored).

``MOTA = 1 - (id_switches + misses + false_positives) / ground_truth`` (a fraction) and
``MOTP`` is the mean distance of the matches (m). ``valid`` counts the matches.

The leg_tracker benchmark (``clear_mot.py`` of Leigh et al.'s ``leg_tracker_benchmarks``)
scores only annotations and tracks within a bearing window of the scanner frame
(``constrain_to_specific_angle``; -80 to 12 deg for general_tracking_moving), and counts
tracks as false positives in every scan, annotated or not: :func:`in_bearing_window`
and scoring unannotated scans as frames with no ground truth reproduce that.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

Position = tuple[float, float]


def in_bearing_window(xy_m: Position, min_rad: float, max_rad: float) -> bool:
    """Whether the bearing ``atan2(y, x)`` of a point (scanner frame) lies in ``[min_rad, max_rad]``."""
    return min_rad <= math.atan2(xy_m[1], xy_m[0]) <= max_rad


@dataclass(frozen=True)
class ClearMotResult:
    """CLEAR-MOT totals over the frames scored.

    ``mota`` is a fraction (0.102 is 10.2 %); ``motp_m`` is ``nan`` without any match.
    """

    frames: int
    ground_truth: int
    valid: int
    id_switches: int
    misses: int
    false_positives: int
    mota: float
    motp_m: float


class ClearMot:
    """Accumulates CLEAR-MOT over frames given in time order.

    Args:
        threshold_m: largest distance of a match (m).
        ignore_false_positives: do not count unmatched tracks (sparse annotations).
    """

    def __init__(self, threshold_m: float = 0.75, ignore_false_positives: bool = False) -> None:
        if not (threshold_m > 0.0 and math.isfinite(threshold_m)):
            raise ValueError(f"threshold_m must be positive and finite, got {threshold_m}")
        self.threshold_m = threshold_m
        self.ignore_false_positives = ignore_false_positives
        self._last_match: dict[int, int] = {}
        self._frames = 0
        self._gt = 0
        self._valid = 0
        self._switches = 0
        self._misses = 0
        self._fp = 0
        self._distance_sum = 0.0

    def add_frame(self, ground_truth: Mapping[int, Position], hypotheses: Mapping[int, Position]) -> None:
        """Score one frame: ``{person_id: (x, y)}`` against ``{track_id: (x, y)}`` (same frame, m)."""
        thr = self.threshold_m
        matches: dict[int, int] = {}
        taken: set[int] = set()
        for g, (gx, gy) in ground_truth.items():
            h = self._last_match.get(g)
            if h is None or h in taken or h not in hypotheses:
                continue
            hx, hy = hypotheses[h]
            if math.hypot(hx - gx, hy - gy) <= thr:
                matches[g] = h
                taken.add(h)
        free_g = [g for g in ground_truth if g not in matches]
        free_h = [h for h in hypotheses if h not in taken]
        if free_g and free_h:
            gxy = np.array([ground_truth[g] for g in free_g], dtype=np.float64)
            hxy = np.array([hypotheses[h] for h in free_h], dtype=np.float64)
            d = np.hypot(gxy[:, None, 0] - hxy[None, :, 0], gxy[:, None, 1] - hxy[None, :, 1])
            rows, cols = linear_sum_assignment(np.where(d <= thr, d, 1e9))
            for r, c in zip(rows, cols, strict=True):
                if d[r, c] <= thr:
                    g, h = free_g[int(r)], free_h[int(c)]
                    if g in self._last_match and self._last_match[g] != h:
                        self._switches += 1
                    matches[g] = h
        for g, h in matches.items():
            gx, gy = ground_truth[g]
            hx, hy = hypotheses[h]
            self._distance_sum += math.hypot(hx - gx, hy - gy)
            self._last_match[g] = h
        self._frames += 1
        self._gt += len(ground_truth)
        self._valid += len(matches)
        self._misses += len(ground_truth) - len(matches)
        if not self.ignore_false_positives:
            self._fp += len(hypotheses) - len(matches)

    def result(self) -> ClearMotResult:
        """The totals so far."""
        errors = self._switches + self._misses + self._fp
        return ClearMotResult(
            frames=self._frames,
            ground_truth=self._gt,
            valid=self._valid,
            id_switches=self._switches,
            misses=self._misses,
            false_positives=self._fp,
            mota=1.0 - errors / self._gt if self._gt else math.nan,
            motp_m=self._distance_sum / self._valid if self._valid else math.nan,
        )
