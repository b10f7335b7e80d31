"""Gradient-boosted trees on the flattened window: the recognition benchmark's strongest baseline, saved and loaded.

:class:`TreeWindowModel` flattens a window ``(T, d)`` to ``T * d`` values (``name@k`` for frame
``k``) and fits the leg detector's boosted trees
(:class:`~attendant.perception.boosted_trees.TreeEnsembleLegClassifier`: scikit-learn's
``GradientBoostingClassifier``, Platt-calibrated on held-out folds, walked by a compiled kernel,
a few us a window). It is a :class:`~attendant.recognition.online.WindowModel`, so the state
machine can run it in place of the HCRF. Files are ``.npz`` with a JSON header (format, version,
window features and length); they hold arrays only and never unpickle.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.errors import InputFileError
from attendant.perception.boosted_trees import TreeEnsembleLegClassifier
from attendant.recognition.online import PASS_BY_LABEL, SIT_LABEL
from attendant.types import FloatArray

TREES_FORMAT = "attendant.sit_trees"
"""The ``format`` field of a saved tree model."""
TREES_VERSION = 1
"""The version of the saved layout this code reads and writes."""


def flat_names(features: Sequence[str], n_frames: int) -> tuple[str, ...]:
    """The names of a flattened window's values, frame by frame: ``speed_mps@0, ..., speed_mps@T-1``, ..."""
    return tuple(f"{name}@{k}" for k in range(n_frames) for name in features)


class TreeWindowModel:
    """Boosted trees on flattened windows (see the module docstring).

    Args:
        trees: boosting rounds; depth: maximum depth of each tree.
        learning_rate: shrinkage; calibration_folds: folds of the Platt calibration.
        seed: the booster's random state.
        feature_names: what the ``d`` features of a window are (``feature_names_``).
    """

    def __init__(
        self,
        trees: int = 150,
        depth: int = 3,
        learning_rate: float = 0.1,
        calibration_folds: int = 2,
        seed: int = 0,
        feature_names: Sequence[str] | None = None,
    ) -> None:
        self.trees = trees
        self.depth = depth
        self.learning_rate = learning_rate
        self.calibration_folds = calibration_folds
        self.seed = seed
        self.feature_names_ = None if feature_names is None else tuple(feature_names)
        self.classes_ = np.array([PASS_BY_LABEL, SIT_LABEL])

    def _names(self, d: int) -> tuple[str, ...]:
        return self.feature_names_ if self.feature_names_ is not None else tuple(f"f{j}" for j in range(d))

    def fit(self, x: FloatArray, y: NDArray[Any]) -> TreeWindowModel:
        """Learn from windows ``(n, T, d)`` (finite) and labels ``(n,)`` (``sit`` / ``pass_by``)."""
        arr = np.asarray(x, dtype=np.float64)
        names = flat_names(self._names(arr.shape[2]), arr.shape[1])
        self.n_frames_ = int(arr.shape[1])
        self.trees_ = TreeEnsembleLegClassifier(
            names,
            names,
            trees=self.trees,
            depth=self.depth,
            learning_rate=self.learning_rate,
            calibration_folds=self.calibration_folds,
            balanced=False,
        ).fit(arr.reshape(arr.shape[0], -1), (np.asarray(y) == SIT_LABEL).astype(np.int64), seed=self.seed)
        return self

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """``[P(pass_by), P(sit)]`` of windows ``(n, T, d)``, shape ``(n, 2)``."""
        arr = np.asarray(x, dtype=np.float64)
        return self.trees_.predict_proba(arr.reshape(arr.shape[0], -1))

    def predict(self, x: FloatArray) -> NDArray[Any]:
        """Labels of windows ``(n, T, d)``."""
        return np.asarray(self.classes_[np.argmax(self.predict_proba(x), axis=1)])

    def save(self, path: str | Path) -> None:
        """Write the fitted model (``.npz``: the trees' arrays and a JSON header)."""
        header = {
            "format": TREES_FORMAT,
            "version": TREES_VERSION,
            "features": list(self._names(len(self.trees_.feature_names_) // self.n_frames_)),
            "n_frames": self.n_frames_,
            "hyperparameters": {"trees": self.trees, "depth": self.depth, "learning_rate": self.learning_rate},
        }
        with open(path, "wb") as fh:
            np.savez_compressed(fh, header=np.array(json.dumps(header)), **self.trees_.to_arrays())  # type: ignore[arg-type]

    @classmethod
    def load(cls, path: str | Path) -> TreeWindowModel:
        """Read :meth:`save` output; :class:`InputFileError` naming the file (and field) when it is not one."""
        src = Path(path)
        try:
            with np.load(src, allow_pickle=False) as archive:
                arrays = {k: archive[k] for k in archive.files}
            header = json.loads(str(arrays.pop("header")))
        except FileNotFoundError:
            raise InputFileError(src, "model file does not exist") from None
        except (OSError, ValueError, EOFError, KeyError) as exc:
            raise InputFileError(src, f"not a tree model archive (.npz with a header): {exc}") from None
        if not isinstance(header, dict) or header.get("format") != TREES_FORMAT:
            raise InputFileError(src, f"not a tree model (expected format {TREES_FORMAT!r})", "format")
        if header.get("version") != TREES_VERSION:
            raise InputFileError(src, f"version {header.get('version')!r}, this code reads {TREES_VERSION}", "version")
        try:
            features = [str(f) for f in header["features"]]
            n_frames = int(header["n_frames"])
            hp = header["hyperparameters"]
            model = cls(int(hp["trees"]), int(hp["depth"]), float(hp["learning_rate"]), feature_names=features)
            model.trees_ = TreeEnsembleLegClassifier.from_arrays(arrays, flat_names(features, n_frames))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(src, f"bad model: {exc}", "header") from None
        model.n_frames_ = n_frames
        return model
