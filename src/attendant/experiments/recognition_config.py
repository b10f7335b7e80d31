"""The recognition experiment's configuration, and the HCRF it configures."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from attendant.evaluation.recognition.records import DatasetConfig, FeatureSource
from attendant.recognition.features import FeatureConfig
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import WindowConfig
from attendant.recognition.state_machine import StateMachineConfig


@dataclass(frozen=True)
class RecognitionExperimentConfig:
    """Everything the experiment depends on.

    Attributes:
        seed: seeds the episodes, the window sampling and the learners.
        source: features from the pipeline (tracks) or the ground truth.
        jobs: processes simulating episodes.
        train_counts, test_counts: ``(sit, pass_by)`` sequences per split (the paper's).
        window: frames per window and their period.
        features: orientation kind and clipping.
        sit_from_arrival_s: a sit window ends at a uniformly drawn frame of the sitting-down
            behaviour: from this long after the person arrives at the seat (end of the walk
            to it; then they turn, step back and lower themselves) to ``sit_after_s`` after
            the hips reach the seat (s).
        sit_after_s: see ``sit_from_arrival_s`` (s).
        num_hidden, window_radius, l2, n_restarts: the HCRF's hyperparameters.
        machine: the state machine used for the online figures.
        dataset: episodes and encounters.
    """

    seed: int = 0
    source: FeatureSource = FeatureSource.PIPELINE
    jobs: int = 1
    train_counts: tuple[int, int] = (235, 548)
    test_counts: tuple[int, int] = (61, 135)
    window: WindowConfig = field(default_factory=WindowConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)
    sit_from_arrival_s: float = 0.4
    sit_after_s: float = 0.2
    num_hidden: int = 4
    window_radius: int = 1
    l2: float = 1.0
    n_restarts: int = 3
    machine: StateMachineConfig = field(default_factory=StateMachineConfig)
    dataset: DatasetConfig = field(default_factory=DatasetConfig)

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {self.jobs}")
        if min(self.train_counts + self.test_counts) < 1:
            raise ValueError("every split needs at least one sequence of each class")
        if not (math.isfinite(self.sit_from_arrival_s) and self.sit_from_arrival_s >= 0):
            raise ValueError(f"sit_from_arrival_s must be >= 0, got {self.sit_from_arrival_s}")
        if not (math.isfinite(self.sit_after_s) and self.sit_after_s >= 0):
            raise ValueError(f"sit_after_s must be >= 0, got {self.sit_after_s}")


def make_hcrf(cfg: RecognitionExperimentConfig) -> HCRF:
    """The HCRF with the experiment's hyperparameters."""
    return HCRF(
        num_hidden=cfg.num_hidden,
        window_radius=cfg.window_radius,
        l2=cfg.l2,
        n_restarts=cfg.n_restarts,
        random_state=cfg.seed,
    )
