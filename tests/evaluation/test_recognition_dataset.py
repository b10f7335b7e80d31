"""Recognition data: scenes, encounters, the cache format, disjoint splits, Table I scoring, the pyhcrf peer, a tiny end-to-end run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from attendant.cli import main
from attendant.evaluation.recognition.encounters import find_encounters
from attendant.evaluation.recognition.episode_cache import load_episodes, save_episodes
from attendant.evaluation.recognition.records import (
    STATE_CODES,
    TRACK_MEASURED,
    DatasetConfig,
    EncounterKind,
    EpisodeRecord,
    FeatureSource,
)
from attendant.evaluation.recognition.scenes import SceneConfig, random_scene
from attendant.experiments.recognition import run_recognition_experiment
from attendant.experiments.recognition_config import RecognitionExperimentConfig
from attendant.experiments.recognition_report import markdown
from attendant.experiments.recognition_scoring import table
from attendant.recognition.baselines import pyhcrf_available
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


def test_train_and_test_episodes_are_disjoint() -> None:
    from attendant.evaluation.recognition.dataset import _episode_seed, generate_episodes

    seed = RecognitionExperimentConfig().seed
    # every episode the experiment could draw (far more than it uses) has its own seed per split
    train_seeds = {_episode_seed(seed, "train", i) for i in range(2000)}
    test_seeds = {_episode_seed(seed, "test", i) for i in range(2000)}
    assert len(train_seeds) == len(test_seeds) == 2000 and not train_seeds & test_seeds
    # and the episodes generated for the two splits are different scenes with different people
    cfg = DatasetConfig(max_duration_s=5.0)
    splits = {
        split: generate_episodes(seed, split, 0, 1, cfg, FeatureSource.TRUTH, 1, lambda e, c: True)
        for split in ("train", "test")
    }
    assert splits["train"] and splits["test"]
    assert {e.seed for e in splits["train"]}.isdisjoint(e.seed for e in splits["test"])
    for a in splits["train"]:
        for b in splits["test"]:
            same_seats = [s.pose for s in a.seats] == [s.pose for s in b.seats]
            n = min(a.truth_xy_m.shape[1], b.truth_xy_m.shape[1])
            same_paths = a.truth_xy_m.shape[0] == b.truth_xy_m.shape[0] and np.allclose(
                a.truth_xy_m[:, :n], b.truth_xy_m[:, :n]
            )
            assert not (same_seats or same_paths)


@pytest.mark.skipif(
    not pyhcrf_available(),
    reason="pyhcrf is not installed (pip install --no-deps --no-build-isolation pyhcrf==0.1.0, as .ci/run does)",
)
def test_the_pyhcrf_peer_learns_a_separable_tiny_case() -> None:
    from attendant.recognition.baselines import PyHCRFBaseline

    rng = np.random.default_rng(0)

    def windows(n: int) -> tuple[np.ndarray, np.ndarray]:
        x = rng.normal(0.0, 1.0, (2 * n, 5, 3))
        x[:n, :, 0] += 2.0  # the first feature tells "sit" from "pass_by"
        return x, np.array(["sit"] * n + ["pass_by"] * n)

    x_train, y_train = windows(20)
    x_test, y_test = windows(20)
    model = PyHCRFBaseline(seed=0).fit(x_train, y_train)
    assert isinstance(model.abnormal_, bool) and model.message_
    assert np.mean(model.predict(x_test) == y_test) >= 0.9
    # seeded: the same fit twice gives the same predictions
    again = PyHCRFBaseline(seed=0).fit(x_train, y_train)
    assert np.array_equal(again.predict(x_test), model.predict(x_test))


def test_without_pyhcrf_the_experiment_names_the_reason(monkeypatch: pytest.MonkeyPatch) -> None:
    import attendant.experiments.recognition as experiment

    def fake_splits(cfg: RecognitionExperimentConfig, progress: object) -> tuple[list[EpisodeRecord], ...]:
        return _synthetic_episodes(12, 1), _synthetic_episodes(6, 2), {"train": "mem", "test": "mem"}

    monkeypatch.setattr(experiment, "load_splits", fake_splits)
    monkeypatch.setattr(experiment, "pyhcrf_available", lambda: False)
    cfg = RecognitionExperimentConfig(
        seed=3, source=FeatureSource.PIPELINE, train_counts=(10, 10), test_counts=(5, 5), n_restarts=1
    )
    result = run_recognition_experiment(cfg)
    assert result["baselines"]["pyhcrf"] is None and "not installed" in result["baselines"]["pyhcrf_reason"]
