"""What the leg learners share: feature columns, the sigmoid, Platt scaling and the calibration folds."""

from __future__ import annotations

import numpy as np
import pytest

from attendant.perception import boosted_trees, classifier, classifier_common, rbf_svm
from attendant.perception.classifier_common import (
    calibration_splitter,
    feature_columns,
    fit_platt,
    select_columns,
    sigmoid,
)


def test_feature_columns_are_found_by_name_and_selected_as_float64() -> None:
    columns = feature_columns(("a", "b", "c", "d"), ("c", "a"))
    assert columns.tolist() == [2, 0] and columns.dtype == np.int64
    x = np.arange(8, dtype=np.float64).reshape(2, 4)
    picked = select_columns(x, columns)
    assert picked.dtype == np.float64 and picked.tolist() == [[2.0, 0.0], [6.0, 4.0]]
    with pytest.raises(ValueError):
        feature_columns(("a", "b"), ("z",))


def test_sigmoid_is_the_logistic_function_without_overflow() -> None:
    z = np.array([-3.0, 0.0, 0.5, 4.0])
    np.testing.assert_allclose(sigmoid(z), 1.0 / (1.0 + np.exp(-z)), rtol=1e-12)
    with np.errstate(over="raise"):
        assert sigmoid(np.array([-1000.0, 1000.0])).tolist() == [0.0, 1.0]


def test_platt_scaling_recovers_a_known_sigmoid_and_weights_the_negatives() -> None:
    rng = np.random.default_rng(1)
    f = rng.normal(scale=2.0, size=20000)
    labels = (rng.random(f.size) < sigmoid(1.5 * f - 0.5)).astype(np.int64)
    a, b = fit_platt(f, labels)
    assert a == pytest.approx(-1.5, abs=0.1) and b == pytest.approx(0.5, abs=0.1)
    _, b_weighted = fit_platt(f, labels, negative_weight=10.0)
    assert b_weighted > b  # more weight on non-legs: lower leg probability everywhere


def test_calibration_folds_are_the_given_ones_or_stratified_random() -> None:
    labels = np.array([0, 1] * 6, dtype=np.int64)
    folds = np.repeat(np.arange(3), 4).astype(np.int64)
    given = [test.tolist() for _, test in calibration_splitter(5, 0, folds).split(labels, labels)]
    assert given == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]
    random = list(calibration_splitter(3, 0, None).split(labels.reshape(-1, 1), labels))
    assert len(random) == 3
    for _, test in random:
        assert labels[test].sum() == 2 and len(test) == 4


def test_the_classifier_module_still_exports_every_part() -> None:
    for name in classifier.__all__:
        assert hasattr(classifier, name)
    assert classifier.RbfSvmLegClassifier is rbf_svm.RbfSvmLegClassifier
    assert classifier.TreeEnsembleLegClassifier is boosted_trees.TreeEnsembleLegClassifier
    assert classifier.check_tree_shape is boosted_trees.check_tree_shape
    assert classifier.fit_platt is classifier_common.fit_platt
    assert classifier.calibration_splitter is classifier_common.calibration_splitter
