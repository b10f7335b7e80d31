"""The hard recognition benchmark's configuration: families, splits and seeds, window, events, search spaces."""

from __future__ import annotations

from dataclasses import dataclass, field

from attendant.evaluation.recognition.events import EventConfig
from attendant.recognition.features import FeatureConfig
from attendant.recognition.online import WindowConfig
from attendant.recognition.torso_rise import TorsoRiseConfig

TRAIN_FAMILIES = ("turn_back", "stand_up", "crowd", "bench", "pass_by", "cramped", "hesitate")
"""Families trained, tuned and tested on (disjoint seeds per split)."""

HELDOUT_FAMILIES = ("open_room",)
"""Families never seen in training or tuning: only their test seeds are read, once."""

PAPER_TABLE_I = {
    "pass_by": {"data": 135, "detected": 134, "correct": 128, "precision": 95.5, "recall": 94.8, "f1": 95.2},
    "sit": {"data": 61, "detected": 62, "correct": 55, "precision": 88.7, "recall": 90.2, "f1": 89.4},
    "total": {"data": 196, "detected": 196, "correct": 183, "precision": 93.4, "recall": 93.4, "f1": 93.4},
}
"""The paper's Table I (its own data: sit vs pass-by windows from the robot's range data, percent)."""


@dataclass(frozen=True)
class HardBenchmarkConfig:
    """Everything the hard benchmark depends on.

    Attributes:
        families: families of the train, validation and test splits.
        heldout: families kept out of training and tuning (their test split only).
        train_count, validation_count, test_count, heldout_count: scenarios (seeds from each
            split's first) per family.
        seed: seeds the learners and the choice of Table I windows.
        jobs: processes simulating episodes.
        window: frames per window and their period (s).
        features: orientation kind and clipping of the per-frame features.
        events: what counts as an event and its matching windows.
        rise: the rise watch's torso rule in the replay (:mod:`attendant.recognition.torso_rise`).
        sit_from_arrival_s: a training window labelled ``sit`` ends from this long after the arrival at
            the seat to ``sit_after_s`` after the hips reach it (s); windows ending in the
            ``sit_from_arrival_s`` after the arrival, or while the person sits, are not used.
        sit_after_s: see ``sit_from_arrival_s`` (s).
        max_train_windows: training windows kept (all sit windows, then pass-by windows nearest the
            seats first); the fit's cost grows with it.
        num_hidden, l2: the HCRF hyperparameters tried on validation.
        n_restarts: L-BFGS-B starts of each HCRF fit.
        pyhcrf: also run the pyhcrf peer when it is installed (slow: tens of seconds).
        max_sit_edge_m: the pass-by guard's distance to the sitting edge the state machine's search
            starts from (m; :data:`~attendant.experiments.recognition_hard_events.SIT_GRID` holds the
            values tried on validation). 0.55 m from the train split: each of its 142 sittings the
            HCRF recognised was within 0.49 m of the edge, 6 of its 7 false sittings (people standing
            beside a seat) 0.60-0.88 m from it.
        read_test: score the test split and the held-out family (the reported run); False scores
            the validation split in their place and reads nothing else (iterations while designing).
    """

    families: tuple[str, ...] = TRAIN_FAMILIES
    heldout: tuple[str, ...] = HELDOUT_FAMILIES
    train_count: int = 24
    validation_count: int = 10
    test_count: int = 12
    heldout_count: int = 20
    seed: int = 0
    jobs: int = 1
    window: WindowConfig = field(default_factory=WindowConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)
    events: EventConfig = field(default_factory=EventConfig)
    rise: TorsoRiseConfig = field(default_factory=TorsoRiseConfig)
    sit_from_arrival_s: float = 0.4
    sit_after_s: float = 0.2
    max_train_windows: int = 2500
    num_hidden: tuple[int, ...] = (4, 6)
    l2: tuple[float, ...] = (0.3, 1.0, 3.0)
    n_restarts: int = 2
    pyhcrf: bool = True
    max_sit_edge_m: float = 0.55
    read_test: bool = True

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {self.jobs}")
        if min(self.train_count, self.validation_count, self.test_count) < 1 or self.heldout_count < 0:
            raise ValueError("every split needs at least one scenario per family")
        if set(self.families) & set(self.heldout):
            raise ValueError("a held-out family cannot also be trained on")
        if not self.max_sit_edge_m > 0:
            raise ValueError(f"max_sit_edge_m must be positive, got {self.max_sit_edge_m}")
        if not self.num_hidden or not self.l2 or self.max_train_windows < 10:
            raise ValueError("num_hidden and l2 need a value each, max_train_windows at least 10")
