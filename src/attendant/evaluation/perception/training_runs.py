"""The leg classifier's training runs (``attendant train detector``, ``attendant eval detection-lobo``).

Their default data are the leg_tracker recordings of the shared data folder
(:func:`~attendant.evaluation.perception.training.data_root`): training on positive_1-3
and the first 70 % of negative_2 (positive_4 and the rest of negative_2 are held out for
``eval detection``); leave-one-bag-out over positive_1-4 with negative_2. Bags are named
as on the command line: ``PATH`` or ``PATH@START:END`` (fractions of the bag's scans).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.scores import evaluate_clusters, scores_from_counts
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_clusters
from attendant.evaluation.perception.training import (
    BagPart,
    FoldScores,
    LabelledBags,
    TrainingConfig,
    TrainingData,
    TrainingResult,
    assemble_training_data,
    data_root,
    fit_training_data,
)
from attendant.perception.classifier import classifier_kind
from attendant.progress import Progress, no_progress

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
    config: TrainingConfig,
    result: TrainingResult,
    positive: Sequence[str],
    negative: Sequence[str],
    sim_source: dict[str, Any] | None = None,
) -> dict[str, object]:
    """What a trained model file records of its training: threshold, data counts, bag names, options.

    ``sim_source``: where the simulated scans' scenarios came from (family, split, seeds), recorded as given.
    """
    shape = config.choice.trees
    out: dict[str, object] = {
        "threshold": result.threshold,
        "counts": result.counts,
        "positive": [Path(p).name for p in positive],
        "negative": [Path(p).name for p in negative],
        "sim_scans": config.sim.scans,
        "trees": {"trees": shape.trees, "depth": shape.depth, "leaves": shape.leaves},
        "unlabelled_as_negative": config.unlabelled_as_negative,
        "seed": config.seed,
    }
    if sim_source is not None:
        out["sim_source"] = sim_source
    return out


def training_summary(out: Path, result: TrainingResult, sim_source: dict[str, Any] | None = None) -> dict[str, Any]:
    """JSON-ready summary of a model written to ``out``: kind, features, threshold, the data counts (and ``source``)."""
    summary = {
        "out": str(out),
        "kind": classifier_kind(result.classifier),
        "features": list(result.classifier.feature_names_),
        "threshold": result.threshold,
        **result.counts,
    }
    if sim_source is not None:
        summary["source"] = sim_source
    return summary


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


def leave_one_bag_out_steps(
    positive: Sequence[BagPart],
    negative: BagPart,
    train_fraction: float,
    config: TrainingConfig,
    bags: LabelledBags,
    progress: Progress = no_progress,
    note: Callable[[str], None] | None = None,
) -> list[FoldScores]:
    """:func:`~attendant.evaluation.perception.training.leave_one_bag_out`, fold by fold, telling ``progress``.

    The same folds in the same order (trained on all positive bags but one, the simulated scans
    and the first ``train_fraction`` of ``negative``; tested on the held-out bag and the rest of
    ``negative``). ``note`` hears when the data are being read; ``progress`` counts the folds,
    each one model fitted (the bulk of the time: about 100 s each with the default 150 trees).
    """
    if len(positive) < 2:
        raise ValueError("leave-one-bag-out needs at least two positive bags")
    if not 0.0 < train_fraction < 1.0:
        raise ValueError("train_fraction must be in (0, 1)")
    if note is not None:
        note(f"reading {len(positive) + 1} bags and simulating {config.sim.scans} scans ...")
    lab = config.labelling
    pos_sets = [bags.positive(p, lab) for p in positive]
    cut = negative.start + train_fraction * (negative.end - negative.start)
    neg_train = bags.negative(BagPart(negative.path, negative.start, cut), lab)
    neg_test = bags.negative(BagPart(negative.path, cut, negative.end), lab)
    sim = simulated_clusters(config.sim, lab) if config.sim.scans > 0 else None
    out: list[FoldScores] = []
    progress(0, len(positive), f"fold 1: {Path(positive[0].path).name} held out")
    for i, part in enumerate(positive):
        train = [s for j, s in enumerate(pos_sets) if j != i]
        result = fit_training_data(
            assemble_training_data(train, [neg_train], sim, config.unlabelled_as_negative), config
        )
        test = ClusterSet.concatenate([pos_sets[i], neg_test])
        out.append(
            FoldScores(
                held_out=os.path.basename(part.path),
                threshold=result.threshold,
                scores=evaluate_clusters(result.classifier, test, result.threshold, False),
                scores_all=evaluate_clusters(result.classifier, test, result.threshold, True),
            )
        )
        following = f"fold {i + 2}: {Path(positive[i + 1].path).name} held out" if i + 1 < len(positive) else "done"
        progress(i + 1, len(positive), following)
    return out


def gather_training_data_steps(
    config: TrainingConfig,
    bags: LabelledBags,
    progress: Progress = no_progress,
    simulate: Callable[[SimDataConfig, LabellingConfig], ClusterSet] = simulated_clusters,
) -> TrainingData:
    """:func:`~attendant.evaluation.perception.training.gather_training_data`, source by source, told to ``progress``.

    The same data: each positive bag, each negative bag, then the simulated scans (one step)
    are read and labelled in that order. Then
    :func:`~attendant.evaluation.perception.training.fit_training_data` fits them, counting
    its trees: the bulk of the time, about 100 s with the default 150 trees. ``simulate`` makes
    the simulated clusters (the same ones on an engine: ``attendant.experiments.detector_data``).
    """
    lab = config.labelling
    total = len(config.positive) + len(config.negative) + (1 if config.sim.scans > 0 else 0)
    done = 0

    def reading(part: BagPart) -> str:
        return f"reading {Path(part.path).name}"

    simulating = f"simulating {config.sim.scans} scans"
    order = [reading(p) for p in (*config.positive, *config.negative)] + ([simulating] if config.sim.scans > 0 else [])
    progress(0, total, order[0] if order else "")

    def step() -> None:
        nonlocal done
        done += 1
        progress(done, total, order[done] if done < total else "")

    positive = []
    for part in config.positive:
        positive.append(bags.positive(part, lab))
        step()
    negative = []
    for part in config.negative:
        negative.append(bags.negative(part, lab))
        step()
    sim = None
    if config.sim.scans > 0:
        sim = simulate(config.sim, lab)
        step()
    return assemble_training_data(positive, negative, sim, config.unlabelled_as_negative)


def fit_message(config: TrainingConfig, data: TrainingData) -> str:
    """One line saying what the fit of ``data`` is about to do (to print before the tree count)."""
    if config.choice.kind != "boosted_trees":
        return "fitting the RBF-SVM (calibration folds, then the model) ..."
    folds = len(np.unique(data.folds))
    trees = config.choice.trees.trees
    return f"fitting {trees} boosted trees {folds + 1} times ({folds} calibration folds, then the model) ..."
