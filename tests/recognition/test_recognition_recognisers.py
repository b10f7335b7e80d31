"""The recognisers the attendant runs by name: their models, their thresholds, and features the closed loop computes.

The hard benchmark's models were fitted on frames that its replay computed from the lock's
target track (``evaluation.recognition.replay.episode_features``); in the closed loop the state
machine computes them from the track itself (``StateMachine.update``). Here the same track goes
both ways, with scan features that only the benchmark has, and every window the models score,
every probability and every transition must be the same.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import attendant.recognition as rec
from attendant.commands.attending import RECOGNISER_NAMES
from attendant.evaluation.recognition.hard_episodes import SCAN_COLUMNS, HardEpisode
from attendant.evaluation.recognition.records import TRACK_COASTING, TRACK_MEASURED, TRACK_NONE
from attendant.evaluation.recognition.replay import episode_features
from attendant.recognition.features import FEATURE_NAMES, TRACK_EXTRAS
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import OnlineRecognizer, RecognizerConfig, WindowConfig, model_features
from attendant.recognition.recognisers import DEFAULT_RECOGNISER, RECOGNISERS, recogniser_choice
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.recognition.trees import TreeWindowModel
from attendant.types import HumanState, Pose2D, Track
from attendant.world.furniture import Seat, SeatKind

HCRF_SIT, TREES_SIT, TREES_DISTANCE = 0.9, 0.95, 1.0
"""The sit thresholds of docs/recognition.md's table of the shipped models."""

BENCH = Seat("bench1", SeatKind.BENCH, Pose2D(5.0, 3.0, -math.pi / 2), width_m=1.5, depth_m=0.45)
CHAIR = Seat("chair1", SeatKind.CHAIR, Pose2D(1.0, 3.0, -math.pi / 2))


def test_the_names_are_the_command_lines_and_the_default_is_the_hard_benchmarks_hcrf() -> None:
    assert tuple(RECOGNISERS) == RECOGNISER_NAMES
    default = recogniser_choice(DEFAULT_RECOGNISER)
    assert default.name == "hcrf-hard" and default.file == "hcrf_sit_hard.json"
    base = StateMachineConfig()
    machine = default.state_machine(base)
    assert machine.max_sit_edge_m < 1.0 and math.isinf(machine.dwell_sit_s)  # the pass-by guard on, the dwell off
    table1 = RECOGNISERS["hcrf"]
    assert table1.path == rec.default_model_path() and table1.state_machine(base) == base  # the defaults, its own
    model = table1.load()
    assert isinstance(model, HCRF) and np.array_equal(model.node_weights_, rec.load_default_model().node_weights_)
    with pytest.raises(ValueError, match="unknown recogniser 'svm': choose one of hcrf, hcrf-hard, trees"):
        recogniser_choice("svm")


def test_each_model_loads_as_its_kind_and_uses_track_features_only() -> None:
    kinds = {"hcrf": HCRF, "hcrf-hard": HCRF, "trees": TreeWindowModel}
    for name, choice in RECOGNISERS.items():
        model = choice.load()
        assert isinstance(model, kinds[name]) and choice.path.is_file()
        names = model_features(model)
        assert names[:3] == FEATURE_NAMES and set(names) <= set(FEATURE_NAMES + TRACK_EXTRAS)
    assert model_features(RECOGNISERS["trees"].load()) == model_features(RECOGNISERS["hcrf-hard"].load())


def test_the_hard_models_thresholds_replace_the_configured_ones() -> None:
    base = StateMachineConfig(recognizer=RecognizerConfig(max_gap_s=0.4), start_frames=2)
    trees = RECOGNISERS["trees"].state_machine(base)
    assert trees.recognizer.sit_threshold == TREES_SIT and trees.recognizer.max_sit_distance_m == TREES_DISTANCE
    assert trees.sit_windows == 2 and isinstance(trees.sit_windows, int) and math.isinf(trees.dwell_sit_s)
    assert (trees.walk_speed_mps, trees.stop_speed_mps, trees.leave_distance_m) == (0.2, 0.15, 0.3)
    assert trees.stop_mean_speed_mps == 0.08 and trees.max_sit_edge_m == 0.55
    assert trees.recognizer.max_gap_s == 0.4 and trees.start_frames == 2  # the rest is the configuration's
    hard = RECOGNISERS["hcrf-hard"].state_machine(base)
    assert hard.recognizer.sit_threshold == HCRF_SIT and hard.recognizer.max_sit_distance_m == 1.0
    described = RECOGNISERS["trees"].describe(trees)
    assert described["model"] == "trees_sit_hard.npz" and described["features"][-1] == "stopped_s"
    assert described["state_machine"]["dwell_sit_s"] == "inf" and described["state_machine"]["sit_windows"] == 2
    assert described["state_machine"]["max_sit_edge_m"] == 0.55


def test_a_model_of_another_window_length_is_refused() -> None:
    trees = RECOGNISERS["trees"].load()
    assert trees.n_frames_ == 5
    OnlineRecognizer(trees, RecognizerConfig())
    with pytest.raises(ValueError, match="windows of 5 frames, the recogniser's hold 4"):
        OnlineRecognizer(trees, RecognizerConfig(window=WindowConfig(n_frames=4)))


def _episode() -> HardEpisode:
    """12 s at 10 Hz: a walk to the bench's right end, slowing, a half-turn and a stop; coasting and a lost stretch."""
    n = 120
    t = np.arange(n) * 0.1
    x = np.clip(1.0 + 0.9 * t, None, 5.55)
    x[60:] = 5.55
    y = np.full(n, 1.8) + np.clip(t - 5.0, 0.0, 1.0) * 0.6
    vel = np.stack([np.gradient(x, t), np.gradient(y, t)], axis=1)
    yaw = np.where(t < 6.0, 0.0, np.minimum((t - 6.0) * 1.5, math.pi / 2))
    status = np.full(n, TRACK_MEASURED, dtype=np.int64)
    status[[20, 21, 22, 45]] = TRACK_COASTING
    status[30:34] = TRACK_NONE
    xy = np.stack([x, y], axis=1)
    xy[status == TRACK_NONE] = np.nan
    vel[status == TRACK_NONE] = np.nan
    yaw = np.where(status == TRACK_NONE, np.nan, yaw)
    scan = np.zeros((n, len(SCAN_COLUMNS)))
    scan[:, SCAN_COLUMNS.index("waist_count")] = 8  # scan features the closed loop does not have
    scan[:, SCAN_COLUMNS.index("waist_dx_m")] = 0.1
    scan[:, SCAN_COLUMNS.index("waist_width_m")] = 0.4
    scan[:, SCAN_COLUMNS.index("shin_count")] = 4
    scan[:, SCAN_COLUMNS.index("shin_spread_m")] = 0.3
    return HardEpisode(
        family="bench",
        split="validation",
        seed=0,
        seats=(BENCH, CHAIR),
        stamps_s=t,
        truth_xy_m=xy,
        truth_vel_mps=vel,
        truth_yaw_rad=yaw,
        truth_state=np.zeros(n, dtype=np.int64),
        track_xy_m=xy,
        track_vel_mps=vel,
        track_yaw_rad=yaw,
        track_status=status,
        on_target=np.ones(n, dtype=bool),
        robot_xy_m=np.zeros((n, 2)),
        scan=scan,
        rise_seat=np.full(n, -1, dtype=np.int64),
    )


@pytest.mark.parametrize("name", ["hcrf-hard", "trees"])
def test_the_closed_loop_feeds_a_hard_model_the_windows_the_benchmark_fed_it(name: str) -> None:
    choice = RECOGNISERS[name]
    model = choice.load()
    machine = choice.state_machine(StateMachineConfig())
    episode = _episode()
    bench_frames = episode_features(episode, machine.features)
    assert np.isfinite(bench_frames[50].torso_offset_m)  # the benchmark's frames hold the scan features
    offline, online = StateMachine(model, machine), StateMachine(model, machine)
    windows: list[tuple[np.ndarray, np.ndarray, float, float]] = []
    for i, frame in enumerate(bench_frames):
        offline.update_features(frame)
        status = int(episode.track_status[i])
        track = None
        if status != TRACK_NONE:
            x, y = episode.track_xy_m[i]
            vx, vy = episode.track_vel_mps[i]
            yaw = float(episode.track_yaw_rad[i])
            track = Track(1, frame.stamp_s, "map", x, y, vx, vy, yaw, np.eye(5), coasting=status == TRACK_COASTING)
        online.update(frame.stamp_s, track, episode.seats)
        a, b = offline.last_score, online.last_score
        assert (a is None) == (b is None)
        if a is not None and b is not None and a.stamp_s == frame.stamp_s:
            columns = offline.recognizer.columns
            windows.append((a.frames[:, columns], b.frames[:, columns], a.p_sit, b.p_sit))
    assert len(windows) >= 55
    scored = 0
    for bench_window, loop_window, p_bench, p_loop in windows:
        np.testing.assert_array_equal(bench_window, loop_window)
        assert p_bench == p_loop or (math.isnan(p_bench) and math.isnan(p_loop))
        scored += math.isfinite(p_loop)
    assert scored >= 40  # most windows complete: the coasting and lost frames leave out a few
    assert [(t.stamp_s, t.to_state, t.reason) for t in offline.transitions] == [
        (t.stamp_s, t.to_state, t.reason) for t in online.transitions
    ]
    assert online.transitions[0].to_state is HumanState.WALKING


def test_the_loop_has_no_scan_features_so_a_model_needing_them_would_never_score() -> None:
    # the closed loop's frames carry NaN scan features: a window of them is never complete
    episode = _episode()
    sm = StateMachine(rec.load_default_model(), StateMachineConfig())
    track = Track(1, 0.0, "map", 1.0, 1.8, 0.9, 0.0, 0.0, np.eye(5))
    sm.update(0.0, track, episode.seats)
    assert sm.last_score is not None
    assert np.all(np.isnan(sm.last_score.frames[-1, len(FEATURE_NAMES) + len(TRACK_EXTRAS) :]))
