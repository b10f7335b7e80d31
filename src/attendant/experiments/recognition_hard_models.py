"""The hard benchmark's window classifiers: fitted on the train windows, their hyperparameters and features chosen on validation.

Each candidate is fitted on the training windows and scored on every validation window by the
average precision of its ``P(sit)`` (threshold-free: the decision threshold is chosen later, on
validation events). The HCRF's features are chosen first: every subset of the track's extras
(:data:`~attendant.recognition.features.TRACK_EXTRAS`) added to the paper's three; the scan
features (:data:`~attendant.recognition.features.SCAN_EXTRAS`) are then added to the best of
those one at a time and all together, as an ablation only (the attendant's recogniser receives
the track alone, so a model using them cannot be shipped). Then ``num_hidden`` x ``l2`` on the
chosen features. The baselines get the same windows and features: logistic regression (``C``),
gradient-boosted trees (:class:`~attendant.recognition.trees.TreeWindowModel`, 150 trees of depth
3 or 5), the pyhcrf peer (its documented ``num_states`` 3, ``c2`` 1, one
fit: it takes tens of seconds), and single-feature thresholds on the last frame (seat distance,
distance to the sitting edge, speed), whose cut is their fitted parameter.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
from attendant.experiments.recognition_hard_data import Windows
from attendant.recognition.baselines import (
    LogisticWindowBaseline,
    PyHCRFBaseline,
    ThresholdBaseline,
    pyhcrf_available,
)
from attendant.recognition.features import FEATURE_NAMES, SCAN_EXTRAS, TRACK_EXTRAS
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import SIT_LABEL, WindowModel
from attendant.recognition.trees import TreeWindowModel


@dataclass
class Fitted:
    """A fitted window model, its features, what it was chosen with, and its fit time (s, wall and CPU).

    ``probabilistic``: its ``P(sit)`` is graded (its decision threshold is tuned), not 0 / 1.
    """

    name: str
    model: WindowModel
    features: tuple[str, ...]
    params: dict[str, Any]
    fit_s: float
    fit_cpu_s: float
    validation_ap: float = float("nan")
    probabilistic: bool = True
    shippable: bool = True
    extra: dict[str, Any] = field(default_factory=dict)


Clock = Callable[[], float]


def complete(x: np.ndarray) -> np.ndarray:
    """Which windows ``(n, T, d)`` have every value finite, shape ``(n,)`` (the online recogniser scores only those)."""
    return np.asarray(np.all(np.isfinite(x), axis=(1, 2)))


def p_sit(model: WindowModel, x: np.ndarray) -> np.ndarray:
    """``P(sit)`` of windows ``x`` ``(n, T, d)``, shape ``(n,)``; 0 for a window with a missing value (not scored)."""
    classes = [str(c) for c in model.classes_]
    out = np.zeros(x.shape[0])
    ok = complete(x)
    if ok.any():
        out[ok] = np.asarray(model.predict_proba(x[ok]))[:, classes.index(SIT_LABEL)]
    return np.nan_to_num(out, nan=0.0)


def average_precision(model: WindowModel, windows: Windows, features: Sequence[str]) -> float:
    """Average precision of ``P(sit)`` over ``windows`` (0-1)."""
    from sklearn.metrics import average_precision_score

    return float(average_precision_score(windows.y == SIT_LABEL, p_sit(model, windows.columns(features))))


def _fit(
    name: str,
    model: Any,
    features: Sequence[str],
    params: dict[str, Any],
    train: Windows,
    validation: Windows,
    clocks: tuple[Clock, Clock],
    **kwargs: Any,
) -> Fitted:
    """Fit ``model`` on the train windows' ``features`` (those with every value), timed, and score it on validation."""
    clock, cpu = clocks
    x = train.columns(features)
    ok = complete(x)
    start, start_cpu = clock(), cpu()
    if isinstance(model, HCRF):
        model.fit(x[ok], train.y[ok], feature_names=features)
    else:
        model.fit(x[ok], train.y[ok])
    fit_s, fit_cpu = clock() - start, cpu() - start_cpu
    fitted = Fitted(name, model, tuple(features), params, fit_s, fit_cpu, **kwargs)
    fitted.validation_ap = average_precision(model, validation, features)
    return fitted


def _hcrf(cfg: HardBenchmarkConfig, num_hidden: int, l2: float) -> HCRF:
    return HCRF(num_hidden=num_hidden, l2=l2, n_restarts=cfg.n_restarts, random_state=cfg.seed)


def hcrf_search(
    cfg: HardBenchmarkConfig, train: Windows, validation: Windows, clocks: tuple[Clock, Clock]
) -> tuple[Fitted, list[dict[str, Any]]]:
    """The HCRF chosen on validation (see the module docstring) and the table of every variant tried."""
    rows: list[dict[str, Any]] = []
    h0, l0 = cfg.num_hidden[0], 1.0 if 1.0 in cfg.l2 else cfg.l2[0]

    def run(features: Sequence[str], num_hidden: int, l2: float, shippable: bool) -> Fitted:
        params = {"num_hidden": num_hidden, "l2": l2}
        f = _fit("hcrf", _hcrf(cfg, num_hidden, l2), features, params, train, validation, clocks, shippable=shippable)
        rows.append(
            {
                "features": list(features),
                "num_hidden": num_hidden,
                "l2": l2,
                "validation_ap": round(f.validation_ap, 4),
                "fit_s": round(f.fit_s, 3),
                "shippable": shippable,
            }
        )
        return f

    subsets = [c for k in range(len(TRACK_EXTRAS) + 1) for c in itertools.combinations(TRACK_EXTRAS, k)]
    track = [run(FEATURE_NAMES + extra, h0, l0, True) for extra in subsets]
    best = max(track, key=lambda f: f.validation_ap)
    scan_sets = [(s,) for s in SCAN_EXTRAS] + [SCAN_EXTRAS]
    for extra in scan_sets:
        run(best.features + extra, h0, l0, False)
    for num_hidden, l2 in itertools.product(cfg.num_hidden, cfg.l2):
        if (num_hidden, l2) != (h0, l0):
            f = run(best.features, num_hidden, l2, True)
            if f.validation_ap > best.validation_ap:
                best = f
    return best, rows


def baseline_search(
    cfg: HardBenchmarkConfig,
    train: Windows,
    validation: Windows,
    features: Sequence[str],
    clocks: tuple[Clock, Clock],
    progress: Callable[[str], None] | None = None,
) -> list[Fitted]:
    """The baselines, each with its hyperparameter chosen on validation (see the module docstring)."""
    out: list[Fitted] = []
    for name, column in (
        ("seat_distance_threshold", "seat_distance_m"),
        ("seat_edge_threshold", "seat_edge_m"),
        ("speed_threshold", "speed_mps"),
    ):
        cut = ThresholdBaseline(0, below=True, feature_names=(column,))
        out.append(_fit(name, cut, (column,), {"feature": column}, train, validation, clocks, probabilistic=False))
        out[-1].params["cut"] = round(cut.cut_, 4)
    grids: list[tuple[str, list[tuple[dict[str, Any], Any]]]] = [
        (
            "logistic_regression",
            [({"C": c}, LogisticWindowBaseline(c, feature_names=features)) for c in (0.1, 1.0, 10.0)],
        ),
        (
            "gradient_boosted_trees",
            [({"depth": d}, TreeWindowModel(depth=d, seed=cfg.seed, feature_names=features)) for d in (3, 5)],
        ),
    ]
    for name, grid in grids:
        tried = [_fit(name, model, features, params, train, validation, clocks) for params, model in grid]
        best = max(tried, key=lambda f: f.validation_ap)
        best.extra["tried"] = [{**f.params, "validation_ap": round(f.validation_ap, 4)} for f in tried]
        out.append(best)
    if cfg.pyhcrf and pyhcrf_available():
        if progress is not None:
            progress("fitting the pyhcrf peer (tens of seconds)")

        peer = PyHCRFBaseline(num_states=3, c2=1.0, seed=cfg.seed, feature_names=features)
        fitted = _fit("pyhcrf", peer, features, {"num_states": 3, "c2": 1.0}, train, validation, clocks)
        fitted.extra["lbfgs_abnormal"] = bool(peer.abnormal_)
        out.append(fitted)
    return out
