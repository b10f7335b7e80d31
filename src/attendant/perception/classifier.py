"""Leg classifiers over cluster features, evaluated without scikit-learn, and their model files.

Two learners, both scikit-learn style (``fit`` sets attributes ending in ``_``;
``predict_proba`` returns ``(n, 2)`` class probabilities, column 1 = leg):

- :class:`RbfSvmLegClassifier` (:mod:`attendant.perception.rbf_svm`): the paper's RBF
  support vector machine (scikit-learn ``SVC``), standardised features; its decision
  function is evaluated by hand from the support vectors and dual coefficients,
  ``f(x) = sum_i a_i exp(-gamma |x - s_i|^2) + b``, and mapped to a probability by a sigmoid
  ``1 / (1 + exp(A f + B))`` fitted (Platt) on cross-validated decision values.
- :class:`TreeEnsembleLegClassifier` (:mod:`attendant.perception.boosted_trees`):
  gradient-boosted regression trees (scikit-learn ``GradientBoostingClassifier``, any
  depth, optionally grown best-first to a number of leaves), held as padded node arrays
  (feature, threshold, left and right child, value per node of every tree) and walked by a
  numba-compiled kernel; its log-odds are likewise recalibrated by a sigmoid.

What both share (feature columns, Platt calibration, the calibration folds) is in
:mod:`attendant.perception.classifier_common`. This module defines the
:class:`LegClassifier` interface and the model files: ``.npz`` archives of plain arrays
plus a JSON header (format name and version, feature names, classifier kind); loading
never unpickles. Every name above is importable from here.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from attendant.errors import InputFileError
from attendant.perception.boosted_trees import TreeEnsembleLegClassifier, check_tree_shape
from attendant.perception.classifier_common import calibration_splitter, fit_platt
from attendant.perception.rbf_svm import RbfSvmLegClassifier
from attendant.types import FloatArray

__all__ = [
    "MODEL_FORMAT",
    "MODEL_VERSION",
    "LegClassifier",
    "LoadedClassifier",
    "RbfSvmLegClassifier",
    "TreeEnsembleLegClassifier",
    "calibration_splitter",
    "check_tree_shape",
    "classifier_kind",
    "fit_platt",
    "load_classifier",
    "save_classifier",
]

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
