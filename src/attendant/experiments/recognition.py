"""The paper's recognition experiment (Sec. IV-A, Table I), on simulated people.

Train on 235 sit + 548 pass-by sequences, test on 61 sit + 135 pass-by (the paper's
split), each sequence one 5-frame window (:mod:`attendant.evaluation.recognition.dataset`). The
HCRF is scored with Table I's columns (per class: data, detected, correct, precision,
recall, F1; the total row counts every sequence, so its three figures equal the
accuracy, as in the paper). Baselines on the same windows: logistic regression on the
flattened window and, when installed, pyhcrf. Online figures replay every test subject's
whole episode through the state machine frame by frame: the sit latency (SITTING
transition minus the moment the hips reach the seat) and the share of test pass-bys
during which a false SITTING transition happened.

The parts: the configuration (:mod:`attendant.experiments.recognition_config`), the
sequences and their windows (:mod:`attendant.experiments.recognition_windows`), Table I
and the timings (:mod:`attendant.experiments.recognition_scoring`), the online figures
(:mod:`attendant.experiments.recognition_online`), the design sweep
(:mod:`attendant.experiments.recognition_sweep`) and the Markdown report
(:mod:`attendant.experiments.recognition_report`). This module loads the episodes and
runs the models.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.dataset import episodes_cached
from attendant.evaluation.recognition.records import (
    TRACK_MEASURED,
    Encounter,
    EncounterKind,
    EpisodeRecord,
    FeatureSource,
)
from attendant.experiments.recognition_config import RecognitionExperimentConfig, make_hcrf
from attendant.experiments.recognition_online import online_figures
from attendant.experiments.recognition_scoring import table, timed_fit_predict
from attendant.experiments.recognition_sweep import design_sweep
from attendant.experiments.recognition_windows import select_sequences, windows_and_labels
from attendant.recognition.baselines import LogisticWindowBaseline, PyHCRFBaseline, pyhcrf_available
from attendant.types import FloatArray


def _usable_rule(cfg: RecognitionExperimentConfig) -> Callable[[EpisodeRecord, Encounter], bool]:
    """Generation stops once this many encounters have a measured target around their window."""

    def usable(record: EpisodeRecord, enc: Encounter) -> bool:
        if cfg.source is FeatureSource.TRUTH:
            return True
        t = record.stamps_s
        lo = np.searchsorted(t, (enc.event_s if enc.kind is EncounterKind.SIT else enc.start_s) - cfg.window.span_s)
        hi = np.searchsorted(t, enc.event_s + 0.3 if enc.kind is EncounterKind.SIT else enc.end_s)
        status = record.track_status[enc.subject, lo:hi]
        return bool(status.size and np.mean(status == TRACK_MEASURED) >= 0.5)

    return usable


def load_splits(
    cfg: RecognitionExperimentConfig, progress: Callable[[str], None] | None
) -> tuple[list[EpisodeRecord], list[EpisodeRecord], dict[str, str]]:
    """Train and test episodes (cached), with ~10 % spare encounters."""
    usable = _usable_rule(cfg)
    paths: dict[str, str] = {}
    splits: list[list[EpisodeRecord]] = []
    for split, (n_sit, n_pass) in (("train", cfg.train_counts), ("test", cfg.test_counts)):
        spare_sit, spare_pass = math.ceil(n_sit * 1.1) + 2, math.ceil(n_pass * 1.1) + 2
        episodes, path = episodes_cached(
            cfg.seed, split, spare_sit, spare_pass, cfg.dataset, cfg.source, cfg.jobs, usable, progress
        )
        splits.append(episodes)
        paths[split] = str(path)
    return splits[0], splits[1], paths


def run_baselines(
    cfg: RecognitionExperimentConfig,
    x_train: FloatArray,
    y_train: NDArray[Any],
    x_test: FloatArray,
    y_test: NDArray[Any],
    clock: Callable[[], float],
    cpu_clock: Callable[[], float],
) -> dict[str, Any]:
    """Logistic regression and (when installed) the peer pyhcrf on the same windows ``(S, T, 3)``.

    Per model: its Table I (:func:`table`) and timings; pyhcrf also reports whether its
    L-BFGS ended abnormally. Without pyhcrf, ``pyhcrf`` is None and ``pyhcrf_reason`` says why.
    """
    baselines: dict[str, Any] = {}
    lr_pred, lr_time = timed_fit_predict(LogisticWindowBaseline(), x_train, y_train, x_test, clock, cpu_clock)
    baselines["logistic_regression"] = {"table": table(y_test, lr_pred), **lr_time.as_dict()}
    if pyhcrf_available():
        peer = PyHCRFBaseline(num_states=3, c2=1.0, seed=cfg.seed)
        py_pred, py_time = timed_fit_predict(peer, x_train, y_train, x_test, clock, cpu_clock)
        baselines["pyhcrf"] = {
            "table": table(y_test, py_pred),
            **py_time.as_dict(),
            "lbfgs_abnormal": bool(peer.abnormal_),
            "lbfgs_message": peer.message_,
            "num_states": 3,
        }
    else:
        baselines["pyhcrf"] = None
        baselines["pyhcrf_reason"] = "pyhcrf is not installed (optional peer; see docs/recognition.md)"
    return baselines


def run_recognition_experiment(
    cfg: RecognitionExperimentConfig,
    clock: Callable[[], float] = time.perf_counter,
    cpu_clock: Callable[[], float] = time.process_time,
    progress: Callable[[str], None] | None = None,
    sweep: bool = False,
    save_model: Path | None = None,
) -> dict[str, Any]:
    """Run Table I and the online figures; a JSON-ready dict.

    With ``sweep``, also :func:`~attendant.experiments.recognition_sweep.design_sweep`; with ``save_model``, the trained HCRF is
    written there (JSON).
    """
    train_eps, test_eps, paths = load_splits(cfg, progress)
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 11]))
    train_seq, train_skip = select_sequences(train_eps, cfg.train_counts, cfg, rng)
    test_seq, test_skip = select_sequences(test_eps, cfg.test_counts, cfg, rng)
    x_train, y_train = windows_and_labels(train_seq)
    x_test, y_test = windows_and_labels(test_seq)
    hcrf = make_hcrf(cfg)
    y_pred, hcrf_time = timed_fit_predict(hcrf, x_train, y_train, x_test, clock, cpu_clock)
    start = clock()
    hcrf.predict(x_test[:1])
    single_us = (clock() - start) * 1e6
    if save_model is not None:
        hcrf.save(save_model)
    baselines = run_baselines(cfg, x_train, y_train, x_test, y_test, clock, cpu_clock)
    if progress is not None:
        progress("online replay of the test subjects")
    online = online_figures(hcrf, test_eps, test_seq, cfg)
    hcrf_table = table(y_test, y_pred)
    design = None
    if sweep:
        if progress is not None:
            progress("design sweep (window period x orientation, cross-validated on the training episodes)")
        design = design_sweep(train_eps, cfg)
    return {
        "experiment": "recognition",
        "seed": cfg.seed,
        "features": cfg.source.value,
        "orientation": cfg.features.orientation.value,
        "window": {
            "frames": cfg.window.n_frames,
            "period_s": cfg.window.period_s,
            "rate_hz": round(1.0 / cfg.window.period_s, 3),
            "span_s": round(cfg.window.span_s, 3),
        },
        "split": {
            "train": {
                "sit": cfg.train_counts[0],
                "pass_by": cfg.train_counts[1],
                "episodes": len({s.episode for s in train_seq}),
            },
            "test": {
                "sit": cfg.test_counts[0],
                "pass_by": cfg.test_counts[1],
                "episodes": len({s.episode for s in test_seq}),
            },
            "skipped_without_usable_window": {"train": train_skip, "test": test_skip},
        },
        "cache": paths,
        "table": hcrf_table,
        "hcrf": {
            **hcrf_time.as_dict(),
            "predict_one_window_us": round(single_us, 1),
            "num_hidden": cfg.num_hidden,
            "window_radius": cfg.window_radius,
            "l2": cfg.l2,
            "n_restarts": cfg.n_restarts,
            "objective": round(hcrf.objective_, 4),
            "restart_objectives": [round(v, 4) for v in hcrf.restart_objectives_],
        },
        "baselines": baselines,
        "online": online,
        "design": design,
    }
