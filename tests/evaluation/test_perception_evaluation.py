"""Cluster-level scores: counts, prior-independent rates and F1 at leg_tracker's test balance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.evaluation.perception.scores import (
    LEG_TRACKER_NEGATIVE_SUBSAMPLING,
    best_f1_threshold,
    scores_from_counts,
    scores_from_predictions,
)


def test_scores_count_hits_misses_and_false_alarms() -> None:
    truth = np.array([True, True, True, False, False, False, False, False])
    predicted = np.array([True, True, False, True, False, False, False, False])
    s = scores_from_predictions(truth, predicted)
    assert (s.true_positives, s.false_positives, s.false_negatives, s.negatives) == (2, 1, 1, 5)
    assert s.precision == pytest.approx(2 / 3)
    assert s.recall == pytest.approx(2 / 3)
    assert s.false_positive_rate == pytest.approx(1 / 5)


def test_f1_at_leg_tracker_balance_counts_each_false_positive_once_in_fifty() -> None:
    # 10 legs, 8 found; 1000 non-legs, 50 called legs. With one in 50 non-legs kept, 1 false positive.
    truth = np.r_[np.ones(10, dtype=bool), np.zeros(1000, dtype=bool)]
    predicted = np.r_[np.arange(10) < 8, np.arange(1000) < 50]
    s = scores_from_predictions(truth, predicted)
    assert s.f1 == pytest.approx(2 * 8 / (2 * 8 + 50 + 2))
    assert s.f1_negatives_weighted(1.0) == pytest.approx(s.f1)
    expected = 2 * 8 / (2 * 8 + 1 + 2)
    assert s.f1_negatives_weighted(1.0 / LEG_TRACKER_NEGATIVE_SUBSAMPLING) == pytest.approx(expected)
    assert s.as_dict()["f1_negatives_1_in_50"] == pytest.approx(expected)
    # With no false positives the balance does not matter.
    clean = scores_from_predictions(truth, np.r_[np.arange(10) < 8, np.zeros(1000, dtype=bool)])
    assert clean.f1_negatives_weighted(0.02) == pytest.approx(clean.f1)


def test_pooled_scores_sum_the_counts() -> None:
    a = scores_from_predictions(np.array([True, False]), np.array([True, True]))
    b = scores_from_predictions(np.array([True, False, False]), np.array([False, False, False]))
    pooled = scores_from_counts([a, b])
    assert (pooled.true_positives, pooled.false_positives, pooled.false_negatives) == (1, 1, 1)
    assert pooled.clusters == 5 and pooled.negatives == 3


def test_best_threshold_separates_separable_scores() -> None:
    p = np.array([0.9, 0.8, 0.3, 0.2, 0.1])
    truth = np.array([True, True, False, False, False])
    assert 0.3 < best_f1_threshold(p, truth) <= 0.8


def test_points_are_scored_within_the_radius_frame_by_frame() -> None:
    from attendant.evaluation.perception.scores import score_points

    frames = [
        (np.array([[1.0, 0.0], [1.0, 0.1], [5.0, 5.0]]), np.array([[1.0, 0.05]])),  # two at the label, one astray
        (np.zeros((0, 2)), np.array([[2.0, 0.0]])),  # a label missed
    ]
    s = score_points(frames, 0.1)
    assert (s.detections, s.at_label, s.labels, s.found) == (3, 2, 2, 1)
    assert s.precision == pytest.approx(2 / 3) and s.recall == 0.5
    assert s.f1 == pytest.approx(2 * (2 / 3) * 0.5 / (2 / 3 + 0.5))
    # one to one, the second detection at the label is a false positive
    assert s.matched == 1
    assert s.as_dict()["precision_one_to_one"] == pytest.approx(1 / 3)
    assert s.f1_one_to_one == pytest.approx(2 * (1 / 3) * 0.5 / (1 / 3 + 0.5))
    assert math.isnan(score_points([(np.zeros((0, 2)), np.array([[0.0, 0.0]]))]).precision)
    # a labelled frame without legs: its detection is wrong
    empty = score_points([(np.array([[1.0, 1.0]]), np.zeros((0, 2)))])
    assert (empty.detections, empty.at_label, empty.precision) == (1, 0, 0.0)
    with pytest.raises(ValueError, match="radius_m"):
        score_points(frames, 0.0)
    with pytest.raises(ValueError, match=r"detections must have shape \(n, 2\)"):
        score_points([(np.zeros((3, 4)), np.zeros((1, 2)))])
