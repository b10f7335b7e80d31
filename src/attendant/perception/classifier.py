"""Leg classifiers over cluster features, evaluated without scikit-learn.

Two learners, both scikit-learn style (``fit`` sets attributes ending in ``_``;
``predict_proba`` returns ``(n, 2)`` class probabilities, column 1 = leg):

- :class:`RbfSvmLegClassifier`: the paper's RBF support vector machine (scikit-learn
  ``SVC``), standardised features; its decision function is evaluated by hand from the
  support vectors and dual coefficients, ``f(x) = sum_i a_i exp(-gamma |x - s_i|^2) + b``,
  and mapped to a probability by a sigmoid ``1 / (1 + exp(A f + B))`` fitted (Platt) on
  cross-validated decision values.
- :class:`TreeEnsembleLegClassifier`: gradient-boosted regression trees (scikit-learn
  ``GradientBoostingClassifier``, any depth, optionally grown best-first to a number of
  leaves), held as padded node arrays (feature, threshold, left and right child, value
  per node of every tree) and walked by a numba-compiled kernel; its log-odds are
  likewise recalibrated by a sigmoid.

Models are saved as ``.npz`` archives of plain arrays plus a JSON header (format
name and version, feature names, classifier kind); loading never unpickles.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numba
import numpy as np
from numpy.typing import NDArray

from attendant.errors import InputFileError
from attendant.types import FloatArray

MODEL_FORMAT = "attendant-leg-classifier"
MODEL_VERSION = 1


class LegClassifier(Protocol):
    """A fitted leg classifier over the feature columns ``feature_names_``."""

    feature_names_: tuple[str, ...]

    def leg_probability(self, features: FloatArray) -> FloatArray:
        """Probability ``(n,)`` that each row of ``features`` ``(n, F)`` is a leg."""
        ...

    def predict_proba(self, features: FloatArray) -> FloatArray:
        """Class probabilities ``(n, 2)``: ``[not leg, leg]``."""
        ...

    def to_arrays(self) -> dict[str, NDArray[np.generic]]:
        """The fitted state as named arrays (for :func:`save_classifier`)."""
        ...


def _sigmoid(z: FloatArray) -> FloatArray:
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


def _select(features: FloatArray, columns: NDArray[np.int64]) -> FloatArray:
    return np.asarray(features, dtype=np.float64)[:, columns]


def _columns(all_feature_names: Sequence[str], names: Sequence[str]) -> NDArray[np.int64]:
    """Indices ``(len(names),)`` of ``names`` among ``all_feature_names``."""
    return np.array([all_feature_names.index(n) for n in names], dtype=np.int64)


@dataclass
class RbfSvmLegClassifier:
    """RBF-SVM leg classifier (see the module docstring).

    Hyperparameters: ``c`` (soft margin), ``gamma`` (kernel width on standardised
    features; ``None`` = ``1 / F``), ``balanced`` (class weights inverse to frequency),
    ``calibration_folds``.
    """

    feature_names: tuple[str, ...]
    all_feature_names: tuple[str, ...]
    c: float = 10.0
    gamma: float | None = None
    balanced: bool = True
    calibration_folds: int = 3

    def fit(
        self,
        features: FloatArray,
        labels: NDArray[np.int64],
        seed: int = 0,
        folds: NDArray[np.int64] | None = None,
        negative_weight: float = 1.0,
    ) -> RbfSvmLegClassifier:
        """Fit on ``features`` ``(n, len(all_feature_names))`` and 0/1 ``labels`` ``(n,)``.

        ``folds`` ``(n,)``: the calibration fold of each row (see :func:`calibration_splitter`);
        ``negative_weight``: see :func:`fit_platt`.
        """
        from sklearn.model_selection import cross_val_predict
        from sklearn.svm import SVC

        self.feature_names_ = tuple(self.feature_names)
        self.columns_ = _columns(self.all_feature_names, self.feature_names_)
        x = _select(features, self.columns_)
        self.mean_ = x.mean(axis=0)
        self.scale_ = np.where(x.std(axis=0) > 1e-12, x.std(axis=0), 1.0)
        z = (x - self.mean_) / self.scale_
        gamma = self.gamma if self.gamma is not None else 1.0 / z.shape[1]
        svc = SVC(C=self.c, kernel="rbf", gamma=gamma, class_weight="balanced" if self.balanced else None)
        cv = calibration_splitter(self.calibration_folds, seed, folds)
        held_out = cross_val_predict(svc, z, labels, cv=cv, method="decision_function")
        held_out = np.asarray(held_out, dtype=np.float64)
        self.sigmoid_a_, self.sigmoid_b_ = fit_platt(held_out, labels, negative_weight)
        self.held_out_probability_ = _sigmoid(-(self.sigmoid_a_ * held_out + self.sigmoid_b_))
        svc.fit(z, labels)
        self.gamma_ = float(gamma)
        self.support_vectors_ = np.asarray(svc.support_vectors_, dtype=np.float64)
        self.dual_coef_ = np.asarray(svc.dual_coef_[0], dtype=np.float64)
        self.intercept_ = float(svc.intercept_[0])
        self._sv_sq = np.einsum("ij,ij->i", self.support_vectors_, self.support_vectors_)
        return self

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, NDArray[np.generic]], all_feature_names: Sequence[str]
    ) -> RbfSvmLegClassifier:
        """Rebuild a fitted classifier from :meth:`to_arrays` output."""
        names = tuple(str(n) for n in arrays["feature_names"])
        clf = cls(feature_names=names, all_feature_names=tuple(all_feature_names))
        clf.feature_names_ = names
        clf.columns_ = _columns(clf.all_feature_names, names)
        clf.mean_ = np.asarray(arrays["mean"], dtype=np.float64)
        clf.scale_ = np.asarray(arrays["scale"], dtype=np.float64)
        clf.gamma_ = float(np.asarray(arrays["gamma"]))
        clf.support_vectors_ = np.asarray(arrays["support_vectors"], dtype=np.float64)
        clf.dual_coef_ = np.asarray(arrays["dual_coef"], dtype=np.float64)
        clf.intercept_ = float(np.asarray(arrays["intercept"]))
        clf.sigmoid_a_, clf.sigmoid_b_ = (float(v) for v in np.asarray(arrays["sigmoid"], dtype=np.float64))
        s = len(names)
        if clf.mean_.shape != (s,) or clf.scale_.shape != (s,) or clf.support_vectors_.shape[1:] != (s,):
            raise ValueError("array shapes do not match the feature names")
        if clf.dual_coef_.shape != (clf.support_vectors_.shape[0],):
            raise ValueError("dual_coef does not match support_vectors")
        clf._sv_sq = np.einsum("ij,ij->i", clf.support_vectors_, clf.support_vectors_)
        return clf

    def to_arrays(self) -> dict[str, NDArray[np.generic]]:
        """The fitted state as named arrays."""
        return {
            "feature_names": np.array(self.feature_names_, dtype=np.str_),
            "mean": self.mean_,
            "scale": self.scale_,
            "gamma": np.array(self.gamma_),
            "support_vectors": self.support_vectors_,
            "dual_coef": self.dual_coef_,
            "intercept": np.array(self.intercept_),
            "sigmoid": np.array([self.sigmoid_a_, self.sigmoid_b_]),
        }

    def decision_function(self, features: FloatArray) -> FloatArray:
        """SVM decision values ``(n,)`` for ``features`` ``(n, F)`` (positive = leg)."""
        z = (_select(features, self.columns_) - self.mean_) / self.scale_
        d2 = np.einsum("ij,ij->i", z, z)[:, None] + self._sv_sq[None, :] - 2.0 * (z @ self.support_vectors_.T)
        return np.asarray(np.exp(-self.gamma_ * np.maximum(d2, 0.0)) @ self.dual_coef_ + self.intercept_)

    def leg_probability(self, features: FloatArray) -> FloatArray:
        """Calibrated leg probability ``(n,)``."""
        return _sigmoid(-(self.sigmoid_a_ * self.decision_function(features) + self.sigmoid_b_))

    def predict_proba(self, features: FloatArray) -> FloatArray:
        """``(n, 2)`` probabilities ``[not leg, leg]``."""
        p = self.leg_probability(features)
        return np.stack([1.0 - p, p], axis=1)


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
    ) -> TreeEnsembleLegClassifier:
        """Fit on ``features`` ``(n, len(all_feature_names))`` and 0/1 ``labels`` ``(n,)``.

        ``folds`` ``(n,)``: the calibration fold of each row (see :func:`calibration_splitter`);
        ``negative_weight``: see :func:`fit_platt`.
        """
        self.feature_names_ = tuple(self.feature_names)
        self.columns_ = _columns(self.all_feature_names, self.feature_names_)
        x = _select(features, self.columns_)
        weights = np.ones(labels.shape[0])
        if self.balanced:
            pos = max(int(labels.sum()), 1)
            weights = np.where(
                labels == 1, labels.shape[0] / (2.0 * pos), labels.shape[0] / (2.0 * max(labels.shape[0] - pos, 1))
            )
        held_out = np.zeros(labels.shape[0])
        cv = calibration_splitter(self.calibration_folds, seed, folds)
        for train, test in cv.split(x, labels):
            m = self._model(seed)
            m.fit(x[train], labels[train], sample_weight=weights[train])  # type: ignore[attr-defined]
            held_out[test] = m.decision_function(x[test])  # type: ignore[attr-defined]
        self.sigmoid_a_, self.sigmoid_b_ = fit_platt(held_out, labels, negative_weight)
        self.held_out_probability_ = _sigmoid(-(self.sigmoid_a_ * held_out + self.sigmoid_b_))
        model = self._model(seed)
        model.fit(x, labels, sample_weight=weights)  # type: ignore[attr-defined]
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
        clf.columns_ = _columns(clf.all_feature_names, names)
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
        return _sigmoid(-(self.sigmoid_a_ * self.decision_function(features) + self.sigmoid_b_))

    def predict_proba(self, features: FloatArray) -> FloatArray:
        """``(n, 2)`` probabilities ``[not leg, leg]``."""
        p = self.leg_probability(features)
        return np.stack([1.0 - p, p], axis=1)


_KINDS: dict[str, type[RbfSvmLegClassifier] | type[TreeEnsembleLegClassifier]] = {
    "rbf_svm": RbfSvmLegClassifier,
    "boosted_trees": TreeEnsembleLegClassifier,
}


def classifier_kind(classifier: LegClassifier) -> str:
    """The name under which ``classifier``'s type is saved (``rbf_svm`` or ``boosted_trees``)."""
    for name, cls in _KINDS.items():
        if isinstance(classifier, cls):
            return name
    raise TypeError(f"unknown classifier type {type(classifier).__name__}")


def save_classifier(
    path: str | os.PathLike[str],
    classifier: LegClassifier,
    all_feature_names: Sequence[str],
    metadata: dict[str, object],
) -> None:
    """Write ``classifier`` to ``path`` (``.npz``: arrays + a JSON header with ``metadata``)."""
    header = {
        "format": MODEL_FORMAT,
        "version": MODEL_VERSION,
        "kind": classifier_kind(classifier),
        "all_feature_names": list(all_feature_names),
        "metadata": metadata,
    }
    arrays = classifier.to_arrays()
    with open(path, "wb") as fh:
        np.savez_compressed(fh, header=np.array(json.dumps(header)), **arrays)  # type: ignore[arg-type]


@dataclass(frozen=True)
class LoadedClassifier:
    """A classifier read from disk with the header that came with it."""

    classifier: LegClassifier
    kind: str
    all_feature_names: tuple[str, ...]
    metadata: dict[str, object]


def load_classifier(path: str | os.PathLike[str], expected_feature_names: Sequence[str]) -> LoadedClassifier:
    """Read a classifier saved by :func:`save_classifier`; never unpickles.

    The model's feature columns are found by name among ``expected_feature_names`` (the
    features this code computes). Raises :class:`~attendant.errors.InputFileError`
    naming the file (and field) when it is missing, corrupt, of another format or
    version, or uses a feature that is not computed.
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as archive:
            arrays = {k: archive[k] for k in archive.files}
    except FileNotFoundError:
        raise InputFileError(p, "no such model file") from None
    except (OSError, ValueError, EOFError) as exc:
        raise InputFileError(p, f"not a readable model archive (.npz): {exc}") from None
    if "header" not in arrays:
        raise InputFileError(p, "missing", field="header")
    try:
        header = json.loads(str(arrays.pop("header")))
    except json.JSONDecodeError as exc:
        raise InputFileError(p, f"invalid JSON: {exc}", field="header") from None
    if not isinstance(header, dict) or header.get("format") != MODEL_FORMAT:
        raise InputFileError(p, f"not an {MODEL_FORMAT} file", field="header.format")
    if header.get("version") != MODEL_VERSION:
        raise InputFileError(
            p,
            f"model version {header.get('version')!r}, this code reads version {MODEL_VERSION}",
            field="header.version",
        )
    kind = header.get("kind")
    if kind not in _KINDS:
        raise InputFileError(p, f"unknown classifier kind {kind!r}", field="header.kind")
    names = tuple(str(n) for n in expected_feature_names)
    used = [str(n) for n in arrays.get("feature_names", np.array([], dtype=np.str_))]
    unknown = sorted(set(used) - set(names))
    if unknown:
        raise InputFileError(p, f"uses features this code does not compute: {unknown}", field="feature_names")
    try:
        clf: LegClassifier = _KINDS[kind].from_arrays(arrays, names)
    except KeyError as exc:
        raise InputFileError(p, "missing array", field=str(exc.args[0])) from None
    except ValueError as exc:
        raise InputFileError(p, f"inconsistent arrays: {exc}") from None
    metadata = header.get("metadata", {})
    return LoadedClassifier(clf, str(kind), names, metadata if isinstance(metadata, dict) else {})
