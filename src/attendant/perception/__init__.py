"""Perception: leg and person detection from 2D laser scans (the paper's Sec. III-A).

``LegDetector.detect(scan)`` -> legs (scanner frame); ``PeopleDetector.detect(scans)`` ->
people (robot base frame, legs paired, body yaw modulo pi from the waist torso contour);
``load_default_detector()`` loads the leg classifier shipped with the package.
"""

from attendant.perception.classifier import RbfSvmLegClassifier, TreeEnsembleLegClassifier
from attendant.perception.detector import (
    LegDetector,
    LegDetectorConfig,
    PeopleDetector,
    PeopleDetectorConfig,
    load_default_detector,
    load_detector,
)
from attendant.perception.features import FEATURE_NAMES, CandidateConfig
from attendant.perception.segmentation import SegmentationConfig
from attendant.perception.torso import TorsoModelConfig, fit_torso, fit_torsos

__all__ = [
    "FEATURE_NAMES",
    "CandidateConfig",
    "LegDetector",
    "LegDetectorConfig",
    "PeopleDetector",
    "PeopleDetectorConfig",
    "RbfSvmLegClassifier",
    "SegmentationConfig",
    "TorsoModelConfig",
    "TreeEnsembleLegClassifier",
    "fit_torso",
    "fit_torsos",
    "load_default_detector",
    "load_detector",
]
