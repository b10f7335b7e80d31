"""Recognition episodes as recorded: per frame, each subject's ground truth and its associated track.

Also what is found in them (the sit and pass-by :class:`Encounter` s), where the
recognition features come from, and the configuration of the episodes and encounters.
"""

from __future__ import annotations

import enum
import hashlib
import math
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.scenes import SceneConfig
from attendant.types import FloatArray, HumanState
from attendant.validation import require_positive
from attendant.world.furniture import Seat

STATE_CODES = (HumanState.INITIAL, HumanState.WALKING, HumanState.STANDING, HumanState.SITTING)
"""Ground-truth states as small integers (index in this tuple)."""

TRACK_NONE, TRACK_MEASURED, TRACK_COASTING = 0, 1, 2
"""Per-frame status of the subject's associated track."""


class EncounterKind(enum.Enum):
    """What a subject did at a seat."""

    SIT = "sit"
    PASS_BY = "pass_by"


class FeatureSource(enum.Enum):
    """Where the recognition features come from."""

    PIPELINE = "pipeline"
    TRUTH = "truth"


@dataclass(frozen=True)
class Encounter:
    """One subject at one seat (times in s from the episode start).

    Attributes:
        subject: index of the subject in the episode.
        seat_index: index of the seat in the episode's seats.
        kind: sit or pass-by.
        start_s, end_s: the stretch (pass-by: near the seat; sit: from the end of the
            walk to the seat to the SITTING onset).
        event_s: sit: the SITTING onset (the hips reach the seat); pass-by: closest approach.
        leave_s: sit: when the subject stood up again (NaN if it stayed seated).
    """

    subject: int
    seat_index: int
    kind: EncounterKind
    start_s: float
    end_s: float
    event_s: float
    leave_s: float = math.nan


@dataclass(frozen=True, eq=False)
class EpisodeRecord:
    """One simulated episode: ``P`` subjects over ``N`` frames.

    Attributes:
        seed: the episode's simulator seed.
        seats: the scene's seats.
        stamps_s: ``(N,)`` frame times (s).
        truth_xy_m, truth_vel_mps: ``(P, N, 2)`` true torso position and velocity.
        truth_yaw_rad: ``(P, N)`` true body yaw.
        truth_state: ``(P, N)`` index into :data:`STATE_CODES`.
        track_xy_m, track_vel_mps: ``(P, N, 2)`` the associated track (NaN: none).
        track_yaw_rad: ``(P, N)``.
        track_status: ``(P, N)`` ``TRACK_NONE`` / ``TRACK_MEASURED`` / ``TRACK_COASTING``.
        encounters: the encounters found in the ground truth.
    """

    seed: int
    seats: tuple[Seat, ...]
    stamps_s: FloatArray
    truth_xy_m: FloatArray
    truth_vel_mps: FloatArray
    truth_yaw_rad: FloatArray
    truth_state: NDArray[np.int64]
    track_xy_m: FloatArray
    track_vel_mps: FloatArray
    track_yaw_rad: FloatArray
    track_status: NDArray[np.int64]
    encounters: tuple[Encounter, ...]

    @property
    def num_subjects(self) -> int:
        """``P``."""
        return int(self.truth_xy_m.shape[0])


@dataclass(frozen=True)
class DatasetConfig:
    """Episodes and encounters (distances m, durations s).

    Attributes:
        scenes: the random scenes.
        pass_radius_m: a subject this close to a seat's front-centre is passing it.
        min_pass_s: shortest stretch near a seat that counts as a pass-by.
        tail_s: an episode ends once every subject has been still (or seated) this long
            at the end of its script.
        max_duration_s: hard cap on an episode.
        keep_m, acquire_m: track-to-subject association (see :mod:`attendant.evaluation.recognition.episode_sim`).
        follow_distance_m: the robot keeps this far behind the first subject.
        rate_hz: simulation (and scan) rate. 10 Hz (the leg_tracker recordings run at
            7.5 Hz) quarters the generation time against the UTM-30LX's 40 Hz; the
            recognition windows sample at 5 Hz either way.
    """

    scenes: SceneConfig = field(default_factory=SceneConfig)
    pass_radius_m: float = 2.0
    min_pass_s: float = 1.0
    tail_s: float = 1.5
    max_duration_s: float = 22.0
    keep_m: float = 1.0
    acquire_m: float = 0.6
    follow_distance_m: float = 1.2
    rate_hz: float = 10.0

    def __post_init__(self) -> None:
        require_positive(
            self, "pass_radius_m", "min_pass_s", "tail_s", "max_duration_s", "keep_m", "acquire_m", "rate_hz"
        )

    def key(self) -> str:
        """A short hash of every field (part of the cache key)."""
        return hashlib.sha1(repr(asdict(self)).encode()).hexdigest()[:10]
