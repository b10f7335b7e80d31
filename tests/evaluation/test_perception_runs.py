"""The perception commands' runs: detectors from a model, scores on labelled data, training runs, simulated figures."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.detectors import leg_detector, people_detector, scan_detector
from attendant.evaluation.perception.labelled_scores import score_detections_at_labels, score_labelled_bags
from attendant.evaluation.perception.scores import DetectionScores, evaluate_clusters
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_clusters
from attendant.evaluation.perception.simulated import bench_scan, orientation_scores, perception_bench
from attendant.evaluation.perception.training import (
    BagPart,
    ClassifierChoice,
    FoldScores,
    TrainingConfig,
    TreeShape,
    train_leg_classifier,
)
from attendant.evaluation.perception.training_runs import (
    lobo_bags,
    lobo_figures,
    model_metadata,
    training_bags,
    training_summary,
)
from attendant.perception.detector import LegDetector, default_model_path
from attendant.types import DetectionKind, FloatArray


@pytest.fixture(scope="module")
def shipped() -> LegDetector:
    if not default_model_path().exists():
        pytest.skip(f"no shipped leg model at {default_model_path()}")
    return leg_detector(None, None)


def test_a_threshold_replaces_the_models_own(shipped: LegDetector) -> None:
    assert leg_detector(default_model_path(), None).config.threshold == shipped.config.threshold
    assert leg_detector(None, 0.3).config.threshold == 0.3
    with pytest.raises(ValueError, match="threshold"):
        leg_detector(None, 1.5)


def test_the_scan_detector_reports_legs_or_people(shipped: LegDetector) -> None:
    scan = bench_scan()
    legs = scan_detector(shipped, "legs")(scan)
    people = scan_detector(shipped, "people")(scan)
    assert legs and all(d.kind is DetectionKind.LEG for d in legs)
    assert people and all(d.kind is DetectionKind.PERSON for d in people)
    assert len(people) == len(people_detector(shipped).detect([scan]))


@dataclass(frozen=True)
class _Labels:
    stamp_ns: int
    labelled: bool
    labels_xy_m: FloatArray


def test_detections_are_scored_on_the_labelled_scans_only() -> None:
    scans = [
        _Labels(1, True, np.array([[1.0, 0.0], [2.0, 0.0]])),
        _Labels(2, False, np.array([[5.0, 5.0]])),  # never labelled: left out
        _Labels(3, True, np.zeros((0, 2))),  # labelled with no legs: its detections are wrong
    ]
    detections = {1: [(1.05, 0.0)], 2: [(5.0, 5.0)], 3: [(0.0, 0.0)], 9: [(0.0, 0.0)]}
    match = score_detections_at_labels(detections, scans, 0.15)
    assert match.labelled_scans == 2 and match.matched_stamps == 2
    assert (match.points.detections, match.points.at_label, match.points.labels, match.points.found) == (2, 1, 2, 1)
    out = match.as_dict()
    assert out["labelled_scans"] == 2 and out["radius_m"] == 0.15 and out["precision"] == 0.5
    other = score_detections_at_labels({7: [(1.0, 0.0)]}, scans, 0.15)
    assert other.matched_stamps == 0 and other.labelled_scans == 2 and other.points.detections == 0


class _SimulatedBags:
    """Simulated clusters standing in for the bags (one set per part)."""

    def __init__(self, clusters: ClusterSet) -> None:
        self.clusters = clusters
        self.read: list[tuple[str, str]] = []

    def positive(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        self.read.append(("positive", part.path))
        return self.clusters

    def negative(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        self.read.append(("negative", part.path))
        return self.clusters


def test_labelled_bags_are_scored_with_the_detectors_threshold(shipped: LegDetector) -> None:
    labelling = LabellingConfig(shipped.config.segmentation, shipped.config.candidates)
    clusters = simulated_clusters(SimDataConfig(scans=20), labelling)
    bags = _SimulatedBags(clusters)
    out = score_labelled_bags(shipped, [BagPart("p.bag")], [BagPart("n.bag")], False, bags)
    assert bags.read == [("positive", "p.bag"), ("negative", "n.bag")]
    both = ClusterSet.concatenate([clusters, clusters])
    expected = evaluate_clusters(shipped.classifier, both, shipped.config.threshold, False).as_dict()
    assert out == {**expected, "threshold": shipped.config.threshold, "missed_labels": both.missed_labels}


def test_the_default_bags_are_the_leg_tracker_recordings(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ATTENDANT_DATA", "/data")
    positive, negative = training_bags(True, None, None)
    assert positive == [f"/data/leg_tracker/positive_{i}_extracted.bag" for i in (1, 2, 3)]
    assert negative == ["/data/leg_tracker/negative_2.bag@0:0.7"]
    assert training_bags(True, ["a.bag"], ["b.bag@0:0.5"]) == (["a.bag"], ["b.bag@0:0.5"])
    assert training_bags(False, ["a.bag"], None) == ([], [])
    pos, neg = lobo_bags(None, None)
    assert pos == [f"/data/leg_tracker/positive_{i}_extracted.bag" for i in (1, 2, 3, 4)]
    assert neg == "/data/leg_tracker/negative_2.bag"
    assert lobo_bags(["x.bag", "y.bag"], "z.bag") == (["x.bag", "y.bag"], "z.bag")


def test_a_trained_model_records_its_training(tmp_path: Path) -> None:
    config = TrainingConfig(
        sim=SimDataConfig(scans=60, seed=1), choice=ClassifierChoice(trees=TreeShape(5, 3, None)), seed=1
    )
    result = train_leg_classifier(config, _SimulatedBags(ClusterSet.concatenate([])))
    meta = model_metadata(config, result, ["/d/positive_1.bag"], ["/d/negative_2.bag@0:0.7"])
    assert meta == {
        "threshold": result.threshold,
        "counts": result.counts,
        "positive": ["positive_1.bag"],
        "negative": ["negative_2.bag@0:0.7"],
        "sim_scans": 60,
        "trees": {"trees": 5, "depth": 3, "leaves": None},
        "unlabelled_as_negative": True,
        "seed": 1,
    }
    summary = training_summary(tmp_path / "m.npz", result)
    assert summary["out"] == str(tmp_path / "m.npz") and summary["kind"] == "boosted_trees"
    assert summary["threshold"] == result.threshold and summary["sim_legs"] == result.counts["sim_legs"]


def test_leave_one_bag_out_figures() -> None:
    a = DetectionScores(0.5, 0.5, 0.5, 100, 10, 10, 10)
    b = DetectionScores(1.0, 0.5, 2 / 3, 50, 10, 0, 10)
    folds = [FoldScores("p1.bag", 0.4, a, a), FoldScores("p2.bag", 0.6, b, a)]
    out = lobo_figures(folds)
    assert [f["held_out"] for f in out["folds"]] == ["p1.bag", "p2.bag"]
    assert out["folds"][1]["threshold"] == 0.6 and out["folds"][1]["f1_all_clusters"] == 0.5
    assert out["f1_mean"] == pytest.approx((0.5 + 2 / 3) / 2)
    assert out["f1_pooled"] == pytest.approx(2 * (2 / 3) * 0.5 / (2 / 3 + 0.5))
    assert out["f1_all_clusters_mean"] == 0.5


def test_the_simulated_figures(shipped: LegDetector) -> None:
    scan = bench_scan()
    assert scan.num_beams == 1081
    out = perception_bench(shipped, 2)
    assert out["scan"] == f"simulated {scan.frame_id}, 1081 beams" and out["perception_ms_median"] > 0
    scores = orientation_scores(shipped, 30, 3)
    assert scores.people > 0 and scores.detected <= scores.people
    assert math.isnan(scores.median_error_deg) or 0.0 <= scores.median_error_deg <= 90.0
