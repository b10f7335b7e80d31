"""The state machine and the online recogniser on synthetic feature streams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.recognition.features import FeatureConfig, OrientationKind, StateFeatures, state_features
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import OnlineRecognizer, RecognizerConfig
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.types import HumanState, Pose2D, Track
from attendant.world.furniture import Seat, SeatKind

DT_S = 0.025


def _synthetic_model() -> HCRF:
    """An HCRF trained on windows (speed, distance, angle) at 5 Hz: slowing to a stop at a seat vs walking."""
    rng = np.random.default_rng(0)
    n = 200
    ramp = np.linspace(1.0, 0.0, 5)
    sit = np.stack([1.0 * ramp, 0.3 + 1.0 * ramp, np.pi * ramp**2], axis=1)[None].repeat(n, axis=0)
    sit += 0.05 * rng.normal(size=(n, 5, 3))
    start = rng.uniform(0.5, 4.0, n)
    walk_dist = np.abs(start[:, None] - 0.24 * np.arange(5)[None, :])
    passing = np.stack([np.full((n, 5), 1.2), walk_dist, np.full((n, 5), 1.5)], axis=2)
    passing += 0.05 * rng.normal(size=(n, 5, 3))
    x = np.concatenate([sit, passing])
    y = np.array(["sit"] * n + ["pass_by"] * n)
    return HCRF(num_hidden=3, n_restarts=1).fit(x, y)


MODEL = _synthetic_model()


def _stream(speeds: np.ndarray, dists: np.ndarray, angles: np.ndarray) -> list[StateFeatures]:
    return [
        StateFeatures(i * DT_S, float(s), float(d), float(a), "chair1")
        for i, (s, d, a) in enumerate(zip(speeds, dists, angles, strict=True))
    ]


def _walk_sit_leave() -> list[StateFeatures]:
    """4 s walking in at 1.2 m/s, 1 s slowing down to sit, 3 s seated, 2 s walking away."""
    walk = 160
    slow = 40
    seated = 120
    leave = 80
    speeds = np.concatenate([np.full(walk, 1.2), np.linspace(1.2, 0.0, slow), np.zeros(seated), np.full(leave, 1.0)])
    dists = np.concatenate(
        [
            np.linspace(5.5, 1.3, walk),
            np.linspace(1.3, 0.3, slow),
            np.full(seated, 0.3),
            0.3 + np.arange(leave) * DT_S * 1.0,
        ]
    )
    angles = np.concatenate(
        [np.full(walk, np.pi), np.linspace(np.pi, 0.0, slow), np.zeros(seated), np.full(leave, 2.0)]
    )
    return _stream(speeds, dists, angles)


def test_walk_sit_and_stand_up_are_logged_with_evidence() -> None:
    machine = StateMachine(MODEL, StateMachineConfig())
    states = [machine.update_features(f) for f in _walk_sit_leave()]
    log = machine.transitions
    assert [(t.from_state, t.to_state) for t in log] == [
        (HumanState.INITIAL, HumanState.WALKING),
        (HumanState.WALKING, HumanState.SITTING),
        (HumanState.SITTING, HumanState.WALKING),
    ]
    assert [t.reason for t in log] == ["started", "hcrf_sit", "stood_up"]
    assert log[0].stamp_s == pytest.approx(0.0)  # the first measured frame at walking speed
    sit = log[1]
    assert sit.seat_id == "chair1"
    assert sit.evidence["p_sit"] >= 0.5 and sit.evidence["seat_distance_m"] <= 1.0
    # Sitting is recognised within 0.5 s of the end of the slow-down (t = 5.0 s).
    assert 4.4 <= sit.stamp_s <= 5.5
    stood = log[2]
    assert stood.stamp_s > 8.0 and stood.evidence["distance_growth_m"] >= 0.3
    assert states[-1] is HumanState.WALKING


def test_setting_off_needs_consecutive_fast_frames() -> None:
    machine = StateMachine(MODEL, StateMachineConfig(start_frames=3))
    spike = _stream(np.array([0.0, 0.5, 0.0, 0.5, 0.5, 0.0]), np.full(6, 3.0), np.full(6, 1.5))
    assert [machine.update_features(f) for f in spike] == [HumanState.INITIAL] * 6  # never 3 in a row
    machine = StateMachine(MODEL, StateMachineConfig(start_frames=3))
    off = _stream(np.array([0.0, 0.1, 0.35, 0.4, 0.45, 0.5]), np.full(6, 3.0), np.full(6, 1.5))
    states = [machine.update_features(f) for f in off]
    assert states == [HumanState.INITIAL] * 4 + [HumanState.WALKING] * 2
    assert machine.transitions[0].reason == "started" and machine.transitions[0].evidence["speed_mps"] == 0.45
    with pytest.raises(ValueError, match="start_frames"):
        StateMachineConfig(start_frames=0)


def test_nan_and_coasting_windows_cause_no_transition() -> None:
    frames = _walk_sit_leave()
    # Knock out every fifth frame of the sampled stream (a NaN distance) ...
    broken = [
        StateFeatures(f.stamp_s, f.speed_mps, math.nan, f.seat_angle_rad, f.seat_id) if i % 8 == 0 else f
        for i, f in enumerate(frames)
    ]
    # (the "started" rule needs start_frames good frames in a row: never 8 here)
    machine = StateMachine(MODEL, StateMachineConfig(start_frames=8))
    assert all(machine.update_features(f) is HumanState.INITIAL for f in broken)
    assert machine.transitions == ()
    # ... or mark the target coasting: nothing happens either.
    coasting = [
        StateFeatures(f.stamp_s, f.speed_mps, f.seat_distance_m, f.seat_angle_rad, f.seat_id, True) for f in frames
    ]
    machine = StateMachine(MODEL, StateMachineConfig())
    assert all(machine.update_features(f) is HumanState.INITIAL for f in coasting)
    # A missing target (no track) and seatless worlds are frames, not errors.
    assert machine.update(100.0, None, []) is HumanState.INITIAL


def test_pass_by_never_sits_and_a_stop_is_standing() -> None:
    n = 240
    speeds = np.concatenate([np.full(n, 1.2), np.zeros(80)])
    dists = np.concatenate([np.abs(np.linspace(3.0, -3.0, n)) + 0.6, np.full(80, 3.6)])
    angles = np.full(n + 80, 1.5)
    machine = StateMachine(MODEL, StateMachineConfig())
    for f in _stream(speeds, dists, angles):
        machine.update_features(f)
    assert [t.to_state for t in machine.transitions] == [HumanState.WALKING, HumanState.STANDING]
    three_states = StateMachine(MODEL, StateMachineConfig(use_standing=False))
    for f in _stream(speeds, dists, angles):
        three_states.update_features(f)
    assert [t.to_state for t in three_states.transitions] == [HumanState.WALKING]


def test_recogniser_samples_at_the_window_rate() -> None:
    recogniser = OnlineRecognizer(MODEL, RecognizerConfig())
    jitter = np.random.default_rng(1).uniform(-0.004, 0.004, 400)
    scores = [recogniser.update(StateFeatures(i * DT_S + jitter[i], 1.2, 3.0, 1.5, "chair1")) for i in range(400)]
    sampled = [s for s in scores if s is not None]
    # 10 s at 5 Hz: 50 samples; the first 4 windows are incomplete and not scored.
    assert len(sampled) == 50
    assert [s.valid for s in sampled[:5]] == [False] * 4 + [True]
    gaps = np.diff([s.stamp_s for s in sampled])
    assert np.all(np.abs(gaps - 0.2) < 0.02)


def test_features_from_a_track() -> None:
    seat = Seat("chair1", SeatKind.CHAIR, Pose2D(2.0, 0.0, math.pi))
    # The seat faces -x: its front-centre is at x = 2 - 0.225; the person walks towards it along +x.
    track = Track(1, 0.0, "map", 0.0, 0.0, 1.0, 0.0, 0.0, np.eye(5))
    facing = state_features(0.0, track, [seat], FeatureConfig(OrientationKind.FACING))
    assert facing.speed_mps == pytest.approx(1.0)
    assert facing.seat_distance_m == pytest.approx(2.0 - 0.225)
    assert facing.seat_angle_rad == pytest.approx(math.pi)
    bearing = state_features(0.0, track, [seat], FeatureConfig(OrientationKind.BEARING))
    assert bearing.seat_angle_rad == pytest.approx(0.0)
    assert facing.seat_id == "chair1" and facing.valid
    no_seat = state_features(0.0, track, [], FeatureConfig())
    assert no_seat.valid and no_seat.seat_id is None
    assert no_seat.seat_distance_m == FeatureConfig().max_distance_m and no_seat.seat_angle_rad == pytest.approx(
        math.pi / 2
    )


def test_without_seats_a_walker_is_followed_and_a_stop_is_standing_never_sitting() -> None:
    machine = StateMachine(MODEL, StateMachineConfig())
    config = FeatureConfig()
    for i in range(400):  # 4 s walking at 1.2 m/s, then 6 s standing still
        t = i * DT_S
        v = 1.2 if t < 4.0 else 0.0
        track = Track(1, t, "map", min(t, 4.0) * 1.2, 0.0, v, 0.0, 0.0, np.eye(5))
        machine.update(t, track, [])
    assert [tr.to_state for tr in machine.transitions] == [HumanState.WALKING, HumanState.STANDING]
    assert machine.transitions[0].stamp_s < 0.1 and config.max_distance_m > 0


def test_shipped_model_drives_the_state_machine() -> None:
    from attendant.recognition import load_default_model

    model = load_default_model()
    assert sorted(str(c) for c in model.classes_) == ["pass_by", "sit"]
    machine = StateMachine(model, StateMachineConfig())
    for f in _walk_sit_leave():
        machine.update_features(f)
    assert machine.transitions[0].to_state is HumanState.WALKING


def test_a_person_who_stays_at_a_seat_is_seated_after_the_dwell_time() -> None:
    # walks in, stops 0.3 m from the seat and stays 6 s; the HCRF is made unable to fire
    # (it counts only windows ending within 0.1 m of the seat), so only the dwell rule can seat them
    walk, stay = 160, 240
    deaf = RecognizerConfig(max_sit_distance_m=0.1)
    speeds = np.concatenate([np.full(walk, 1.0), np.zeros(stay)])
    dists = np.concatenate([np.linspace(4.3, 0.3, walk), np.full(stay, 0.3)])
    angles = np.full(walk + stay, 1.5)
    machine = StateMachine(MODEL, StateMachineConfig(recognizer=deaf, dwell_sit_s=3.0))
    for f in _stream(speeds, dists, angles):
        machine.update_features(f)
    states = [t.to_state for t in machine.transitions]
    assert states == [HumanState.WALKING, HumanState.STANDING, HumanState.SITTING]
    last = machine.transitions[-1]
    assert last.reason == "dwell_at_seat" and last.evidence["dwell_s"] >= 3.0
    stopped_at = machine.transitions[1].stamp_s
    assert 3.0 <= last.stamp_s - stopped_at <= 3.5
    # the same stop 1.5 m from the seat is standing, not sitting
    far = StateMachine(MODEL, StateMachineConfig(recognizer=deaf, dwell_sit_s=3.0))
    for f in _stream(speeds, dists + 1.2, angles):
        far.update_features(f)
    assert [t.to_state for t in far.transitions] == [HumanState.WALKING, HumanState.STANDING]
