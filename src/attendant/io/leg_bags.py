"""The labelled leg_tracker-style bags as clusters for training and scoring the leg detector.

``LEG_BAGS`` is the :class:`attendant.evaluation.perception.training.LabelledBags` that reads
them from disk: the positive bags' clusters near the ``/leg_cluster_positions`` labels are
legs, every cluster of a bag without people a non-leg.
"""

from __future__ import annotations

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig, label_scans
from attendant.evaluation.perception.training import LABEL_TOPIC, BagPart, bag_part_range
from attendant.io.bags import bag_topics, read_labelled_scans, read_scans
from attendant.types import FloatArray, LaserScan


def _scan_topics(path: str) -> list[str]:
    return [t for t, ty in sorted(bag_topics(path).items()) if ty.endswith("LaserScan")]


def positive_bag_clusters(part: BagPart, labelling: LabellingConfig) -> ClusterSet:
    """Clusters of the labelled scans of a leg_tracker positive bag (legs + unlabelled)."""
    sets = []
    for topic in _scan_topics(part.path):
        scans = list(read_labelled_scans(part.path, topic, LABEL_TOPIC))
        chosen = [(scans[i].scan, scans[i].labels_xy_m) for i in bag_part_range(scans, part)]
        sets.append(label_scans(chosen, labelling.segmentation, labelling.candidates, labelling.match_radius_m))
    return ClusterSet.concatenate(sets)


def negative_bag_clusters(part: BagPart, labelling: LabellingConfig) -> ClusterSet:
    """Clusters of every scan topic of a bag with no people in it (all non-legs)."""
    sets = []
    for topic in _scan_topics(part.path):
        scans = list(read_scans(part.path, topic))
        chosen: list[tuple[LaserScan, FloatArray | None]] = [(scans[i], None) for i in bag_part_range(scans, part)]
        sets.append(label_scans(chosen, labelling.segmentation, labelling.candidates, labelling.match_radius_m))
    return ClusterSet.concatenate(sets)


class _LegBags:
    """Reads the bags named by each :class:`BagPart` (see the module docstring)."""

    def positive(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        return positive_bag_clusters(part, labelling)

    def negative(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        return negative_bag_clusters(part, labelling)


LEG_BAGS = _LegBags()
