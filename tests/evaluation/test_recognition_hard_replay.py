"""The hard benchmark's replay on hand-made episodes: sitting, the rise watch, bad input, scoring, windows, the cache."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.evaluation.recognition import hard_cache
from attendant.evaluation.recognition.encounters import subject_encounters
from attendant.evaluation.recognition.events import EventConfig, recognised_events, truth_events
from attendant.evaluation.recognition.hard_episodes import SCAN_COLUMNS, HardEpisode
from attendant.evaluation.recognition.records import STATE_CODES, TRACK_MEASURED, TRACK_NONE
from attendant.evaluation.recognition.replay import MemoModel, episode_features, replay, tracked_share
from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
from attendant.experiments.recognition_hard_data import Split, sample_windows, training_subset
from attendant.experiments.recognition_hard_events import evaluate
from attendant.recognition.baselines import ThresholdBaseline
from attendant.recognition.features import FeatureConfig
from attendant.recognition.online import RecognizerConfig
from attendant.recognition.state_machine import StateMachineConfig
from attendant.recognition.torso_rise import TorsoRiseConfig
from attendant.system.config import AttendantConfig
from attendant.types import HumanState, Pose2D
from attendant.world.furniture import Seat, SeatKind

DT = 0.1
W, S, T = (STATE_CODES.index(s) for s in (HumanState.WALKING, HumanState.STANDING, HumanState.SITTING))
CHAIR = Seat("chair1", SeatKind.CHAIR, Pose2D(0.0, 0.0, math.pi / 2))  # faces +y; front-centre (0, 0.225)


def _episode(seats: tuple[Seat, ...] = (CHAIR,), lost: slice | None = None) -> HardEpisode:
    """Walk down to the chair (4.4 s), turn and sit (3 s), seated 7.6 s, rise 1.6 s, walk off 3 s.

    The tracked legs stop 0.2 m in front of the chair; at waist height the rise watch sees the
    torso 0.3 m behind them, moving 0.45 m forward over the rise.
    """
    t = DT * np.arange(int(19.6 / DT))
    n = t.size
    state = np.full(n, W, dtype=np.int64)
    state[(t >= 4.4) & (t < 7.4)] = S
    state[(t >= 7.4) & (t < 15.0)] = T
    state[(t >= 15.0) & (t < 16.6)] = S
    y = np.where(t < 4.4, 5.0 - 1.0 * t, 0.6)
    y = np.where(t >= 16.6, 0.6 + 1.0 * (t - 16.6), y)
    legs = np.stack([np.zeros(n), np.where(t >= 7.4, 0.425, y)], axis=1)
    legs[(t >= 4.4) & (t < 7.4), 1] = np.linspace(0.6, 0.425, round(3.0 / DT))
    legs[t >= 16.6, 1] = 0.425 + 1.0 * (t[t >= 16.6] - 16.6)
    vel = np.gradient(legs, DT, axis=0)
    truth = legs - np.array([0.0, 0.45]) * (state[:, None] == T)
    scan = np.full((n, len(SCAN_COLUMNS)), np.nan)
    col = {c: i for i, c in enumerate(SCAN_COLUMNS)}
    forward = np.clip((t - 15.0) / 1.6, 0.0, 1.0) * 0.45
    scan[:, col["rise_count"]] = 40
    scan[:, col["rise_x_m"]] = 0.0
    scan[:, col["rise_y_m"]] = legs[:, 1] - 0.3 + forward * (t < 16.6)
    scan[:, col["waist_count"]] = 40
    scan[:, col["waist_dx_m"]] = 0.0
    scan[:, col["waist_dy_m"]] = np.where(state == T, -0.45, 0.0)
    scan[:, col["waist_width_m"]] = 0.4
    scan[:, col["shin_count"]] = 10
    scan[:, col["shin_spread_m"]] = 0.3
    status = np.full(n, TRACK_MEASURED, dtype=np.int64)
    if lost is not None:
        status[lost] = TRACK_NONE
        legs[lost] = np.nan
        vel[lost] = np.nan
    yaw = np.where(t < 5.4, -math.pi / 2, math.pi / 2)
    return HardEpisode(
        "hand",
        "train",
        0,
        seats,
        t,
        truth,
        np.gradient(truth, DT, axis=0),
        yaw.copy(),
        state,
        legs,
        vel,
        yaw,
        status,
        status == TRACK_MEASURED,
        np.tile([2.0, 2.0], (n, 1)),
        scan,
        np.zeros(n, dtype=np.int64) if seats else np.full(n, -1, dtype=np.int64),
    )


def _model() -> ThresholdBaseline:
    """Sit when the last frame is within 0.3 m of a seat's front-centre."""
    x = np.array([[[0.1]], [[0.2]], [[0.4]], [[2.0]]]).repeat(5, axis=1)
    return ThresholdBaseline(0, feature_names=("seat_distance_m",)).fit(
        x, np.array(["sit", "sit", "pass_by", "pass_by"])
    )


def _replay(episode: HardEpisode, machine: StateMachineConfig | None = None) -> list[tuple[str, float]]:
    att = AttendantConfig()
    frames = episode_features(episode, FeatureConfig())
    return recognised_events(
        replay(episode, frames, _model(), machine or StateMachineConfig(), TorsoRiseConfig(), att.separation)
    )


def test_a_sitting_and_the_rise_watch_seen_in_a_replay() -> None:
    events = _replay(_episode())
    kinds = [k for k, _ in events]
    assert "sit_down" in kinds and "stand_up" in kinds
    sit = next(s for k, s in events if k == "sit_down")
    up = next(s for k, s in events if k == "stand_up")
    assert 4.4 < sit < 9.0
    assert 15.0 < up <= 15.6  # the torso is 0.08 m forward of where it sat within 0.6 s of the hips leaving


def test_frames_carry_the_scan_features() -> None:
    frames = episode_features(_episode(), FeatureConfig())
    seated = frames[100]  # t = 10 s
    assert seated.torso_offset_m == pytest.approx(-0.45) and seated.leg_spread_m == pytest.approx(0.3)
    assert seated.seat_edge_m == pytest.approx(0.2) and seated.seat_id == "chair1"


def test_a_lost_target_no_seats_and_nan_make_no_sitting_and_never_raise() -> None:
    # lost through the whole sitting-down: no sit is recognised (it is missed), and no rise either
    events = _replay(_episode(lost=slice(40, 160)))
    assert all(k != "sit_down" for k, _ in events)
    # no seats: walking and stopping, never sitting
    assert all(k not in ("sit_down", "stand_up") for k, _ in _replay(_episode(seats=())))
    # a track that jumps 3 m back and forth every frame
    jumping = _episode()
    jumping.track_xy_m[::2, 0] += 3.0
    assert all(k != "stand_up" for k, _ in _replay(jumping))


def test_tracked_share_and_memo_model() -> None:
    episode = _episode(lost=slice(0, 20))
    assert tracked_share(episode, 0.0, 1.9) == 0.0
    assert tracked_share(episode, 3.0, 5.0) == 1.0
    assert tracked_share(episode, 100.0, 101.0) == 0.0
    calls = []

    class Counting(ThresholdBaseline):
        def predict_proba(self, x):  # type: ignore[no-untyped-def]
            calls.append(1)
            return super().predict_proba(x)

    inner = Counting(0, feature_names=("seat_distance_m",))
    inner.cut_, inner.classes_ = 0.3, np.array(["pass_by", "sit"])
    memo = MemoModel(inner)
    x = np.full((1, 5, 1), 0.2)
    assert memo.predict_proba(x)[0, 1] == 1.0 and memo.predict_proba(x.copy())[0, 1] == 1.0
    assert len(calls) == 1 and memo.feature_names_ == ("seat_distance_m",)


def _split(episodes: list[HardEpisode]) -> Split:
    cfg = EventConfig()
    return Split(
        "hand",
        episodes,
        [episode_features(e, FeatureConfig()) for e in episodes],
        [truth_events(e.stamps_s, e.truth_state, np.hypot(*e.truth_vel_mps.T), cfg) for e in episodes],
        [subject_encounters(e.stamps_s, e.truth_state, e.truth_xy_m, e.seats, 0, 2.0, 1.0) for e in episodes],
    )


def test_evaluate_counts_a_lost_sitting_as_missed_in_the_headline_only() -> None:
    cfg = HardBenchmarkConfig(families=("hand",), heldout=())
    split = _split([_episode(), _episode(lost=slice(40, 160))])
    out = evaluate(split, _model(), StateMachineConfig(), cfg)
    assert out.headline["sit_down"].tp == 1 and out.headline["sit_down"].fn == 1
    assert out.tracked["sit_down"].tp == 1 and out.tracked["sit_down"].fn == 0  # the lost one is left out
    summary = out.as_dict()
    assert summary["recogniser_only_total_f1"] >= summary["total_f1"]
    assert set(summary["per_family_total_f1"]) == {"hand"}


def test_windows_are_labelled_from_the_truth_and_subsampled() -> None:
    cfg = HardBenchmarkConfig(families=("hand",), heldout=())
    windows = sample_windows(_split([_episode()]), cfg, RecognizerConfig())
    sits = windows.end_s[windows.y == "sit"]
    assert sits.size and sits.min() >= 4.4 + cfg.sit_from_arrival_s and sits.max() <= 7.4 + cfg.sit_after_s
    seated = (windows.end_s > 7.4 + cfg.sit_after_s) & (windows.end_s < 15.0)
    assert not seated.any()  # windows of someone seated are not used
    assert windows.x.shape[1:] == (5, 9)
    small = training_subset(windows, 10, np.random.default_rng(0))
    assert small.y.size == 10 and np.sum(small.y == "sit") == 5


def test_the_cache_keeps_episodes_and_resimulates_a_changed_scenario(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("ATTENDANT_CACHE", str(tmp_path))
    made: list[int] = []

    def fake(args):  # type: ignore[no-untyped-def]
        made.append(args[2])
        e = _episode()
        return HardEpisode(*(getattr(e, f) if f != "seed" else args[2] for f in HardEpisode.__dataclass_fields__))

    monkeypatch.setattr(hard_cache, "_simulate", fake)
    monkeypatch.setattr(hard_cache, "scenario_digest", lambda family, split, seed: f"d{seed}")
    first = hard_cache.hard_episodes("bench", "train", [0, 1], jobs=1)
    assert made == [0, 1] and [e.seed for e in first] == [0, 1]
    again = hard_cache.hard_episodes("bench", "train", [1, 0, 2], jobs=1)
    assert made == [0, 1, 2] and [e.seed for e in again] == [1, 0, 2]
    np.testing.assert_array_equal(again[1].scan, first[0].scan)
    assert again[1].seats[0].seat_id == "chair1"
    monkeypatch.setattr(
        hard_cache, "scenario_digest", lambda family, split, seed: "changed" if seed == 0 else f"d{seed}"
    )
    hard_cache.hard_episodes("bench", "train", [0, 1], jobs=1)
    assert made == [0, 1, 2, 0]  # only the scenario that draws differently now


def test_a_rise_whose_torso_points_grow_is_seen_by_the_benchmarks_rule_not_the_symmetric_one() -> None:
    # as the torso comes up into the waist scanners' view its points grow (here by half from the first frame)
    episode = _episode()
    col = SCAN_COLUMNS.index("rise_count")
    episode.scan[:, col] = np.where(episode.stamps_s > 15.05, 60, 40)
    att = AttendantConfig()
    frames = episode_features(episode, FeatureConfig())

    def stand_up(rule: TorsoRiseConfig) -> float:
        found = recognised_events(replay(episode, frames, _model(), StateMachineConfig(), rule, att.separation))
        return next(s for k, s in found if k == "stand_up")

    assert 15.0 < stand_up(TorsoRiseConfig()) <= 15.6
    assert stand_up(TorsoRiseConfig(count_growth=0.2)) > 15.6  # the closed loop's 20 % both ways waits for the legs
