"""The paper's leg classifier: an RBF support vector machine, evaluated without scikit-learn.

:class:`RbfSvmLegClassifier` fits scikit-learn's ``SVC`` on standardised features; its
decision function is then evaluated by hand from the support vectors and dual
coefficients, ``f(x) = sum_i a_i exp(-gamma |x - s_i|^2) + b``, and mapped to a probability
by a sigmoid ``1 / (1 + exp(A f + B))`` fitted (Platt) on cross-validated decision values.
Its state is plain arrays (:meth:`~RbfSvmLegClassifier.to_arrays`), saved and loaded by
:mod:`attendant.perception.classifier`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.perception.classifier_common import (
    calibration_splitter,
    feature_columns,
    fit_platt,
    select_columns,
    sigmoid,
)
from attendant.types import FloatArray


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
        self.columns_ = feature_columns(self.all_feature_names, self.feature_names_)
        x = select_columns(features, self.columns_)
        self.mean_ = x.mean(axis=0)
        self.scale_ = np.where(x.std(axis=0) > 1e-12, x.std(axis=0), 1.0)
        z = (x - self.mean_) / self.scale_
        gamma = self.gamma if self.gamma is not None else 1.0 / z.shape[1]
        svc = SVC(C=self.c, kernel="rbf", gamma=gamma, class_weight="balanced" if self.balanced else None)
        cv = calibration_splitter(self.calibration_folds, seed, folds)
        held_out = cross_val_predict(svc, z, labels, cv=cv, method="decision_function")
        held_out = np.asarray(held_out, dtype=np.float64)
        self.sigmoid_a_, self.sigmoid_b_ = fit_platt(held_out, labels, negative_weight)
        self.held_out_probability_ = sigmoid(-(self.sigmoid_a_ * held_out + self.sigmoid_b_))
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
        clf.columns_ = feature_columns(clf.all_feature_names, names)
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
        z = (select_columns(features, self.columns_) - self.mean_) / self.scale_
        d2 = np.einsum("ij,ij->i", z, z)[:, None] + self._sv_sq[None, :] - 2.0 * (z @ self.support_vectors_.T)
        return np.asarray(np.exp(-self.gamma_ * np.maximum(d2, 0.0)) @ self.dual_coef_ + self.intercept_)

    def leg_probability(self, features: FloatArray) -> FloatArray:
        """Calibrated leg probability ``(n,)``."""
        return sigmoid(-(self.sigmoid_a_ * self.decision_function(features) + self.sigmoid_b_))

    def predict_proba(self, features: FloatArray) -> FloatArray:
        """``(n, 2)`` probabilities ``[not leg, leg]``."""
        p = self.leg_probability(features)
        return np.stack([1.0 - p, p], axis=1)
