"""Gradient-boosted trees as a leg classifier, walked by a numba-compiled kernel.

:class:`TreeEnsembleLegClassifier` fits scikit-learn's ``GradientBoostingClassifier`` (any
depth, optionally grown best-first to a number of leaves), then holds it as padded node
arrays ``(T, N)`` (feature, threshold, left and right child, value per node of each of the
``T`` trees) walked by :func:`_ensemble_sum`; its log-odds are recalibrated by a sigmoid
fitted (Platt) on cross-validated decision values. Its state is plain arrays
(:meth:`~TreeEnsembleLegClassifier.to_arrays`), saved and loaded by
:mod:`attendant.perception.classifier`. A fit tells a :class:`~attendant.progress.Progress`
each tree it adds (scikit-learn's ``monitor`` hook, which only watches: the model is the
same with or without it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.perception.classifier_common import (
    calibration_splitter,
    feature_columns,
    fit_platt,
    select_columns,
    sigmoid,
)
from attendant.progress import Progress, no_progress
from attendant.types import FloatArray


@numba.njit(cache=True)
def _ensemble_sum(
    x: FloatArray,
    column: NDArray[np.int64],
    threshold: FloatArray,
    left: NDArray[np.int64],
    right: NDArray[np.int64],
    value: FloatArray,
    init: float,
) -> FloatArray:  # pragma: no cover - compiled
    """``init`` plus the leaf values reached in every tree, per row of ``x`` ``(n, F)``.

    Node arrays ``(T, N)``: ``column`` (a column of ``x``), ``threshold``, ``left`` /
    ``right`` (child node ids; a leaf is its own left child), ``value`` (leaf value).
    A row goes right when its value, rounded to float32 as scikit-learn's trees see it,
    is above the threshold (a NaN goes left). A walk takes at most ``N`` steps, so that
    malformed arrays cannot loop.
    """
    n = x.shape[0]
    trees, nodes = column.shape
    out = np.empty(n)
    for i in range(n):
        total = init
        for t in range(trees):
            node = 0
            for _ in range(nodes):
                child = left[t, node]
                if child == node:
                    break
                if np.float32(x[i, column[t, node]]) > threshold[t, node]:
                    child = right[t, node]
                node = child
            total += value[t, node]
        out[i] = total
    return out


def check_tree_shape(trees: int, depth: int | None, leaves: int | None) -> None:
    """Raise ``ValueError`` unless ``trees >= 1``, ``depth`` is None or >= 1, ``leaves`` None or >= 2, and one of them limits."""
    if trees < 1:
        raise ValueError("trees must be >= 1")
    if depth is not None and depth < 1:
        raise ValueError("depth must be >= 1 (or None: no limit)")
    if leaves is not None and leaves < 2:
        raise ValueError("leaves must be >= 2 (or None: no limit)")
    if depth is None and leaves is None:
        raise ValueError("limit the trees by depth, leaves or both")


class _TreeCount:
    """Counts the trees of the fits of one :meth:`TreeEnsembleLegClassifier.fit` for a :class:`Progress`."""

    def __init__(self, progress: Progress, total: int, first: str) -> None:
        self.progress = progress
        self.total = total
        self.done = 0
        self.base = 0
        if progress is not no_progress:
            progress(0, total, first)

    def monitor(self, what: str) -> Callable[[int, object, dict[str, Any]], bool] | None:
        """scikit-learn's ``monitor`` for the next fit (None when no one is told: the fit as before)."""
        self.base = self.done
        if self.progress is no_progress:
            return None

        def tree_done(stage: int, _model: object, _locals: dict[str, Any]) -> bool:
            self.done = self.base + stage + 1
            self.progress(self.done, self.total, what)
            return False  # never stops the fit early

        return tree_done

    def finish(self) -> None:
        """The last tree is told (already, unless a fit ended early)."""
        if self.progress is not no_progress and self.done < self.total:
            self.progress(self.total, self.total, "")


@dataclass
class TreeEnsembleLegClassifier:
    """Gradient-boosted trees leg classifier (see the module docstring).

    Hyperparameters: ``trees``, ``depth`` (maximum depth; ``None``: no limit),
    ``leaves`` (maximum leaves per tree, grown best-first; ``None``: no limit),
    ``learning_rate``, ``subsample``, ``balanced`` (sample weights inverse to class
    frequency), ``calibration_folds``.
    """

    feature_names: tuple[str, ...]
    all_feature_names: tuple[str, ...]
    trees: int = 150
    depth: int | None = 5
    leaves: int | None = None
    learning_rate: float = 0.1
    subsample: float = 0.8
    balanced: bool = True
    calibration_folds: int = 3

    def __post_init__(self) -> None:
        check_tree_shape(self.trees, self.depth, self.leaves)

    def _model(self, seed: int) -> object:
        from sklearn.ensemble import GradientBoostingClassifier

        return GradientBoostingClassifier(
            n_estimators=self.trees,
            max_depth=self.depth,
            max_leaf_nodes=self.leaves,
            learning_rate=self.learning_rate,
            subsample=self.subsample,
            random_state=seed,
        )

    def fit(
        self,
        features: FloatArray,
        labels: NDArray[np.int64],
        seed: int = 0,
        folds: NDArray[np.int64] | None = None,
        negative_weight: float = 1.0,
        progress: Progress = no_progress,
    ) -> TreeEnsembleLegClassifier:
        """Fit on ``features`` ``(n, len(all_feature_names))`` and 0/1 ``labels`` ``(n,)``.

        ``folds`` ``(n,)``: the calibration fold of each row (see :func:`calibration_splitter`);
        ``negative_weight``: see :func:`fit_platt`. ``progress`` counts the trees of every
        fit, ``(K + 1) * trees`` for ``K`` calibration folds then the final model.
        """
        self.feature_names_ = tuple(self.feature_names)
        self.columns_ = feature_columns(self.all_feature_names, self.feature_names_)
        x = select_columns(features, self.columns_)
        weights = np.ones(labels.shape[0])
        if self.balanced:
            pos = max(int(labels.sum()), 1)
            weights = np.where(
                labels == 1, labels.shape[0] / (2.0 * pos), labels.shape[0] / (2.0 * max(labels.shape[0] - pos, 1))
            )
        held_out = np.zeros(labels.shape[0])
        cv = calibration_splitter(self.calibration_folds, seed, folds)
        splits = list(cv.split(x, labels))
        fold = [f"calibration fold {k + 1} of {len(splits)}" for k in range(len(splits))]
        count = _TreeCount(progress, (len(splits) + 1) * self.trees, fold[0] if fold else "the model")
        for k, (train, test) in enumerate(splits):
            m = self._model(seed)
            monitor = count.monitor(fold[k])
            m.fit(x[train], labels[train], sample_weight=weights[train], monitor=monitor)  # type: ignore[attr-defined]
            held_out[test] = m.decision_function(x[test])  # type: ignore[attr-defined]
        self.sigmoid_a_, self.sigmoid_b_ = fit_platt(held_out, labels, negative_weight)
        self.held_out_probability_ = sigmoid(-(self.sigmoid_a_ * held_out + self.sigmoid_b_))
        model = self._model(seed)
        model.fit(x, labels, sample_weight=weights, monitor=count.monitor("the model"))  # type: ignore[attr-defined]
        count.finish()
        self._flatten(model)
        return self

    def _flatten(self, model: object) -> None:
        """The node arrays ``(T, N)`` of a fitted ``GradientBoostingClassifier`` (``N``: its largest tree)."""
        estimators = model.estimators_[:, 0]  # type: ignore[attr-defined]
        nodes = max(e.tree_.node_count for e in estimators)
        t = len(estimators)
        # Padding nodes (past a tree's own node count) are never reached; they are leaves.
        own = np.broadcast_to(np.arange(nodes), (t, nodes))
        self.tree_feature_ = np.zeros((t, nodes), dtype=np.int64)
        self.tree_threshold_ = np.full((t, nodes), np.inf)
        self.tree_left_ = own.copy()
        self.tree_right_ = own.copy()
        self.tree_value_ = np.zeros((t, nodes))
        for i, e in enumerate(estimators):
            tr = e.tree_
            k = tr.node_count
            leaf = tr.children_left[:k] < 0
            self.tree_feature_[i, :k] = np.where(leaf, 0, tr.feature[:k])
            self.tree_threshold_[i, :k] = np.where(leaf, np.inf, tr.threshold[:k])
            self.tree_left_[i, :k] = np.where(leaf, own[i, :k], tr.children_left[:k])
            self.tree_right_[i, :k] = np.where(leaf, own[i, :k], tr.children_right[:k])
            self.tree_value_[i, :k] = tr.value[:k, 0, 0]
        self.learning_rate_ = float(model.learning_rate)  # type: ignore[attr-defined]
        prior = model.init_.class_prior_  # type: ignore[attr-defined]
        self.init_ = float(np.log(prior[1] / prior[0]))
        self.depth_ = int(max(e.tree_.max_depth for e in estimators))
        self._prepare()

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, NDArray[np.generic]], all_feature_names: Sequence[str]
    ) -> TreeEnsembleLegClassifier:
        """Rebuild a fitted classifier from :meth:`to_arrays` output."""
        names = tuple(str(n) for n in arrays["feature_names"])
        clf = cls(feature_names=names, all_feature_names=tuple(all_feature_names))
        clf.feature_names_ = names
        clf.columns_ = feature_columns(clf.all_feature_names, names)
        clf.tree_feature_ = np.asarray(arrays["tree_feature"], dtype=np.int64)
        clf.tree_threshold_ = np.asarray(arrays["tree_threshold"], dtype=np.float64)
        clf.tree_left_ = np.asarray(arrays["tree_left"], dtype=np.int64)
        clf.tree_right_ = np.asarray(arrays["tree_right"], dtype=np.int64)
        clf.tree_value_ = np.asarray(arrays["tree_value"], dtype=np.float64)
        scalars = np.asarray(arrays["scalars"], dtype=np.float64)
        if scalars.shape != (5,):
            raise ValueError("scalars must hold 5 values")
        clf.learning_rate_, clf.init_, depth, a, b = (float(v) for v in scalars)
        clf.depth_ = int(depth)
        clf.sigmoid_a_, clf.sigmoid_b_ = a, b
        shape = clf.tree_feature_.shape
        if len(shape) != 2 or shape[0] < 1 or shape[1] < 1:
            raise ValueError(f"tree_feature must be (trees, nodes) with at least one of each, got shape {shape}")
        named = {
            "tree_threshold": clf.tree_threshold_,
            "tree_left": clf.tree_left_,
            "tree_right": clf.tree_right_,
            "tree_value": clf.tree_value_,
        }
        for name, arr in named.items():
            if arr.shape != shape:
                raise ValueError(f"{name} has shape {arr.shape}, tree_feature {shape}")
        if clf.tree_feature_.min() < 0 or clf.tree_feature_.max() >= len(names):
            raise ValueError("tree_feature indexes a feature out of range")
        for name in ("tree_left", "tree_right"):
            child = named[name]
            if child.min() < 0 or child.max() >= shape[1]:
                raise ValueError(f"{name} holds node ids out of range")
        clf._prepare()
        return clf

    def to_arrays(self) -> dict[str, NDArray[np.generic]]:
        """The fitted state as named arrays: the node arrays ``(T, N)`` and the scalars."""
        return {
            "feature_names": np.array(self.feature_names_, dtype=np.str_),
            "tree_feature": self.tree_feature_,
            "tree_threshold": self.tree_threshold_,
            "tree_left": self.tree_left_,
            "tree_right": self.tree_right_,
            "tree_value": self.tree_value_,
            "scalars": np.array(
                [self.learning_rate_, self.init_, float(self.depth_), self.sigmoid_a_, self.sigmoid_b_]
            ),
        }

    def _prepare(self) -> None:
        """The kernel's arrays: node columns of the full feature matrix, leaf values times the learning rate."""
        self._column = np.ascontiguousarray(self.columns_[self.tree_feature_])
        self._threshold = np.ascontiguousarray(self.tree_threshold_)
        self._left = np.ascontiguousarray(self.tree_left_)
        self._right = np.ascontiguousarray(self.tree_right_)
        self._value = np.ascontiguousarray(self.learning_rate_ * self.tree_value_)
        # The kernel's first call in a process costs about 0.3 s (numba loads its cache):
        # paid here, when the model is built, rather than on the first scan.
        self.decision_function(np.zeros((0, len(self.all_feature_names))))

    def decision_function(self, features: FloatArray) -> FloatArray:
        """Boosted log-odds ``(n,)`` for ``features`` ``(n, len(all_feature_names))``."""
        x = np.ascontiguousarray(features, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != len(self.all_feature_names):
            raise ValueError(f"features must be (n, {len(self.all_feature_names)}), got {x.shape}")
        return _ensemble_sum(x, self._column, self._threshold, self._left, self._right, self._value, self.init_)

    def leg_probability(self, features: FloatArray) -> FloatArray:
        """Calibrated leg probability ``(n,)``."""
        return sigmoid(-(self.sigmoid_a_ * self.decision_function(features) + self.sigmoid_b_))

    def predict_proba(self, features: FloatArray) -> FloatArray:
        """``(n, 2)`` probabilities ``[not leg, leg]``."""
        p = self.leg_probability(features)
        return np.stack([1.0 - p, p], axis=1)
