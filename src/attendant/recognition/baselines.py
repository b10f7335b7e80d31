"""Window classifiers the HCRF is compared with, on the same windows ``(n, T, d)``.

- :class:`ThresholdBaseline`: one feature of the window's last frame against a cut learnt
  from the training windows (the seat-distance or the speed threshold).
- :class:`LogisticWindowBaseline`: logistic regression on the flattened, standardised
  window (order is visible to it only through the position of each value).
- gradient-boosted trees on the flattened window: :class:`~attendant.recognition.trees.TreeWindowModel`.
- :class:`PyHCRFBaseline`: the PyPI ``pyhcrf`` 0.1.0 HCRF, an optional peer. Its L-BFGS
  often ends "ABNORMAL", and then its ``fit`` raises and leaves the random initial
  weights; this wrapper counts those ends and keeps the optimiser's last iterate
  instead. pyhcrf draws its initial weights from NumPy's global generator, so the
  wrapper seeds that generator before each fit (the only way to make pyhcrf repeatable).
"""

from __future__ import annotations

import importlib
import importlib.util
import warnings
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from sklearn.linear_model import LogisticRegression

from attendant.types import FloatArray


class WindowClassifier(Protocol):
    """Anything with ``fit(x (n, T, d), y (n,))`` and ``predict(x) -> (n,)``."""

    def fit(self, x: FloatArray, y: NDArray[Any]) -> Any:
        """Learn from windows and labels."""
        ...

    def predict(self, x: FloatArray) -> NDArray[Any]:
        """Labels of windows."""
        ...


def _standardiser(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    frames = x.reshape(-1, x.shape[-1])
    std = frames.std(axis=0)
    return frames.mean(axis=0), np.where(std > 1e-12, std, 1.0)


class ThresholdBaseline:
    """``sit`` when feature ``column`` of the last frame is at or below (``below``) or above a learnt cut.

    ``fit`` takes the cut that maximises the training windows' accuracy (a midpoint between
    two sorted values). ``predict_proba`` is 0 or 1.

    Args:
        column: which of the ``d`` features.
        below: ``sit`` at or below the cut (distance, speed), else above it.
        positive: the label of the windows it picks (``sit``).
        feature_names: what the ``d`` features are (``feature_names_``).
    """

    def __init__(
        self, column: int, below: bool = True, positive: str = "sit", feature_names: Sequence[str] | None = None
    ) -> None:
        self.column = column
        self.below = below
        self.positive = positive
        self.feature_names_ = None if feature_names is None else tuple(feature_names)

    def fit(self, x: FloatArray, y: NDArray[Any]) -> ThresholdBaseline:
        """Learn the cut from windows ``(n, T, d)`` and labels ``(n,)``."""
        v = np.sort(np.unique(x[:, -1, self.column]))
        cuts = np.concatenate([[v[0] - 1.0], (v[:-1] + v[1:]) / 2.0, [v[-1] + 1.0]])
        hit = np.asarray(y) == self.positive
        value = x[:, -1, self.column]
        picked = value[None, :] <= cuts[:, None] if self.below else value[None, :] > cuts[:, None]
        accuracy = np.mean(picked == hit[None, :], axis=1)
        self.cut_ = float(cuts[int(np.argmax(accuracy))])
        self.classes_ = np.unique(np.asarray(y))
        return self

    def _picked(self, x: FloatArray) -> NDArray[np.bool_]:
        value = np.asarray(x)[:, -1, self.column]
        return np.asarray(value <= self.cut_ if self.below else value > self.cut_)

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """``(n, Y)``: 1 for the picked class, 0 for the others."""
        picked = self._picked(x)
        out = np.zeros((picked.shape[0], self.classes_.shape[0]))
        pos = int(np.flatnonzero(self.classes_ == self.positive)[0])
        out[:, pos] = picked
        out[:, 1 - pos if self.classes_.shape[0] == 2 else 0] += ~picked
        return out

    def predict(self, x: FloatArray) -> NDArray[Any]:
        """Labels of windows ``(n, T, d)``."""
        return np.asarray(self.classes_[np.argmax(self.predict_proba(x), axis=1)])


class LogisticWindowBaseline:
    """Standardise each feature, flatten the window to ``T * d`` values, logistic regression.

    Args:
        c: inverse regularisation strength of :class:`sklearn.linear_model.LogisticRegression`.
        feature_names: what the ``d`` features are (``feature_names_``).
    """

    def __init__(self, c: float = 1.0, feature_names: Sequence[str] | None = None) -> None:
        self.c = c
        self.feature_names_ = None if feature_names is None else tuple(feature_names)

    def fit(self, x: FloatArray, y: NDArray[Any]) -> LogisticWindowBaseline:
        """Learn from windows ``(n, T, d)`` and labels ``(n,)``."""
        self.mean_, self.scale_ = _standardiser(x)
        self.model_ = LogisticRegression(C=self.c, max_iter=1000).fit(self._flat(x), y)
        self.classes_ = self.model_.classes_
        return self

    def _flat(self, x: FloatArray) -> FloatArray:
        z = (x - self.mean_) / self.scale_
        return z.reshape(z.shape[0], -1)

    def predict(self, x: FloatArray) -> NDArray[Any]:
        """Labels of windows ``(n, T, d)``."""
        return np.asarray(self.model_.predict(self._flat(x)))

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """Class probabilities ``(n, Y)`` in the order of ``classes_``."""
        return np.asarray(self.model_.predict_proba(self._flat(x)), dtype=np.float64)


def pyhcrf_available() -> bool:
    """Whether the optional peer ``pyhcrf`` is installed."""
    return importlib.util.find_spec("pyhcrf") is not None


class PyHCRFBaseline:
    """pyhcrf's HCRF on standardised features plus a constant feature (its only bias).

    Args:
        num_states: hidden states.
        c2: L2 weight (pyhcrf's ``c2``; ``c1`` = 0).
        seed: seeds NumPy's global generator before the fit (pyhcrf's initial weights).

    Attributes set by :meth:`fit`: ``abnormal_`` (True when L-BFGS ended abnormally),
    ``message_`` (the optimiser's message).
    """

    def __init__(
        self, num_states: int = 3, c2: float = 1.0, seed: int = 0, feature_names: Sequence[str] | None = None
    ) -> None:
        self.num_states = num_states
        self.c2 = c2
        self.seed = seed
        self.feature_names_ = None if feature_names is None else tuple(feature_names)

    def _inputs(self, x: FloatArray) -> list[FloatArray]:
        z = (x - self.mean_) / self.scale_
        ones = np.ones((*z.shape[:2], 1))
        return list(np.concatenate([z, ones], axis=2))

    def fit(self, x: FloatArray, y: NDArray[Any]) -> PyHCRFBaseline:
        """Learn from windows ``(n, T, d)`` and labels ``(n,)``; never raises on ABNORMAL."""
        with warnings.catch_warnings():  # its import uses a deprecated SciPy path
            warnings.simplefilter("ignore", DeprecationWarning)
            pyhcrf = importlib.import_module("pyhcrf")
        self.mean_, self.scale_ = _standardiser(x)
        np.random.seed(self.seed)  # noqa: NPY002 (pyhcrf draws its initial weights from the global generator)
        model = pyhcrf.HCRF(num_states=self.num_states, c1=0.0, c2=self.c2)
        labels = [str(v) for v in y]
        try:
            model.fit(self._inputs(x), labels)
            self.abnormal_ = False
        except RuntimeError:
            # L-BFGS ended abnormally; pyhcrf left its random start: take the last iterate.
            np.copyto(model.parameters, model._optimizer_result.x)
            self.abnormal_ = True
        self.message_ = str(model._optimizer_result.message)
        self.model_ = model
        self.classes_ = np.asarray(sorted(set(labels)))
        return self

    def predict(self, x: FloatArray) -> NDArray[Any]:
        """Labels of windows ``(n, T, d)`` (pyhcrf's unnormalised exp may overflow: silenced)."""
        with np.errstate(over="ignore", invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.asarray(self.model_.predict(self._inputs(x)))

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """Class probabilities ``(n, Y)`` in the order of ``classes_`` (NaN where pyhcrf overflowed)."""
        with np.errstate(over="ignore", invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            marginals = self.model_.predict_marginals(self._inputs(x))
        return np.array([[m.get(c, 0.0) for c in self.classes_] for m in marginals], dtype=np.float64)
