"""What the two leg learners share: their feature columns and the calibration of their outputs.

A learner uses some of the feature columns the code computes (its ``feature_names``
among ``all_feature_names``): :func:`feature_columns` finds them, :func:`select_columns`
takes them. Its raw decision values are mapped to a leg probability by a sigmoid
(:func:`sigmoid`) fitted by Platt scaling (:func:`fit_platt`) on decision values held out
by the cross-validation of :func:`calibration_splitter`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray


def sigmoid(z: FloatArray) -> FloatArray:
    """The logistic function ``1 / (1 + exp(-z))``, elementwise (same shape as ``z``; no overflow)."""
    return np.asarray(0.5 * (1.0 + np.tanh(0.5 * z)), dtype=np.float64)


def fit_platt(decision: FloatArray, labels: NDArray[np.int64], negative_weight: float = 1.0) -> tuple[float, float]:
    """Platt scaling: ``(A, B)`` such that ``P(leg | f) = 1 / (1 + exp(A f + B))``.

    Fitted by regularised logistic regression on decision values ``(n,)`` and 0/1 labels;
    each non-leg counts ``negative_weight`` times (to undo a subsampling of non-legs, so
    that the probabilities refer to the class frequencies of the full data).
    """
    from sklearn.linear_model import LogisticRegression

    lr = LogisticRegression(C=1e4)
    lr.fit(decision.reshape(-1, 1), labels, sample_weight=np.where(labels == 1, 1.0, negative_weight))
    return -float(lr.coef_[0, 0]), -float(lr.intercept_[0])


def calibration_splitter(n_folds: int, seed: int, folds: NDArray[np.int64] | None) -> Any:
    """The cross-validation of a fit's held-out decision values (Platt sigmoid, threshold).

    With ``folds`` ``(n,)`` (each row's fold id, e.g. one per recording) those folds are
    used, so that near-identical consecutive scans never sit on both sides of a split;
    without, ``n_folds`` stratified random folds.
    """
    from sklearn.model_selection import PredefinedSplit, StratifiedKFold

    if folds is not None:
        return PredefinedSplit(np.asarray(folds))
    return StratifiedKFold(n_folds, shuffle=True, random_state=seed)


def feature_columns(all_feature_names: Sequence[str], names: Sequence[str]) -> NDArray[np.int64]:
    """Indices ``(len(names),)`` of ``names`` among ``all_feature_names``."""
    return np.array([all_feature_names.index(n) for n in names], dtype=np.int64)


def select_columns(features: FloatArray, columns: NDArray[np.int64]) -> FloatArray:
    """The ``columns`` of ``features`` ``(n, F)`` as float64, shape ``(n, len(columns))``."""
    return np.asarray(features, dtype=np.float64)[:, columns]
