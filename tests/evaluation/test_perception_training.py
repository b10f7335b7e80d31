"""Training data: calibration folds by recording, leave-one-bag-out argument checks."""

from __future__ import annotations

import numpy as np
import pytest

from attendant.evaluation.perception.dataset import LEG, NOT_LEG, UNLABELLED, ClusterSet
from attendant.evaluation.perception.training import (
    DEFAULT_FEATURES,
    BagPart,
    ClassifierChoice,
    TrainingConfig,
    TreeShape,
    assemble_training_data,
    contiguous_folds,
    fit_classifier,
    leave_one_bag_out,
)
from attendant.io.leg_bags import LEG_BAGS
from attendant.perception.classifier import TreeEnsembleLegClassifier
from attendant.perception.features import FEATURE_NAMES


def clusters(labels: list[int], scans: list[int]) -> ClusterSet:
    n = len(labels)
    return ClusterSet(
        np.arange(n * len(FEATURE_NAMES), dtype=np.float64).reshape(n, -1),
        np.array(labels, dtype=np.int64),
        np.array(scans, dtype=np.int64),
        np.ones(n, dtype=bool),
    )


def test_contiguous_folds_cut_a_recording_into_runs() -> None:
    scans = np.array([0, 0, 1, 2, 3, 4, 5, 5, 6, 7, 8])
    folds = contiguous_folds(scans, 3)
    assert folds.tolist() == [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2]
    assert contiguous_folds(np.zeros(0, dtype=np.int64), 3).shape == (0,)


def test_each_positive_bag_is_one_calibration_fold() -> None:
    bags = [clusters([LEG, UNLABELLED, NOT_LEG], [0, 0, 1]) for _ in range(4)]
    negative = clusters([NOT_LEG] * 6, [0, 1, 2, 3, 4, 5])
    data = assemble_training_data(bags, [negative], None, unlabelled_as_negative=False)
    # Unlabelled clusters are left out: 2 rows per positive bag (bag j -> fold j mod 3),
    # then the negative bag in 3 runs of its 6 scans.
    assert data.folds.tolist() == [0, 0, 1, 1, 2, 2, 0, 0, 0, 0, 1, 1, 2, 2]
    assert data.labels.tolist() == [1, 0] * 4 + [0] * 6
    assert data.is_real.all()
    assert data.counts == {"real_legs": 4, "real_non_legs": 10}
    one = assemble_training_data(bags[:1], [negative], None, unlabelled_as_negative=True)
    # One positive bag: it is cut into runs of scans as well (scans 0, 0, 1 of 2).
    assert one.folds.tolist() == [0, 0, 1, 0, 0, 1, 1, 2, 2]


def test_default_features_leave_out_the_range_dependent_ones() -> None:
    assert set(DEFAULT_FEATURES) <= set(FEATURE_NAMES)
    assert {"points", "distance_m", "mean_curvature_1pm"}.isdisjoint(DEFAULT_FEATURES)
    assert {"beam_arc_m", "spacing_ratio", "centre_behind_ratio", "neighbour_distance_m"} <= set(DEFAULT_FEATURES)


def test_leave_one_bag_out_needs_two_bags_and_a_fraction() -> None:
    with pytest.raises(ValueError, match="two positive bags"):
        leave_one_bag_out([BagPart("a.bag")], BagPart("n.bag"), 0.7, TrainingConfig(), LEG_BAGS)
    with pytest.raises(ValueError, match="train_fraction"):
        leave_one_bag_out([BagPart("a.bag"), BagPart("b.bag")], BagPart("n.bag"), 1.0, TrainingConfig(), LEG_BAGS)


def test_tree_shape_reaches_the_classifier() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(300, len(FEATURE_NAMES)))
    y = (np.hypot(x[:, 0], x[:, 1]) < 1.0).astype(np.int64)
    choice = ClassifierChoice(features=FEATURE_NAMES[:2], trees=TreeShape(trees=20, depth=None, leaves=10))
    clf = fit_classifier(choice, x, y)
    assert isinstance(clf, TreeEnsembleLegClassifier)
    assert clf.tree_feature_.shape == (20, clf.tree_left_.shape[1])
    assert clf.tree_left_.shape[1] <= 19  # at most 10 leaves: 19 nodes
    assert clf.depth_ > 3
    with pytest.raises(ValueError, match="limit the trees"):
        TreeShape(depth=None, leaves=None)
    with pytest.raises(ValueError, match="trees must be"):
        TreeShape(trees=0)


def test_the_commands_tree_defaults_are_the_training_defaults() -> None:
    # the CLI keeps its own copy (it must not import the training code to build its parser)
    from attendant.commands import detect
    from attendant.evaluation.perception.training import TreeShape
    from attendant.perception.classifier import TreeEnsembleLegClassifier

    shape = TreeShape()
    assert (
        shape.trees,
        shape.depth,
        shape.leaves,
    ) == (detect.DEFAULT_TREES, detect.DEFAULT_TREE_DEPTH, detect.DEFAULT_TREE_LEAVES)
    clf = TreeEnsembleLegClassifier(("a",), ("a",))
    assert (clf.trees, clf.depth, clf.leaves) == (shape.trees, shape.depth, shape.leaves)
