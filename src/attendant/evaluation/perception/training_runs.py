"""The leg classifier's training runs (``attendant train detector``, ``attendant eval detection-lobo``).

Their default data are the leg_tracker recordings of the shared data folder
(:func:`~attendant.evaluation.perception.training.data_root`): training on positive_1-3
and the first 70 % of negative_2 (positive_4 and the rest of negative_2 are held out for
``eval detection``); leave-one-bag-out over positive_1-4 with negative_2. Bags are named
as on the command line: ``PATH`` or ``PATH@START:END`` (fractions of the bag's scans).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from attendant.evaluation.perception.scores import scores_from_counts
from attendant.evaluation.perception.training import FoldScores, TrainingConfig, TrainingResult, data_root
from attendant.perception.classifier import classifier_kind

LEG_TRACKER = "leg_tracker"
"""The folder of the leg_tracker recordings in the shared data folder."""
TRAINING_POSITIVE = (1, 2, 3)
"""The positive_N_extracted bags trained on by default."""
TRAINING_NEGATIVE_PART = "@0:0.7"
"""The part of negative_2 trained on by default."""
LOBO_POSITIVE = (1, 2, 3, 4)
"""The positive_N_extracted bags of the default leave-one-bag-out."""


def _leg_tracker() -> Path:
    return Path(data_root()) / LEG_TRACKER


def training_bags(
    real: bool, positive: Sequence[str] | None, negative: Sequence[str] | None
) -> tuple[list[str], list[str]]:
    """The positive and negative bags of a training run.

    With ``real``, the bags given (``None``: the defaults of the module docstring); without,
    none (simulated scans only).
    """
    if not real:
        return [], []
    root = _leg_tracker()
    pos = (
        list(positive)
        if positive is not None
        else [str(root / f"positive_{i}_extracted.bag") for i in TRAINING_POSITIVE]
    )
    neg = list(negative) if negative is not None else [f"{root / 'negative_2.bag'}{TRAINING_NEGATIVE_PART}"]
    return pos, neg


def model_metadata(
    config: TrainingConfig, result: TrainingResult, positive: Sequence[str], negative: Sequence[str]
) -> dict[str, object]:
    """What a trained model file records of its training: threshold, data counts, bag names, options."""
    shape = config.choice.trees
    return {
        "threshold": result.threshold,
        "counts": result.counts,
        "positive": [Path(p).name for p in positive],
        "negative": [Path(p).name for p in negative],
        "sim_scans": config.sim.scans,
        "trees": {"trees": shape.trees, "depth": shape.depth, "leaves": shape.leaves},
        "unlabelled_as_negative": config.unlabelled_as_negative,
        "seed": config.seed,
    }


def training_summary(out: Path, result: TrainingResult) -> dict[str, Any]:
    """JSON-ready summary of a model written to ``out``: kind, features, threshold and the data counts."""
    return {
        "out": str(out),
        "kind": classifier_kind(result.classifier),
        "features": list(result.classifier.feature_names_),
        "threshold": result.threshold,
        **result.counts,
    }


def lobo_bags(positive: Sequence[str] | None, negative: str | None) -> tuple[list[str], str]:
    """The positive bags and the negative bag of a leave-one-bag-out (``None``: the defaults)."""
    root = _leg_tracker()
    pos = list(positive) if positive else [str(root / f"positive_{i}_extracted.bag") for i in LOBO_POSITIVE]
    return pos, negative or str(root / "negative_2.bag")


def lobo_figures(folds: Sequence[FoldScores]) -> dict[str, Any]:
    """JSON-ready leave-one-bag-out figures: each fold's scores, the mean and pooled F1.

    ``folds``: one entry per held-out bag with its threshold, its scores (leg_tracker
    protocol) and ``f1_all_clusters`` (unlabelled clusters as non-legs); ``f1_mean``,
    ``f1_pooled`` (from the summed counts) and ``f1_all_clusters_mean``.
    """
    return {
        "folds": [
            {"held_out": f.held_out, "threshold": f.threshold, **f.scores.as_dict(), "f1_all_clusters": f.scores_all.f1}
            for f in folds
        ],
        "f1_mean": sum(f.scores.f1 for f in folds) / len(folds),
        "f1_pooled": scores_from_counts([f.scores for f in folds]).f1,
        "f1_all_clusters_mean": sum(f.scores_all.f1 for f in folds) / len(folds),
    }
