"""The pooled figures of simulated tracking episodes, and one short run of them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.evaluation.tracking.sim_figures import SimTrackingConfig, episode_figures, sim_tracking_figures
from attendant.evaluation.tracking.simulation import EpisodeConfig, EpisodeResult


def _episode(name: str, frames: int, kept: int, pos: tuple[float, ...], yaw: tuple[float, ...]) -> EpisodeResult:
    return EpisodeResult(name, 0, frames, kept, pos, yaw, reacquisitions=1, lost_frames=frames - kept)


def test_episodes_are_pooled_frame_by_frame() -> None:
    a = _episode("a", 10, 10, (0.1, 0.1), (math.radians(2.0),))
    b = _episode("b", 30, 20, (0.3,), (math.radians(4.0), math.radians(6.0)))
    out = episode_figures([a, b])
    assert out["episodes"] == 2 and out["frames"] == 40
    assert out["target_kept_fraction"] == pytest.approx(30 / 40)
    assert out["lost_frames"] == 10 and out["reacquisitions"] == 2
    assert out["walking_frames_scored"] == 3
    assert out["position_rmse_m"] == pytest.approx(math.sqrt((0.01 + 0.01 + 0.09) / 3))
    assert out["yaw_median_error_deg"] == pytest.approx(4.0)
    first, second = out["per_episode"]
    assert first == {
        "scenario": "a",
        "seed": 0,
        "kept_fraction": 1.0,
        "position_rmse_m": pytest.approx(0.1),
        "yaw_median_error_deg": pytest.approx(2.0),
    }
    assert second["kept_fraction"] == pytest.approx(20 / 30)
    assert second["yaw_median_error_deg"] == pytest.approx(5.0)


def test_figures_without_frames_to_compute_them_are_none() -> None:
    out = episode_figures([_episode("a", 0, 0, (), ())])
    assert out["target_kept_fraction"] is None
    assert out["position_rmse_m"] is None and out["yaw_median_error_deg"] is None
    assert out["per_episode"][0]["kept_fraction"] is None
    empty = episode_figures([])
    assert empty["episodes"] == 0 and empty["per_episode"] == [] and empty["position_rmse_m"] is None


def test_a_short_run_reports_each_episode_before_it_runs() -> None:
    from attendant.perception.detector import default_model_path

    if not default_model_path().exists():
        pytest.skip(f"no shipped leg model at {default_model_path()}")
    heard: list[str] = []
    counted: list[tuple[int, int]] = []
    config = SimTrackingConfig(scenarios=("scenario2",), seeds=2, crossing=False, episode=EpisodeConfig(duration_s=2.0))
    out = sim_tracking_figures(config, heard.append, lambda done, total, what="": counted.append((done, total)))
    assert heard == ["scenario2 seed 0 ...", "scenario2 seed 1 ..."]
    assert counted[0] == (0, 2) and counted[-1] == (2, 2)  # a count of the episodes for the progress bar
    assert out["episodes"] == 2 and [e["seed"] for e in out["per_episode"]] == [0, 1]
    assert out["frames"] > 0 and np.isfinite(out["target_kept_fraction"])
