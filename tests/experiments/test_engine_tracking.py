"""``eval tracking-sim`` on an engine: the episodes as jobs give the sequential run's figures."""

from __future__ import annotations

from attendant.evaluation.tracking.sim_figures import SimTrackingConfig, sim_tracking_figures
from attendant.evaluation.tracking.simulation import EpisodeConfig
from attendant.experiments.engine import ProcessPool
from attendant.experiments.tracking_runs import episodes, sim_tracking_figures_on


def test_the_episodes_on_a_pool_give_the_sequential_figures() -> None:
    config = SimTrackingConfig(scenarios=("scenario1",), seeds=2, crossing=True, episode=EpisodeConfig(duration_s=1.0))
    assert [(e.scenario.name, e.seed) for e in episodes(config)] == [
        ("scenario1", 0),
        ("scenario1", 1),
        (episodes(config)[2].scenario.name, 0),
        (episodes(config)[2].scenario.name, 1),
    ]
    sequential = sim_tracking_figures(config, lambda _message: None)
    pooled = sim_tracking_figures_on(config, ProcessPool(2))
    assert pooled.pop("engine") == "a pool of 2 processes on this machine"
    assert pooled == sequential
