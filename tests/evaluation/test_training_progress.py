"""The training runs counted for a progress bar: the same folds and model as without, each step told."""

from __future__ import annotations

import numpy as np

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_clusters
from attendant.evaluation.perception.training import (
    BagPart,
    ClassifierChoice,
    TrainingConfig,
    TreeShape,
    leave_one_bag_out,
    train_leg_classifier,
)
from attendant.evaluation.perception.training_runs import leave_one_bag_out_steps, train_leg_classifier_steps
from attendant.perception.features import FEATURE_NAMES


class _Bags:
    """Simulated clusters standing in for the bags: a different draw per bag."""

    def __init__(self) -> None:
        self.sets: dict[str, ClusterSet] = {}

    def _read(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        key = f"{part.path}@{part.start}:{part.end}"
        if key not in self.sets:
            self.sets[key] = simulated_clusters(SimDataConfig(scans=12, seed=len(self.sets) + 1), labelling)
        return self.sets[key]

    positive = _read
    negative = _read


CONFIG = TrainingConfig(
    sim=SimDataConfig(scans=12, seed=0), choice=ClassifierChoice(trees=TreeShape(5, 3, None)), seed=0
)


def test_leave_one_bag_out_fold_by_fold_is_the_same_and_counts_the_folds() -> None:
    positive = [BagPart("p1.bag"), BagPart("p2.bag"), BagPart("p3.bag")]
    bags = _Bags()
    heard: list[tuple[int, int, str]] = []
    notes: list[str] = []
    steps = leave_one_bag_out_steps(
        positive, BagPart("n.bag"), 0.7, CONFIG, bags, lambda d, t, w="": heard.append((d, t, w)), notes.append
    )
    plain = leave_one_bag_out(positive, BagPart("n.bag"), 0.7, CONFIG, bags)
    assert steps == plain
    assert [(d, t) for d, t, _ in heard] == [(0, 3), (1, 3), (2, 3), (3, 3)]
    assert heard[0][2] == "fold 1: p1.bag held out" and heard[-1][2] == "done"
    assert notes == ["reading 4 bags and simulating 12 scans ..."]


def test_training_in_told_steps_trains_the_same_model() -> None:
    heard: list[tuple[int, int]] = []
    told = train_leg_classifier_steps(CONFIG, _Bags(), lambda d, t, w="": heard.append((d, t)))
    plain = train_leg_classifier(CONFIG, _Bags())
    assert heard == [(0, 2), (1, 2), (2, 2)]
    assert told.threshold == plain.threshold and told.counts == plain.counts
    probe = np.random.default_rng(0).normal(size=(50, len(FEATURE_NAMES)))
    assert np.array_equal(told.classifier.leg_probability(probe), plain.classifier.leg_probability(probe))
