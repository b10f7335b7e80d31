"""The recognition experiment's design sweep: window period and orientation angle, on the training episodes only."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from attendant.evaluation.recognition.records import EpisodeRecord
from attendant.experiments.recognition_config import RecognitionExperimentConfig, make_hcrf
from attendant.experiments.recognition_scoring import table
from attendant.experiments.recognition_windows import select_sequences, windows_and_labels
from attendant.recognition.features import OrientationKind
from attendant.recognition.online import SIT_LABEL, WindowConfig


def design_sweep(
    train_episodes: Sequence[EpisodeRecord],
    cfg: RecognitionExperimentConfig,
    periods_s: Sequence[float] = (0.1, 0.2, 0.4),
    folds: int = 3,
) -> list[dict[str, Any]]:
    """Window period and orientation angle, chosen on the training episodes only.

    For each period and each :class:`OrientationKind`: the HCRF's F1 in ``folds``-fold
    cross-validation grouped by episode, and how well the orientation feature of the
    last frame alone separates sit from pass-by (ROC AUC, folded to >= 0.5).
    """
    from sklearn.metrics import roc_auc_score

    rows: list[dict[str, Any]] = []
    for period in periods_s:
        for kind in OrientationKind:
            window = WindowConfig(cfg.window.n_frames, period)
            variant = replace(cfg, window=window, features=replace(cfg.features, orientation=kind))
            rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 13]))
            seqs, _ = select_sequences(train_episodes, cfg.train_counts, variant, rng)
            x, y = windows_and_labels(seqs)
            group = np.array([s.episode % folds for s in seqs])
            pred = np.empty_like(y)
            for k in range(folds):
                model = make_hcrf(variant).fit(x[group != k], y[group != k])
                pred[group == k] = model.predict(x[group == k])
            scores = table(y, pred)
            auc = float(roc_auc_score(y == SIT_LABEL, x[:, -1, 2]))
            rows.append(
                {
                    "period_s": period,
                    "rate_hz": round(1.0 / period, 3),
                    "span_s": round(window.span_s, 3),
                    "orientation": kind.value,
                    "cv_f1_total": scores["total"]["f1"],
                    "cv_f1_sit": scores["sit"]["f1"],
                    "angle_auc": round(max(auc, 1.0 - auc), 4),
                }
            )
    return rows
