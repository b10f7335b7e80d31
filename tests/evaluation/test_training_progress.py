"""The training runs counted for a progress bar: the same data, folds and model as without, each step told."""

from __future__ import annotations

import dataclasses

import numpy as np

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_clusters
from attendant.evaluation.perception.training import (
    BagPart,
    ClassifierChoice,
    TrainingConfig,
    TreeShape,
    fit_training_data,
    gather_training_data,
    leave_one_bag_out,
    train_leg_classifier,
)
from attendant.evaluation.perception.training_runs import (
    fit_message,
    gather_training_data_steps,
    leave_one_bag_out_steps,
)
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


def test_gathering_source_by_source_gives_the_same_data() -> None:
    config = dataclasses.replace(CONFIG, positive=(BagPart("p1.bag"), BagPart("p2.bag")), negative=(BagPart("n.bag"),))
    heard: list[tuple[int, int, str]] = []
    told = gather_training_data_steps(config, _Bags(), lambda d, t, w="": heard.append((d, t, w)))
    plain = gather_training_data(config, _Bags())
    for name in ("features", "labels", "is_real", "folds"):
        assert np.array_equal(getattr(told, name), getattr(plain, name)), name
    assert told.counts == plain.counts
    assert [(d, t) for d, t, _ in heard] == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]
    assert [w for _, _, w in heard] == [
        "reading p1.bag",
        "reading p2.bag",
        "reading n.bag",
        "simulating 12 scans",
        "",
    ]


def test_a_fit_counted_tree_by_tree_trains_the_same_model() -> None:
    data = gather_training_data(CONFIG, _Bags())
    heard: list[tuple[int, int]] = []
    told = fit_training_data(data, CONFIG, lambda d, t, w="": heard.append((d, t)))
    plain = train_leg_classifier(CONFIG, _Bags())
    assert heard[0] == (0, 20) and heard[-1] == (20, 20) and len(heard) == 21  # 5 trees x (3 folds + the model)
    assert told.threshold == plain.threshold and told.counts == plain.counts
    probe = np.random.default_rng(0).normal(size=(50, len(FEATURE_NAMES)))
    assert np.array_equal(told.classifier.leg_probability(probe), plain.classifier.leg_probability(probe))
    assert fit_message(CONFIG, data) == "fitting 5 boosted trees 4 times (3 calibration folds, then the model) ..."


def test_the_rbf_svm_fit_is_one_step() -> None:
    config = dataclasses.replace(CONFIG, choice=ClassifierChoice(kind="rbf_svm"))
    heard: list[tuple[int, int]] = []
    fit_training_data(gather_training_data(config, _Bags()), config, lambda d, t, w="": heard.append((d, t)))
    assert heard == [(0, 1), (1, 1)]


def test_training_draws_its_simulated_scans_from_the_scenarios_given(tmp_path) -> None:
    from attendant.evaluation.perception.sim_data import simulated_frames
    from attendant.scenarios.generate import generate, write_scenario
    from attendant.world.scenario import load_scenario

    path = write_scenario(generate("crowd", "train", 3), tmp_path)
    crowd = load_scenario(path)
    assert len(crowd.others) >= 3  # a crowd, unlike any shipped scenario
    frames = list(simulated_frames(SimDataConfig(seed=0, scenarios=(str(path),)), 3))
    shipped = list(simulated_frames(SimDataConfig(seed=0), 3))
    assert all(len(f.people) == 1 + len(crowd.others) for f in frames)
    assert all(len(f.people) == 1 for f in shipped)  # scenario 1 as shipped: the target alone
