"""The state machine's pass-by guard (distance to the sitting edge) and its stop rule for jittery legs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.recognition.features import StateFeatures
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.types import FloatArray, HumanState

DT_S = 0.1


class _Sure:
    """A window model that is sure every window is a sitting (``P(sit)`` 0.99)."""

    classes_ = np.array(["pass_by", "sit"])

    def predict_proba(self, x: FloatArray) -> FloatArray:
        return np.tile([0.01, 0.99], (x.shape[0], 1))


class _Never:
    """A window model that never sees a sitting."""

    classes_ = np.array(["pass_by", "sit"])

    def predict_proba(self, x: FloatArray) -> FloatArray:
        return np.tile([1.0, 0.0], (x.shape[0], 1))


def _frames(speeds: list[float], edges: list[float], distance_m: float = 0.7) -> list[StateFeatures]:
    return [
        StateFeatures(i * DT_S, s, distance_m, 0.5, "chair1", seat_edge_m=e)
        for i, (s, e) in enumerate(zip(speeds, edges, strict=True))
    ]


def _run(machine: StateMachine, frames: list[StateFeatures]) -> list[str]:
    for f in frames:
        machine.update_features(f)
    return [t.reason for t in machine.transitions]


def test_a_person_standing_beside_a_seat_is_not_taken_for_seated() -> None:
    # 6 s stopped 0.7 m from the sitting edge: every window says "sit", the guard holds it back
    frames = _frames([0.5] * 5 + [0.0] * 55, [0.7] * 60)
    guarded = StateMachine(_Sure(), StateMachineConfig(max_sit_edge_m=0.6, dwell_sit_s=math.inf))
    assert "hcrf_sit" not in _run(guarded, frames)
    assert guarded.state is HumanState.STANDING
    unguarded = StateMachine(_Sure(), StateMachineConfig(dwell_sit_s=math.inf))
    assert "hcrf_sit" in _run(unguarded, frames)


def test_the_guard_lets_the_sitting_in_once_the_person_reaches_the_sitting_edge() -> None:
    edges = [0.7] * 30 + [0.4] * 30
    machine = StateMachine(_Sure(), StateMachineConfig(max_sit_edge_m=0.6, dwell_sit_s=math.inf))
    _run(machine, _frames([0.5] * 5 + [0.0] * 55, edges))
    sit = [t for t in machine.transitions if t.reason == "hcrf_sit"]
    assert len(sit) == 1
    assert sit[0].stamp_s >= 30 * DT_S  # not before the person came that close
    assert sit[0].stamp_s <= 30 * DT_S + 0.2 + 1e-9  # at the first window sampled there (the streak carried on)
    assert sit[0].evidence["seat_edge_m"] == pytest.approx(0.4)


def test_with_the_guard_on_a_frame_without_a_sitting_edge_never_sits() -> None:
    frames = _frames([0.5] * 5 + [0.0] * 55, [math.nan] * 60)
    machine = StateMachine(_Sure(), StateMachineConfig(max_sit_edge_m=0.6, dwell_sit_s=math.inf))
    assert "hcrf_sit" not in _run(machine, frames)


def test_a_stop_with_jittering_legs_is_standing_with_the_mean_rule() -> None:
    jitter = [0.05, 0.18, 0.1, 0.16, 0.06, 0.12, 0.17, 0.04, 0.1, 0.16] * 3
    frames = _frames([0.8] * 10 + jitter, [3.0] * 40, distance_m=3.0)
    strict = StateMachine(_Never(), StateMachineConfig(walk_speed_mps=0.2))
    assert "stopped" not in _run(strict, frames)  # some frame is always at 0.15 m/s or faster
    mean = StateMachine(_Never(), StateMachineConfig(walk_speed_mps=0.2, stop_mean_speed_mps=0.12))
    assert "stopped" in _run(mean, frames)
    assert mean.state is HumanState.STANDING


def test_the_mean_rule_does_not_stop_a_window_with_a_step_in_it() -> None:
    # every sampled window (one frame in two) holds one frame at 0.25 m/s: mean 0.07 m/s, but a step
    slow = [0.02, 0.02, 0.02, 0.02, 0.25, 0.25, 0.02, 0.02, 0.02, 0.02] * 3
    machine = StateMachine(_Never(), StateMachineConfig(walk_speed_mps=0.2, stop_mean_speed_mps=0.12))
    assert "stopped" not in _run(machine, _frames([0.8] * 10 + slow, [3.0] * 40, distance_m=3.0))


def test_the_new_thresholds_are_checked() -> None:
    with pytest.raises(ValueError, match="stop_mean_speed_mps"):
        StateMachineConfig(walk_speed_mps=0.2, stop_mean_speed_mps=0.2)
    with pytest.raises(ValueError, match="max_sit_edge_m"):
        StateMachineConfig(max_sit_edge_m=0.0)
