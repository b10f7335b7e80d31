"""``train detector``'s simulated scans on an engine: the episodes as jobs give the sequential clusters."""

from __future__ import annotations

import numpy as np

from attendant.evaluation.perception.dataset import LabellingConfig
from attendant.evaluation.perception.sim_data import SimDataConfig, episode_plan, simulated_clusters
from attendant.experiments.detector_data import simulated_clusters_on
from attendant.experiments.engine import ProcessPool


def test_the_episodes_on_a_pool_give_the_sequential_clusters() -> None:
    config = SimDataConfig(scans=90, stride_steps=40, seed=4, scenarios=("scenario1", "scenario2"))
    plan = episode_plan(config, config.scans // 2)
    assert len(plan) >= 2 and sum(e.frames for e in plan) == config.scans // 2
    lab = LabellingConfig()
    sequential = simulated_clusters(config, lab)
    pooled = simulated_clusters_on(config, lab, ProcessPool(2))
    np.testing.assert_array_equal(pooled.features, sequential.features)
    np.testing.assert_array_equal(pooled.labels, sequential.labels)
    np.testing.assert_array_equal(pooled.scan_index, sequential.scan_index)
