"""The leg detector scored on labelled real recordings (``attendant eval detection`` and ``eval detections-csv``).

:func:`score_labelled_bags` scores the classifier cluster by cluster on leg_tracker-style
bags read through a :class:`~attendant.evaluation.perception.training.LabelledBags`
(``attendant.io.leg_bags.LEG_BAGS`` reads them from disk);
:func:`score_detections_at_labels` scores detections (as ``attendant detect`` writes
them) against the labelled leg positions of the bag's scans.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.scores import PointScores, evaluate_clusters, score_points
from attendant.evaluation.perception.training import BagPart, LabelledBags
from attendant.perception.detector import LegDetector
from attendant.types import FloatArray


def score_labelled_bags(
    detector: LegDetector,
    positive: Sequence[BagPart],
    negative: Sequence[BagPart],
    unlabelled_as_negative: bool,
    bags: LabelledBags,
) -> dict[str, Any]:
    """Cluster-level scores of ``detector``'s classifier at its threshold on labelled bags.

    The clusters are cut as the detector cuts them; those of the positive bags near a
    label are legs, the others unlabelled (left out, or non-legs with
    ``unlabelled_as_negative``); every cluster of the negative bags is a non-leg. Returns
    the JSON-ready :class:`~attendant.evaluation.perception.scores.DetectionScores`, the
    ``threshold`` and ``missed_labels`` (labels no cluster was near).
    """
    labelling = LabellingConfig(detector.config.segmentation, detector.config.candidates)
    sets = [bags.positive(p, labelling) for p in positive]
    sets += [bags.negative(p, labelling) for p in negative]
    data = ClusterSet.concatenate(sets)
    scores = evaluate_clusters(detector.classifier, data, detector.config.threshold, unlabelled_as_negative)
    return {**scores.as_dict(), "threshold": detector.config.threshold, "missed_labels": data.missed_labels}


class LabelledScanLabels(Protocol):
    """One scan's labels (``attendant.io.bags.LabelledScan`` is one)."""

    @property
    def stamp_ns(self) -> int:
        """The scan's header stamp (ns)."""
        ...

    @property
    def labelled(self) -> bool:
        """Whether a label message came for the scan (it may list no position: no legs)."""
        ...

    @property
    def labels_xy_m(self) -> FloatArray:
        """The labelled leg positions ``(N, 2)`` (scanner frame, m)."""
        ...


@dataclass(frozen=True)
class LabelMatch:
    """Detections against a bag's labels.

    Attributes:
        points: the scores over the labelled scans.
        labelled_scans: the scans with a label message.
        matched_stamps: the labelled scans whose stamp the detections hold (none: the
            detections are likely of another bag or topic).
    """

    points: PointScores
    labelled_scans: int
    matched_stamps: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures: the point scores and ``labelled_scans``."""
        return {**self.points.as_dict(), "labelled_scans": self.labelled_scans}


def score_detections_at_labels(
    detections: Mapping[int, Sequence[tuple[float, float]]],
    scans: Iterable[LabelledScanLabels],
    radius_m: float,
) -> LabelMatch:
    """Score ``detections`` (``(x_m, y_m)`` by scan stamp, ns) against the labels of ``scans`` within ``radius_m`` (m).

    Only labelled scans are scored (a label listing no legs counts: its detections are
    all wrong); see :func:`~attendant.evaluation.perception.scores.score_points`.
    """
    frames = []
    stamps: set[int] = set()
    for scan in scans:
        if not scan.labelled:
            continue
        frames.append((detections.get(scan.stamp_ns, []), scan.labels_xy_m))
        stamps.add(scan.stamp_ns)
    return LabelMatch(score_points(frames, radius_m), len(frames), len(stamps & detections.keys()))
