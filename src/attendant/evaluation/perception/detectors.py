"""The leg and people detectors the perception commands run: a model file (or the shipped one), a threshold."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Literal

from attendant.perception import LegDetectorConfig, PeopleDetector, PeopleDetectorConfig, load_detector
from attendant.perception.detector import LegDetector, load_default_detector
from attendant.types import Detection, LaserScan

DetectionLevel = Literal["legs", "people"]
"""What :func:`scan_detector` reports: single legs, or people (paired legs, torso yaw)."""


def leg_detector(model: Path | None, threshold: float | None) -> LegDetector:
    """The leg detector of the classifier saved at ``model`` (``None``: the shipped one).

    ``threshold``: the leg probability a cluster needs (``None``: the model's own; else
    ``ValueError`` outside [0, 1]).
    """
    det = load_default_detector() if model is None else load_detector(model)
    if threshold is not None:
        det = type(det)(det.classifier, LegDetectorConfig(threshold=threshold))
    return det


def people_detector(legs: LegDetector) -> PeopleDetector:
    """The people detector pairing the legs of ``legs`` (its leg settings, default people settings)."""
    return PeopleDetector(legs, PeopleDetectorConfig(legs=legs.config))


def scan_detector(legs: LegDetector, level: DetectionLevel) -> Callable[[LaserScan], Sequence[Detection]]:
    """``detect(scan) -> detections`` (scan frame) at ``level``: the legs of ``legs``, or the people they make."""
    if level == "legs":
        return legs.detect
    people = people_detector(legs)
    return lambda scan: people.detect([scan])
