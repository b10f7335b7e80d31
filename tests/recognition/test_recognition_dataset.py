"""Recognition data: scenes, encounters, the cache format, Table I scoring, a tiny end-to-end run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from attendant.cli import main
from attendant.experiments.recognition import RecognitionExperimentConfig, markdown, run_recognition_experiment, table
from attendant.recognition.dataset import (
    STATE_CODES,
    TRACK_MEASURED,
    DatasetConfig,
    EncounterKind,
    EpisodeRecord,
    FeatureSource,
    find_encounters,
    load_episodes,
    save_episodes,
)
from attendant.recognition.scenes import SceneConfig, random_scene
from attendant.types import HumanState, Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.scenario import Sit


def test_table_reproduces_the_papers_arithmetic() -> None:
    # Table I: pass-by 135 / 134 / 128, sit 61 / 62 / 55, total 196 / 196 / 183.
    y_true = np.array(["pass_by"] * 135 + ["sit"] * 61)
    y_pred = np.array(["pass_by"] * 128 + ["sit"] * 7 + ["sit"] * 55 + ["pass_by"] * 6)
    rows = table(y_true, y_pred)
    assert (rows["pass_by"]["precision"], rows["pass_by"]["recall"], rows["pass_by"]["f1"]) == (95.5, 94.8, 95.2)
    assert (rows["sit"]["precision"], rows["sit"]["recall"], rows["sit"]["f1"]) == (88.7, 90.2, 89.4)
    assert rows["total"] == {
        "data": 196,
        "detected": 196,
        "correct": 183,
        "precision": 93.4,
        "recall": 93.4,
        "f1": 93.4,
    }


def _record() -> EpisodeRecord:
    """One subject walks past seat1 (x = 3), then walks to seat2 (x = 8) and sits (10 s at 40 Hz)."""
    seats = (
        Seat("seat1", SeatKind.CHAIR, Pose2D(3.0, 1.0, -math.pi / 2)),
        Seat("seat2", SeatKind.CHAIR, Pose2D(8.0, 1.0, -math.pi / 2)),
    )
    t = np.arange(1, 401) * 0.025
    x = np.minimum(t * 1.0, 7.9)
    y = np.full_like(t, 0.0)
    state = np.where(t < 7.9, STATE_CODES.index(HumanState.WALKING), STATE_CODES.index(HumanState.STANDING))
    state[t >= 9.0] = STATE_CODES.index(HumanState.SITTING)
    xy = np.stack([x, y], axis=1)[None]
    vel = np.zeros_like(xy)
    vel[0, t < 7.9, 0] = 1.0
    return EpisodeRecord(
        seed=5,
        seats=seats,
        stamps_s=t,
        truth_xy_m=xy,
        truth_vel_mps=vel,
        truth_yaw_rad=np.zeros((1, t.shape[0])),
        truth_state=state[None].astype(np.int64),
        track_xy_m=xy + 0.01,
        track_vel_mps=vel,
        track_yaw_rad=np.zeros((1, t.shape[0])),
        track_status=np.full((1, t.shape[0]), TRACK_MEASURED, dtype=np.int64),
        encounters=(),
    )


def test_encounters_from_ground_truth() -> None:
    record = _record()
    found = find_encounters(record, DatasetConfig())
    kinds = [(e.kind, e.seat_index) for e in found]
    assert kinds == [(EncounterKind.PASS_BY, 0), (EncounterKind.SIT, 1)]
    passing, sit = found
    # Within 2 m of seat1's front-centre (3.0, 0.775): |x - 3| < sqrt(4 - 0.775^2) = 1.844.
    assert passing.start_s == pytest.approx(1.156, abs=0.026) and passing.end_s == pytest.approx(4.844, abs=0.026)
    assert passing.event_s == pytest.approx(3.0, abs=0.03)
    assert sit.start_s == pytest.approx(7.9, abs=0.03) and sit.event_s == pytest.approx(9.0, abs=0.03)
    assert math.isnan(sit.leave_s)


def test_episode_cache_round_trip(tmp_path: Path) -> None:
    record = _record()
    record = EpisodeRecord(**{**record.__dict__, "encounters": find_encounters(record, DatasetConfig())})
    path = tmp_path / "episodes.npz"
    save_episodes(path, [record, record])
    loaded = load_episodes(path)
    assert len(loaded) == 2
    again = loaded[1]
    assert repr(again.encounters) == repr(record.encounters)  # repr: leave_s is NaN
    assert [s.pose for s in again.seats] == [s.pose for s in record.seats]
    np.testing.assert_array_equal(again.truth_state, record.truth_state)
    np.testing.assert_array_equal(again.track_xy_m, record.track_xy_m)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["version"] = np.array([0])
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match="dataset version 0"):
        load_episodes(path)


def test_random_scenes_are_consistent() -> None:
    for seed in range(6):
        scene = random_scene(np.random.default_rng(seed), SceneConfig(), f"s{seed}")
        ids = {s.seat_id for s in scene.seats}
        assert len(scene.seats) >= 2
        people = (scene.target, *scene.others)
        for person in people:
            xy = np.array([[person.start.x_m, person.start.y_m]])
            assert scene.grid.is_free(xy)[0] and scene.grid.clearance_m(xy)[0] >= 0.3
            for action in person.script:
                if isinstance(action, Sit):
                    assert action.seat_id in ids
        sitters = [a.seat_id for p in people for a in p.script if isinstance(a, Sit)]
        assert len(sitters) == len(set(sitters))  # nobody shares a seat


def _synthetic_episodes(n: int, seed: int) -> list[EpisodeRecord]:
    """Variations of :func:`_record`: speeds, lateral offsets and noise differ per episode."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        base = _record()
        noise = rng.normal(0.0, 0.02, base.truth_xy_m.shape)
        xy = base.truth_xy_m + noise + np.array([0.0, rng.uniform(-0.3, 0.3)])
        rec = EpisodeRecord(**{**base.__dict__, "truth_xy_m": xy, "track_xy_m": xy})
        out.append(EpisodeRecord(**{**rec.__dict__, "encounters": find_encounters(rec, DatasetConfig())}))
    return out


def test_experiment_runner_on_synthetic_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    import attendant.experiments.recognition as experiment

    def fake_splits(cfg: RecognitionExperimentConfig, progress: object) -> tuple[list[EpisodeRecord], ...]:
        return _synthetic_episodes(12, 1), _synthetic_episodes(6, 2), {"train": "mem", "test": "mem"}

    monkeypatch.setattr(experiment, "load_splits", fake_splits)
    cfg = RecognitionExperimentConfig(
        seed=3, source=FeatureSource.PIPELINE, train_counts=(10, 10), test_counts=(5, 5), n_restarts=1
    )
    result = run_recognition_experiment(cfg)
    assert result["table"]["total"]["data"] == 10
    assert result["table"]["sit"]["data"] == 5 and result["table"]["pass_by"]["data"] == 5
    assert set(result["baselines"]) >= {"logistic_regression", "pyhcrf"}
    assert result["online"]["sit_sequences"] == 5 and result["online"]["pass_by_sequences"] == 5
    assert result["split"]["test"]["episodes"] == 5
    assert "| Sit on the chair | 5 |" in markdown(result)
    with pytest.raises(ValueError, match="not enough usable encounters"):
        run_recognition_experiment(RecognitionExperimentConfig(train_counts=(20, 10), n_restarts=1))


def test_cli_rejects_bad_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "recognition", "--jobs", "0"])
    assert exc.value.code == 2
    assert "argument --jobs: expected a positive integer, got 0" in capsys.readouterr().err
