"""Training data and training of the leg classifier, from real recordings and the simulator.

Real data (the leg_tracker recordings, see ``../shared/data/README.md``): clusters near
the ``/leg_cluster_positions`` labels of the positive bags are legs; every cluster of a
bag without people is a non-leg. Unlabelled clusters of the positive bags (walls and
furniture, mostly) are non-legs too when ``unlabelled_as_negative`` is set (the default:
measured, it leaves leg_tracker's cluster F1 unchanged and cuts false detections).
A bag's scans can be restricted to a fraction of its length (``fraction``), which is
how a recording is split into a training part and a held-out part.

Simulated data (:mod:`attendant.sim`): a robot following the target of each shipped
scenario at a distance drawn per episode; every cluster of a shin-height scan within
``match_radius_m`` of a true leg is a leg and every other one a non-leg.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.perception.dataset import LEG, UNLABELLED, ClusterSet, LabellingConfig
from attendant.evaluation.perception.scores import DetectionScores
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_clusters
from attendant.perception.classifier import (
    LegClassifier,
    RbfSvmLegClassifier,
    TreeEnsembleLegClassifier,
    check_tree_shape,
)
from attendant.perception.features import FEATURE_NAMES
from attendant.progress import Progress, no_progress
from attendant.types import FloatArray

LABEL_TOPIC = "/leg_cluster_positions"

DEFAULT_FEATURES: tuple[str, ...] = tuple(
    n
    for n in FEATURE_NAMES
    if n
    not in (
        "points",
        "distance_m",
        "mean_curvature_1pm",
        "mean_angular_difference_rad",
        "boundary_regularity_m",
        "inscribed_angle_mean_rad",
        "inscribed_angle_std_rad",
    )
)
"""The default classifier's features: all but those that depend on the range (point count,
distance, and the point-to-point curvature, turning angle and spacing spread, which the
range noise dominates at close range; their range-normalised versions replace them) and
the inscribed angles (no gain, measured; they cost time). The neighbourhood of a cluster
(second and third nearest candidate, the nearest one's width) tells a person's two legs
from the three or four legs of a chair: chosen by leave-one-bag-out on positive_1-3. See
``docs/perception.md``."""

CALIBRATION_FOLDS = 3


@dataclass(frozen=True)
class BagPart:
    """A bag and the fraction ``[start, end)`` of each of its scan topics to use."""

    path: str
    start: float = 0.0
    end: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.start < self.end <= 1.0:
            raise ValueError("need 0 <= start < end <= 1")


def parse_bag_part(text: str) -> BagPart:
    """``PATH`` or ``PATH@START:END`` (fractions of the bag's scans) as a :class:`BagPart`."""
    path, sep, span = text.rpartition("@")
    if not sep or ":" not in span:
        return BagPart(text)
    a, _, b = span.partition(":")
    try:
        return BagPart(path, float(a or 0.0), float(b or 1.0))
    except ValueError as exc:
        raise ValueError(f"bad bag part {text!r}: {exc}") from None


def bag_part_range(items: Sequence[object], part: BagPart) -> range:
    """The indices of ``items`` (a bag's scans in order) that ``part`` selects."""
    n = len(items)
    return range(math.floor(part.start * n), math.floor(part.end * n))


class LabelledBags(Protocol):
    """Where the labelled clusters of leg_tracker-style bags come from (``attendant.io.leg_bags`` reads them)."""

    def positive(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        """Clusters of the labelled scans of a positive bag (legs + unlabelled)."""
        ...

    def negative(self, part: BagPart, labelling: LabellingConfig) -> ClusterSet:
        """Clusters of every scan topic of a bag with no people in it (all non-legs)."""
        ...


def training_arrays(
    data: ClusterSet, unlabelled_as_negative: bool
) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]]:
    """Features ``(n, F)``, 0/1 labels ``(n,)`` and scan indices ``(n,)`` of the candidates to train on."""
    keep = data.candidate & ((data.labels != UNLABELLED) | unlabelled_as_negative)
    labels = (data.labels[keep] == LEG).astype(np.int64)
    return data.features[keep], labels, data.scan_index[keep]


def contiguous_folds(scan_index: NDArray[np.int64], n_folds: int) -> NDArray[np.int64]:
    """Fold ids ``(n,)`` cutting a recording into ``n_folds`` contiguous runs of scans.

    ``scan_index`` ``(n,)``: each cluster's scan number. Neighbouring scans of one
    recording are nearly identical; contiguous runs keep them on one side of a split.
    """
    if scan_index.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    lo, hi = int(scan_index.min()), int(scan_index.max())
    return np.minimum((n_folds * (scan_index - lo)) // max(hi - lo + 1, 1), n_folds - 1).astype(np.int64)


@dataclass(frozen=True)
class TreeShape:
    """The boosted trees' size: ``trees``, maximum ``depth`` and ``leaves`` per tree (``None``: no limit).

    The default (150 trees of depth <= 5) was chosen by leave-one-bag-out on positive_1-3
    (see ``docs/perception.md``)."""

    trees: int = 150
    depth: int | None = 5
    leaves: int | None = None

    def __post_init__(self) -> None:
        check_tree_shape(self.trees, self.depth, self.leaves)


@dataclass(frozen=True)
class ClassifierChoice:
    """Which learner, which feature columns and (boosted trees) the trees' size."""

    kind: str = "boosted_trees"
    features: tuple[str, ...] = DEFAULT_FEATURES
    trees: TreeShape = field(default_factory=TreeShape)

    def __post_init__(self) -> None:
        if self.kind not in ("rbf_svm", "boosted_trees"):
            raise ValueError("kind must be 'rbf_svm' or 'boosted_trees'")
        unknown = set(self.features) - set(FEATURE_NAMES)
        if unknown:
            raise ValueError(f"unknown features {sorted(unknown)}")


def fit_classifier(
    choice: ClassifierChoice,
    features: FloatArray,
    labels: NDArray[np.int64],
    seed: int = 0,
    folds: NDArray[np.int64] | None = None,
    negative_weight: float = 1.0,
    progress: Progress = no_progress,
) -> RbfSvmLegClassifier | TreeEnsembleLegClassifier:
    """Fit the learner of ``choice`` on ``features`` ``(n, F)`` / ``labels`` ``(n,)``.

    ``folds`` ``(n,)``: calibration folds; ``negative_weight``: how many non-legs each
    kept non-leg stands for (the probabilities then refer to the full data's frequencies).
    ``progress``: the boosted trees count every tree of every fit (calibration folds, then
    the model); the RBF-SVM is one step.
    """
    if choice.kind == "rbf_svm":
        progress(0, 1, "the RBF-SVM (calibration folds, then the model)")
        svm = RbfSvmLegClassifier(choice.features, FEATURE_NAMES).fit(features, labels, seed, folds, negative_weight)
        progress(1, 1, "")
        return svm
    shape = choice.trees
    trees = TreeEnsembleLegClassifier(
        choice.features, FEATURE_NAMES, trees=shape.trees, depth=shape.depth, leaves=shape.leaves
    )
    return trees.fit(features, labels, seed, folds, negative_weight, progress)


def subsample_negatives(labels: NDArray[np.int64], max_ratio: float, rng: np.random.Generator) -> NDArray[np.int64]:
    """Indices (sorted) keeping every positive and at most ``max_ratio`` random negatives per positive."""
    pos = np.flatnonzero(labels == 1)
    neg = np.flatnonzero(labels == 0)
    limit = int(max_ratio * max(pos.shape[0], 1))
    if neg.shape[0] > limit:
        neg = rng.choice(neg, size=limit, replace=False)
    return np.sort(np.concatenate([pos, neg]))


def data_root() -> str:
    """The shared real-data folder: ``$ATTENDANT_DATA`` or ``../shared/data`` beside the project."""
    env = os.environ.get("ATTENDANT_DATA")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "..", "..", "..", "..", "shared", "data"))


@dataclass(frozen=True)
class TrainingConfig:
    """A training run: data, learner, negative subsampling and seed.

    ``positive`` / ``negative``: leg_tracker-style bags (see the module docstring).
    ``sim``: simulated scans (``sim.scans == 0`` for none). ``negative_ratio``: at most
    this many non-legs per leg are kept (random), which bounds the SVM's size.
    """

    positive: tuple[BagPart, ...] = ()
    negative: tuple[BagPart, ...] = ()
    sim: SimDataConfig = field(default_factory=lambda: SimDataConfig(scans=0))
    choice: ClassifierChoice = field(default_factory=ClassifierChoice)
    labelling: LabellingConfig = field(default_factory=LabellingConfig)
    unlabelled_as_negative: bool = True
    negative_ratio: float = 10.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.negative_ratio > 0.0:
            raise ValueError("negative_ratio must be > 0")


@dataclass(frozen=True, eq=False)
class TrainingResult:
    """The fitted classifier, its F1-optimal threshold (from held-out folds) and the data counts."""

    classifier: LegClassifier
    threshold: float
    counts: dict[str, int]


@dataclass(frozen=True, eq=False)
class TrainingData:
    """Training rows: features ``(n, F)``, 0/1 labels ``(n,)``, which are real ``(n,)``, calibration folds ``(n,)``."""

    features: FloatArray
    labels: NDArray[np.int64]
    is_real: NDArray[np.bool_]
    folds: NDArray[np.int64]
    counts: dict[str, int]


def assemble_training_data(
    positive: Sequence[ClusterSet],
    negative: Sequence[ClusterSet],
    sim: ClusterSet | None,
    unlabelled_as_negative: bool,
) -> TrainingData:
    """Training rows from the cluster sets of positive bags, negative bags and the simulator.

    Calibration folds: with two or more positive bags, positive bag ``j`` is fold
    ``j mod K`` (``K = min(3, bags)``), so that the held-out probabilities that fit the
    sigmoid and choose the threshold come from a recording the model has not seen
    (across rooms and ranges); the negative bags and the simulated scans are cut into
    ``K`` contiguous runs. With fewer positive bags every source is cut into 3 runs.
    """
    k = min(CALIBRATION_FOLDS, len(positive)) if len(positive) >= 2 else CALIBRATION_FOLDS
    xs: list[FloatArray] = []
    ys: list[NDArray[np.int64]] = []
    fs: list[NDArray[np.int64]] = []
    counts: dict[str, int] = {}
    for j, data in enumerate(positive):
        x, y, scan = training_arrays(data, unlabelled_as_negative)
        xs.append(x)
        ys.append(y)
        fs.append(np.full(y.shape[0], j % k, dtype=np.int64) if len(positive) >= 2 else contiguous_folds(scan, k))
    for data in negative:
        x, y, scan = training_arrays(data, True)
        xs.append(x)
        ys.append(y)
        fs.append(contiguous_folds(scan, k))
    real = sum(y.shape[0] for y in ys)
    counts["real_legs"] = int(sum(int(y.sum()) for y in ys))
    counts["real_non_legs"] = int(real - counts["real_legs"])
    if sim is not None and sim.size:
        x, y, scan = training_arrays(sim, True)
        xs.append(x)
        ys.append(y)
        fs.append(contiguous_folds(scan, k))
        counts["sim_legs"] = int(y.sum())
        counts["sim_non_legs"] = int(y.shape[0] - y.sum())
    total = sum(y.shape[0] for y in ys)
    if total == 0:
        raise ValueError("no training data: give positive/negative bags or simulated scans")
    return TrainingData(np.concatenate(xs), np.concatenate(ys), np.arange(total) < real, np.concatenate(fs), counts)


def gather_training_data(config: TrainingConfig, bags: LabelledBags) -> TrainingData:
    """Read and label the bags and simulated scans of ``config`` (see :func:`assemble_training_data`)."""
    positive = [bags.positive(p, config.labelling) for p in config.positive]
    negative = [bags.negative(p, config.labelling) for p in config.negative]
    sim = simulated_clusters(config.sim, config.labelling) if config.sim.scans > 0 else None
    return assemble_training_data(positive, negative, sim, config.unlabelled_as_negative)


def train_leg_classifier(config: TrainingConfig, bags: LabelledBags) -> TrainingResult:
    """Gather the data of ``config``, subsample non-legs, fit, and pick the F1-optimal threshold.

    The threshold maximises F1 over the classifier's held-out (cross-validated)
    probabilities, with the subsampled non-legs weighted back to their full count. When
    real recordings are part of the data, only their clusters choose the threshold
    (simulated legs are easier, and a threshold fitted to them is too strict on real scans).
    """
    return fit_training_data(gather_training_data(config, bags), config)


def fit_training_data(data: TrainingData, config: TrainingConfig, progress: Progress = no_progress) -> TrainingResult:
    """Subsample the non-legs of ``data``, fit the learner of ``config`` and choose its threshold.

    ``progress`` counts the fit (:func:`fit_classifier`): the model is the same without it.
    """
    from attendant.evaluation.perception.scores import best_f1_threshold

    x, y, is_real, folds, counts = data.features, data.labels, data.is_real, data.folds, dict(data.counts)
    if int(y.sum()) == 0 or int(y.sum()) == y.shape[0]:
        raise ValueError("training data must hold both legs and non-legs")
    rng = np.random.default_rng(config.seed)
    keep = subsample_negatives(y, config.negative_ratio, rng)
    x, y, is_real, folds = x[keep], y[keep], is_real[keep], folds[keep]
    counts["used_legs"] = int(y.sum())
    counts["used_non_legs"] = int(y.shape[0] - y.sum())
    all_non_legs_total = counts["real_non_legs"] + counts.get("sim_non_legs", 0)
    clf = fit_classifier(
        config.choice,
        x,
        y,
        config.seed,
        folds,
        max(all_non_legs_total / max(counts["used_non_legs"], 1), 1.0),
        progress,
    )
    chooser = is_real if is_real.any() and y[is_real].any() else np.ones(y.shape[0], dtype=bool)
    # Non-legs were subsampled: weight them back to their share in the data for the threshold.
    all_non_legs = (
        counts["real_non_legs"] if chooser is is_real else counts["real_non_legs"] + counts.get("sim_non_legs", 0)
    )
    used_non_legs = int((y[chooser] == 0).sum())
    weight = all_non_legs / max(used_non_legs, 1)
    threshold = best_f1_threshold(clf.held_out_probability_[chooser], y[chooser] == 1, negative_weight=max(weight, 1.0))
    return TrainingResult(clf, threshold, counts)


@dataclass(frozen=True)
class FoldScores:
    """One leave-one-bag-out fold: the held-out bag, the model's threshold and its scores.

    ``scores``: leg_tracker protocol (labelled legs of the held-out bag against the
    held-out part of the negative bag); ``scores_all``: also every unlabelled cluster of
    the held-out bag counted as a non-leg.
    """

    held_out: str
    threshold: float
    scores: DetectionScores
    scores_all: DetectionScores


def leave_one_bag_out(
    positive: Sequence[BagPart], negative: BagPart, train_fraction: float, config: TrainingConfig, bags: LabelledBags
) -> list[FoldScores]:
    """Train on all positive bags but one (+ ``config.sim`` + the first ``train_fraction`` of ``negative``), test on it.

    Each fold tests on the held-out positive bag and the last ``1 - train_fraction`` of
    ``negative``; ``config``'s learner, labelling, sim data and subsampling are used
    (its own ``positive`` / ``negative`` are ignored). Every bag is read and labelled
    once; the simulated scans are generated once.
    """
    from attendant.evaluation.perception.scores import evaluate_clusters

    if len(positive) < 2:
        raise ValueError("leave-one-bag-out needs at least two positive bags")
    if not 0.0 < train_fraction < 1.0:
        raise ValueError("train_fraction must be in (0, 1)")
    lab = config.labelling
    pos_sets = [bags.positive(p, lab) for p in positive]
    span = negative.end - negative.start
    cut = negative.start + train_fraction * span
    neg_train = bags.negative(BagPart(negative.path, negative.start, cut), lab)
    neg_test = bags.negative(BagPart(negative.path, cut, negative.end), lab)
    sim = simulated_clusters(config.sim, lab) if config.sim.scans > 0 else None
    out = []
    for i, part in enumerate(positive):
        train = [s for j, s in enumerate(pos_sets) if j != i]
        data = assemble_training_data(train, [neg_train], sim, config.unlabelled_as_negative)
        result = fit_training_data(data, config)
        test = ClusterSet.concatenate([pos_sets[i], neg_test])
        out.append(
            FoldScores(
                held_out=os.path.basename(part.path),
                threshold=result.threshold,
                scores=evaluate_clusters(result.classifier, test, result.threshold, False),
                scores_all=evaluate_clusters(result.classifier, test, result.threshold, True),
            )
        )
    return out
