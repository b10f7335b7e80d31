"""Scoring the recognition experiment's models: Table I's columns, and fit and prediction times."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.recognition.baselines import WindowClassifier
from attendant.recognition.online import PASS_BY_LABEL, SIT_LABEL
from attendant.types import FloatArray

CLASSES = (PASS_BY_LABEL, SIT_LABEL)
"""Table I's rows, in order."""


def table(y_true: NDArray[Any], y_pred: NDArray[Any]) -> dict[str, dict[str, float]]:
    """Table I: per class and in total, data / detected / correct / precision / recall / F1 (percent)."""
    rows: dict[str, dict[str, float]] = {}
    for label in CLASSES:
        data = int(np.sum(y_true == label))
        detected = int(np.sum(y_pred == label))
        correct = int(np.sum((y_true == label) & (y_pred == label)))
        rows[label] = _row(data, detected, correct)
    n = int(y_true.shape[0])
    rows["total"] = _row(n, n, int(np.sum(y_true == y_pred)))
    return rows


def _row(data: int, detected: int, correct: int) -> dict[str, float]:
    """One row of Table I from its counts; precision, recall and F1 in percent, one decimal."""
    precision = correct / detected if detected else 0.0
    recall = correct / data if data else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0
    return {
        "data": data,
        "detected": detected,
        "correct": correct,
        "precision": round(100 * precision, 1),
        "recall": round(100 * recall, 1),
        "f1": round(100 * f1, 1),
    }


@dataclass(frozen=True)
class Timing:
    """Fit time (s) and batched prediction time per window (us), wall clock and this process's CPU."""

    fit_s: float
    fit_cpu_s: float
    predict_us: float
    predict_cpu_us: float

    def as_dict(self) -> dict[str, float]:
        """Rounded for the report."""
        return {
            "fit_s": round(self.fit_s, 4),
            "fit_cpu_s": round(self.fit_cpu_s, 4),
            "predict_us": round(self.predict_us, 2),
            "predict_cpu_us": round(self.predict_cpu_us, 2),
        }


def timed_fit_predict(
    model: WindowClassifier,
    x_train: FloatArray,
    y_train: NDArray[Any],
    x_test: FloatArray,
    clock: Callable[[], float],
    cpu_clock: Callable[[], float],
) -> tuple[NDArray[Any], Timing]:
    """Test predictions and timings.

    The prediction time is measured on the test windows repeated to at least 5000 windows
    in one call (what a batch of windows costs each model). CPU times are reported too:
    on a shared machine the wall clock also counts other processes.
    """
    start, start_cpu = clock(), cpu_clock()
    model.fit(x_train, y_train)
    fit_s, fit_cpu = clock() - start, cpu_clock() - start_cpu
    y_pred = np.asarray(model.predict(x_test))
    big = np.concatenate([x_test] * max(1, math.ceil(5000 / x_test.shape[0])))
    start, start_cpu = clock(), cpu_clock()
    model.predict(big)
    n = big.shape[0]
    return y_pred, Timing(fit_s, fit_cpu, (clock() - start) / n * 1e6, (cpu_clock() - start_cpu) / n * 1e6)
