"""The target's state machine (the paper's Fig. 4, with a Standing state added).

::

    INITIAL --moving--> WALKING --HCRF sit--> SITTING --stood up--> WALKING
       |                 |   ^                  ^
       |          stopped|   |moving            |HCRF sit
       +---stopped--> STANDING ------------------+

Transitions happen only on sampled frames (:mod:`attendant.recognition.online`) whose
evidence is complete: a missing or coasting frame, or a NaN feature, never causes one.

- moving: the mean speed of the window is at least ``walk_speed_mps``.
- started (from INITIAL only): ``start_frames`` consecutive measured frames at least
  ``walk_speed_mps`` fast. A person who sets off is followed at once, without waiting for a
  full window (0.8 s), which would leave the robot that much behind a walker.
- stopped: every frame of the window is slower than ``stop_speed_mps``, or (when
  ``stop_mean_speed_mps`` is set) the window's mean speed is below it and no frame reaches
  ``walk_speed_mps``: the tracked legs of a person standing still jitter at 0.1-0.2 m/s.
- HCRF sit: ``sit_windows`` consecutive windows with ``P(sit) >= sit_threshold`` whose
  last frame is within ``max_sit_distance_m`` of a seat, and (the pass-by guard) within
  ``max_sit_edge_m`` of its sitting edge: one sits down from the front of the seat, so a
  person who stands still beside a chair or a bench's end, where the window looks like one
  about to sit, is not taken for seated (the streak carries on: a sitter is recognised once
  they are that close).
- stood up (from SITTING): the last frame is at least ``walk_speed_mps`` fast and its
  distance to the seat sat on has grown by ``leave_distance_m`` over the window.
- rising (from SITTING to STANDING, :meth:`StateMachine.rise`): the torso seen at waist
  height moved off where it sat (:mod:`attendant.system.rising`), before the legs move.
  For ``resit_block_s`` after it no sitting is recognised: a person who has just stood up
  is slow and next to the seat, like one about to sit.

Every transition is logged with its time, the rule that fired and the numbers it saw.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from attendant.recognition.features import ALL_FEATURES, FeatureConfig, StateFeatures, state_features
from attendant.recognition.online import OnlineRecognizer, RecognizerConfig, WindowModel, WindowScore
from attendant.types import HumanState, Track
from attendant.validation import require_positive
from attendant.world.furniture import Seat

_EDGE = ALL_FEATURES.index("seat_edge_m")


@dataclass(frozen=True)
class StateMachineConfig:
    """Thresholds of the state machine.

    Attributes:
        recognizer: window and sit decision of the online recogniser.
        features: how tracks become features.
        sit_windows: consecutive sitting windows needed to enter SITTING.
        walk_speed_mps: mean window speed that counts as walking (m/s).
        stop_speed_mps: speed below which every window frame must be to count as stopped (m/s).
        leave_distance_m: growth of the distance to the seat, over one window, that
            (with walking speed) means the person stood up and left (m).
        use_standing: enter STANDING when the person stops; False keeps the paper's
            three states (a stopped person stays WALKING).
        dwell_sit_s: a STANDING person who stays stopped within ``dwell_max_distance_m`` of a
            seat for this long is taken to be seated (s; ``inf`` switches the rule off). The
            HCRF fires on the act of sitting down; a person who sat down unseen, or in a way
            the model did not expect, is still recognised once they stay.
        dwell_max_distance_m: how close to the seat's front-centre the dwelling person must be
            (m); 0.8 m covers a person sitting at the end of a 1.5 m bench, whose tracked legs
            are 0.2 m in front of it and 0.55 m to the side of the centre.
        start_frames: consecutive measured frames (one per :meth:`StateMachine.update`) at
            walking speed that take INITIAL to WALKING without a full window.
        resit_block_s: after a rise, no sitting is recognised for this long (s).
        stop_mean_speed_mps: a window whose mean speed is below this and whose every frame is
            slower than ``walk_speed_mps`` also counts as stopped (m/s; 0 switches it off).
        max_sit_edge_m: the pass-by guard: the HCRF sit needs the window's last frame within
            this distance of the nearest seat's sitting edge (``seat_edge_m``; m; ``inf``
            switches it off, and a NaN distance passes nothing but ``inf``).
    """

    recognizer: RecognizerConfig = field(default_factory=RecognizerConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)
    sit_windows: int = 2
    walk_speed_mps: float = 0.3
    stop_speed_mps: float = 0.15
    leave_distance_m: float = 0.3
    use_standing: bool = True
    dwell_sit_s: float = 3.0
    dwell_max_distance_m: float = 0.8
    start_frames: int = 1
    resit_block_s: float = 4.0
    max_sit_edge_m: float = math.inf
    stop_mean_speed_mps: float = 0.0

    def __post_init__(self) -> None:
        if self.sit_windows < 1:
            raise ValueError(f"sit_windows must be >= 1, got {self.sit_windows}")
        if self.start_frames < 1:
            raise ValueError(f"start_frames must be >= 1, got {self.start_frames}")
        require_positive(self, "walk_speed_mps", "stop_speed_mps", "leave_distance_m")
        if not (self.dwell_sit_s > 0 and self.dwell_max_distance_m > 0 and self.max_sit_edge_m > 0):
            raise ValueError("dwell_sit_s, dwell_max_distance_m and max_sit_edge_m must be positive")
        if not 0.0 <= self.stop_mean_speed_mps < self.walk_speed_mps:
            raise ValueError("stop_mean_speed_mps must be in [0, walk_speed_mps)")
        if self.stop_speed_mps >= self.walk_speed_mps:
            raise ValueError("stop_speed_mps must be below walk_speed_mps (hysteresis)")


@dataclass(frozen=True)
class Transition:
    """One logged state change.

    Attributes:
        stamp_s: time of the frame that caused it (s).
        from_state: state before.
        to_state: state after.
        reason: the rule that fired (``started``, ``moving``, ``stopped``, ``hcrf_sit``,
            ``stood_up``, ``dwell_at_seat``).
        evidence: the numbers the rule saw (speeds m/s, distances m, probabilities).
        seat_id: the seat concerned, if any.
    """

    stamp_s: float
    from_state: HumanState
    to_state: HumanState
    reason: str
    evidence: Mapping[str, float] = field(default_factory=dict)
    seat_id: str | None = None


class StateMachine:
    """Initial -> Walking <-> Standing, -> Sitting on HCRF evidence, Sitting -> Walking on standing up."""

    def __init__(self, model: WindowModel, config: StateMachineConfig) -> None:
        self.config = config
        self.recognizer = OnlineRecognizer(model, config.recognizer)
        self.state = HumanState.INITIAL
        self.seat_id: str | None = None
        self.last_score: WindowScore | None = None
        self._log: list[Transition] = []
        self._dwell_since_s: float | None = None
        self._fast_frames = 0
        self._rose_at_s = -math.inf

    @property
    def transitions(self) -> tuple[Transition, ...]:
        """Every transition so far, oldest first."""
        return tuple(self._log)

    def rise(self, stamp_s: float, torso_shift_m: float) -> HumanState:
        """The seated target's torso moved ``torso_shift_m`` off where it sat: SITTING -> STANDING."""
        if self.state is HumanState.SITTING:
            self._go(stamp_s, HumanState.STANDING, "rising", {"torso_shift_m": torso_shift_m})
            self._rose_at_s = stamp_s
            self._dwell_since_s = None
        return self.state

    def update(self, stamp_s: float, track: Track | None, seats: Sequence[Seat]) -> HumanState:
        """One control cycle: the target's track (map frame; None when not seen) and the seats."""
        return self.update_features(state_features(stamp_s, track, seats, self.config.features))

    def update_features(self, features: StateFeatures) -> HumanState:
        """One control cycle from precomputed features; returns the (possibly new) state."""
        if self.state is HumanState.INITIAL:
            fast = features.valid and features.speed_mps >= self.config.walk_speed_mps
            self._fast_frames = self._fast_frames + 1 if fast else 0
            if self._fast_frames >= self.config.start_frames:
                evidence = {"speed_mps": features.speed_mps, "frames": float(self._fast_frames)}
                self._go(features.stamp_s, HumanState.WALKING, "started", evidence)
        score = self.recognizer.update(features)
        if score is None:
            return self.state
        self.last_score = score
        if score.valid:  # complete window of measured, finite frames
            self._decide(score)
        return self.state

    def _go(
        self, stamp_s: float, to_state: HumanState, reason: str, evidence: dict[str, float], seat_id: str | None = None
    ) -> None:
        """Log and make the transition at ``stamp_s``; ``seat_id``: the seat sat on, when entering SITTING."""
        seat = seat_id if to_state is HumanState.SITTING else self.seat_id
        self._log.append(Transition(stamp_s, self.state, to_state, reason, evidence, seat))
        self.seat_id = seat_id if to_state is HumanState.SITTING else None
        self.state = to_state

    def _decide(self, score: WindowScore) -> None:
        cfg = self.config
        speeds, dists = score.frames[:, 0], score.frames[:, 1]
        mean_speed = float(np.mean(speeds))
        if self.state is HumanState.SITTING:
            growth = float(dists[-1] - np.min(dists))
            if speeds[-1] >= cfg.walk_speed_mps and growth >= cfg.leave_distance_m:
                self._go(
                    score.stamp_s,
                    HumanState.WALKING,
                    "stood_up",
                    {"speed_mps": float(speeds[-1]), "distance_growth_m": growth, "seat_distance_m": float(dists[-1])},
                )
            return
        just_rose = score.stamp_s - self._rose_at_s < cfg.resit_block_s
        edge = float(score.frames[-1, _EDGE])
        at_front = math.isinf(cfg.max_sit_edge_m) or edge <= cfg.max_sit_edge_m  # NaN: not at the front
        if score.sit_streak >= cfg.sit_windows and not just_rose and at_front:
            evidence = {
                "p_sit": score.p_sit,
                "windows": float(score.sit_streak),
                "seat_distance_m": float(dists[-1]),
                "seat_edge_m": edge,
            }
            self._go(score.stamp_s, HumanState.SITTING, "hcrf_sit", evidence, score.seat_id)
            return
        moving = mean_speed >= cfg.walk_speed_mps
        stopped = bool(np.all(speeds < cfg.stop_speed_mps)) or (
            mean_speed < cfg.stop_mean_speed_mps and bool(np.all(speeds < cfg.walk_speed_mps))
        )
        evidence = {"mean_speed_mps": mean_speed, "max_speed_mps": float(np.max(speeds)), "p_sit": score.p_sit}
        if self.state is HumanState.INITIAL:
            if moving or (stopped and not cfg.use_standing):
                self._go(score.stamp_s, HumanState.WALKING, "moving" if moving else "stopped", evidence)
            elif stopped:
                self._go(score.stamp_s, HumanState.STANDING, "stopped", evidence)
        elif self.state is HumanState.WALKING:
            if stopped and cfg.use_standing:
                self._go(score.stamp_s, HumanState.STANDING, "stopped", evidence)
        elif self.state is HumanState.STANDING and moving:
            self._go(score.stamp_s, HumanState.WALKING, "moving", evidence)
        if (
            self.state is HumanState.STANDING
            and stopped
            and float(dists[-1]) <= cfg.dwell_max_distance_m
            and not just_rose
        ):
            if self._dwell_since_s is None:
                self._dwell_since_s = score.stamp_s
            elif score.stamp_s - self._dwell_since_s >= cfg.dwell_sit_s:
                dwell = {"dwell_s": score.stamp_s - self._dwell_since_s, "seat_distance_m": float(dists[-1])}
                evidence = {**dwell, "p_sit": score.p_sit}
                self._go(score.stamp_s, HumanState.SITTING, "dwell_at_seat", evidence, score.seat_id)
        else:
            self._dwell_since_s = None
