"""Features beyond the paper's: the sitting edge, yaw change and time stopped, models that use them, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.errors import InputFileError
from attendant.recognition.baselines import LogisticWindowBaseline, ThresholdBaseline
from attendant.recognition.features import (
    ALL_FEATURES,
    FEATURE_NAMES,
    FeatureConfig,
    StateFeatures,
    seat_edge_distances,
    state_features,
)
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import OnlineRecognizer, RecognizerConfig, WindowSampler, model_features
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.recognition.trees import TreeWindowModel
from attendant.types import HumanState, Pose2D, Track
from attendant.world.furniture import Seat, SeatKind

BENCH = Seat("bench1", SeatKind.BENCH, Pose2D(0.0, 0.0, math.pi / 2), width_m=1.8, depth_m=0.45)
CHAIR = Seat("chair1", SeatKind.CHAIR, Pose2D(5.0, 0.0, math.pi / 2))


def test_sitting_edge_is_as_near_at_a_bench_end_as_in_its_middle() -> None:
    # the bench faces +y: its front edge runs along y = 0.225; a person 0.4 m in front of it
    middle, end, beyond = (0.0, 0.625), (0.6, 0.625), (1.5, 0.625)
    d = seat_edge_distances(np.array([middle, end, beyond]), [BENCH], 10.0)
    assert d[0] == pytest.approx(0.4) and d[1] == pytest.approx(0.4)  # hips sit up to 0.7 m off the centre
    assert d[2] == pytest.approx(math.hypot(1.5 - 0.7, 0.4))
    # a chair's sitting edge is its front-centre (less 2.5 cm each side)
    chair = seat_edge_distances(np.array([[5.0, 1.225]]), [CHAIR], 10.0)
    assert chair[0] == pytest.approx(1.0)
    # no seat: as far as the features go; a missing position stays missing
    assert seat_edge_distances(np.array([[0.0, 0.0]]), [], 7.0)[0] == 7.0
    assert math.isnan(seat_edge_distances(np.array([[math.nan, 0.0]]), [BENCH], 7.0)[0])


def test_track_features_carry_the_edge_distance_and_the_yaw() -> None:
    track = Track(1, 0.0, "map", 0.6, 0.625, 0.0, -0.5, -1.0, np.eye(5))
    f = state_features(0.0, track, [BENCH, CHAIR], FeatureConfig())
    assert f.seat_edge_m == pytest.approx(0.4) and f.yaw_rad == -1.0
    assert f.seat_distance_m == pytest.approx(math.hypot(0.6, 0.4))  # the paper's: to the front-centre


def _frame(t: float, speed: float, yaw: float, **extra: float) -> StateFeatures:
    return StateFeatures(t, speed, 0.5, 1.0, "chair1", False, 0.4, yaw, **extra)


def test_sampler_rows_hold_every_feature_yaw_change_and_time_stopped() -> None:
    sampler = WindowSampler(RecognizerConfig())
    out = []
    for i in range(60):  # 0.1 s apart: walk 2 s turning 0.1 rad per frame, then stand still
        t = 0.1 * i
        out.append(sampler.sample(_frame(t, 1.0 if t < 2.0 else 0.0, 0.1 * min(i, 20), torso_offset_m=-0.3)))
    sampled = [s for s in out if s is not None]
    assert len(sampled) == 30  # every other frame at 5 Hz
    rows, complete = sampled[-1]
    assert rows.shape == (5, len(ALL_FEATURES)) and complete
    col = {n: ALL_FEATURES.index(n) for n in ALL_FEATURES}
    assert rows[-1, col["speed_mps"]] == 0.0 and rows[-1, col["seat_edge_m"]] == pytest.approx(0.4)
    assert rows[-1, col["torso_offset_m"]] == pytest.approx(-0.3) and math.isnan(rows[-1, col["leg_spread_m"]])
    walking = sampled[5][0]
    assert walking[-1, col["yaw_change_rad"]] == pytest.approx(0.2)  # two frames of 0.1 rad between samples
    assert walking[-1, col["stopped_s"]] == 0.0
    assert rows[-1, col["stopped_s"]] == pytest.approx(5.8 - 1.9)  # since the last walking frame
    # the very first sample has no previous yaw: its yaw change is missing
    assert math.isnan(sampled[0][0][-1, col["yaw_change_rad"]])


def test_stopped_time_counts_from_the_last_walking_frame() -> None:
    sampler = WindowSampler(RecognizerConfig(max_stopped_s=10.0))
    for i in range(31):
        t = 0.1 * i
        got = sampler.sample(_frame(t, 1.0 if t < 1.0 else 0.05, 0.0))
    assert got is not None
    assert got[0][-1, ALL_FEATURES.index("stopped_s")] == pytest.approx(3.0 - 0.9)
    clipped = WindowSampler(RecognizerConfig(max_stopped_s=1.5))
    last = [clipped.sample(_frame(0.1 * i, 0.0, 0.0)) for i in range(31)][-1]
    assert last is not None and last[0][-1, ALL_FEATURES.index("stopped_s")] == 1.5  # standing from the first frame


def _windows(n: int = 120) -> tuple[np.ndarray, np.ndarray]:
    """Windows of all features: sitting ones turn (yaw change) and stop near a seat, passing ones walk on."""
    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 0.05, (2 * n, 5, len(ALL_FEATURES))) + 0.5
    turn = ALL_FEATURES.index("yaw_change_rad")
    x[:n, :, turn] += np.linspace(0.0, 0.8, 5)
    x[:n, :, 0] = np.linspace(0.8, 0.0, 5)
    x[n:, :, 0] = 1.1
    return x, np.array(["sit"] * n + ["pass_by"] * n)


def test_a_model_scores_the_columns_it_names_and_ignores_missing_scan_features() -> None:
    x, y = _windows()
    names = (*FEATURE_NAMES, "yaw_change_rad")
    cols = [ALL_FEATURES.index(n) for n in names]
    model = HCRF(num_hidden=3, n_restarts=1).fit(x[:, :, cols], y, feature_names=names)
    assert model_features(model) == names
    recogniser = OnlineRecognizer(model, RecognizerConfig())
    scores = []
    for i in range(40):  # the torso features (not used by the model) are NaN: the window is still scored
        scores.append(recogniser.update(_frame(0.1 * i, max(0.0, 0.8 - 0.05 * i), 0.2 * i)))
    scored = [s for s in scores if s is not None and s.valid]
    assert scored and all(0.0 <= s.p_sit <= 1.0 for s in scored)
    # a model of a scan feature gets no score while that feature is missing (no transition on it)
    width = ALL_FEATURES.index("torso_width_m")
    scan_model = LogisticWindowBaseline(feature_names=("torso_width_m",)).fit(x[:, :, [width]], y)
    recogniser = OnlineRecognizer(scan_model, RecognizerConfig())
    assert all(s is None or not s.valid for s in (recogniser.update(_frame(0.1 * i, 0.5, 0.0)) for i in range(30)))
    with pytest.raises(ValueError, match="features recognition does not have"):
        OnlineRecognizer(LogisticWindowBaseline(feature_names=("height_m",)).fit(x[:, :, :1], y), RecognizerConfig())


def test_hcrf_keeps_its_feature_names_through_a_file(tmp_path) -> None:
    x, y = _windows(40)
    names = ALL_FEATURES[:4]
    model = HCRF(num_hidden=2, n_restarts=1, max_iter=20).fit(x[:, :, :4], y, feature_names=names)
    path = tmp_path / "m.json"
    model.save(path)
    back = HCRF.load(path)
    assert back.feature_names_ == names
    np.testing.assert_allclose(back.predict_proba(x[:5, :, :4]), model.predict_proba(x[:5, :, :4]))
    with pytest.raises(ValueError, match="feature names"):
        HCRF(n_restarts=1).fit(x[:, :, :4], y, feature_names=names[:2])


def test_threshold_baseline_learns_its_cut() -> None:
    x, y = _windows()
    cut = ThresholdBaseline(0, below=True, feature_names=("speed_mps",)).fit(x[:, :, :1], y)
    assert 0.0 < cut.cut_ < 1.1  # between the stopped sitters and the walkers
    assert np.mean(cut.predict(x[:, :, :1]) == y) == 1.0
    p = cut.predict_proba(x[:3, :, :1])
    assert set(np.unique(p)) <= {0.0, 1.0} and np.all(p.sum(axis=1) == 1.0)


def test_tree_model_learns_saves_loads_and_runs_in_the_state_machine(tmp_path) -> None:
    x, y = _windows()
    names = ALL_FEATURES[:6]
    trees = TreeWindowModel(trees=30, depth=2, feature_names=names).fit(x[:, :, :6], y)
    assert np.mean(trees.predict(x[:, :, :6]) == y) > 0.95
    path = tmp_path / "trees.npz"
    trees.save(path)
    back = TreeWindowModel.load(path)
    np.testing.assert_allclose(back.predict_proba(x[:7, :, :6]), trees.predict_proba(x[:7, :, :6]))
    assert model_features(back) == names
    machine = StateMachine(back, StateMachineConfig())
    for i in range(30):
        machine.update_features(_frame(0.1 * i, 1.0, 0.0))
    assert machine.state is HumanState.WALKING
    (tmp_path / "bad.npz").write_bytes(b"not an archive")
    with pytest.raises(InputFileError):
        TreeWindowModel.load(tmp_path / "bad.npz")
    with pytest.raises(InputFileError, match="does not exist"):
        TreeWindowModel.load(tmp_path / "none.npz")


def test_bad_frames_never_make_a_transition() -> None:
    x, y = _windows()
    cols = [ALL_FEATURES.index(n) for n in FEATURE_NAMES]
    machine = StateMachine(HCRF(num_hidden=2, n_restarts=1).fit(x[:, :, cols], y), StateMachineConfig())
    nan = [StateFeatures(0.1 * i, math.nan, math.nan, math.nan, None, False, math.nan, math.nan) for i in range(50)]
    assert all(machine.update_features(f) is HumanState.INITIAL for f in nan)
    # a jumping track: positions 5 m apart from frame to frame, no seats at all
    for i in range(50):
        track = Track(1, 5.0 + 0.1 * i, "map", 5.0 * (i % 2), 0.0, 0.0, 0.0, 0.0, np.eye(5))
        machine.update(5.0 + 0.1 * i, track, [])
    assert all(tr.to_state is not HumanState.SITTING for tr in machine.transitions)
    # time going backwards or not at all is ignored
    assert machine.update_features(StateFeatures(1.0, 0.0, 0.1, 0.0, "chair1")) is machine.state
