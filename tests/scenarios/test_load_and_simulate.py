"""Generated scenarios across families load and simulate: the ground-truth follower for one simulated second.

``ATTENDANT_SCENARIO_SEEDS`` sets the seeds per family of the load test (default 100) and
``ATTENDANT_SIMULATED_SEEDS`` those of the simulation test (default 30): 7 x 100 = 700 seeds
loaded and 7 x 30 = 210 simulated in the CI suite (about 15 s each on one core of the
project machine; every simulator reset draws its noise pools, about 25 ms).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from attendant.scenarios.families import FAMILIES, SPLITS
from attendant.scenarios.generate import generate, write_scenario
from attendant.sim import SimConfig, SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.world.scenario import load_scenario

LOAD_SEEDS = int(os.environ.get("ATTENDANT_SCENARIO_SEEDS", "100"))
SIM_SEEDS = int(os.environ.get("ATTENDANT_SIMULATED_SEEDS", "30"))
SPLIT_ORDER = ("train", "validation", "test")


def _seeds(count: int) -> list[tuple[str, int]]:
    """``count`` seeds spread over the three splits."""
    return [(SPLIT_ORDER[k % 3], SPLITS[SPLIT_ORDER[k % 3]].first + k // 3) for k in range(count)]


@pytest.mark.parametrize("name", list(FAMILIES))
def test_every_generated_file_loads(tmp_path, name):
    for split, seed in _seeds(LOAD_SEEDS):
        scenario = load_scenario(write_scenario(generate(name, split, seed), tmp_path))
        assert scenario.name == f"{name}_{split}_{seed:05d}"


@pytest.mark.parametrize("name", list(FAMILIES))
def test_generated_scenarios_simulate(tmp_path, name):
    config = SimConfig()
    for split, seed in _seeds(SIM_SEEDS):
        scenario = load_scenario(write_scenario(generate(name, split, seed), tmp_path))
        env = SimEnv(scenario, config)
        env.reset(seed)
        follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
        truth = env.truth()
        start = np.array([truth.target.pose.x_m, truth.target.pose.y_m])
        for _ in range(40):
            _, truth = env.step(follower.command(truth))
        assert truth.clearance_map_m > 0.0, scenario.name  # the robot starts clear and the follower stays clear
        moved = np.hypot(truth.target.pose.x_m - start[0], truth.target.pose.y_m - start[1])
        first = scenario.target.script[0]
        if hasattr(first, "waypoints_xy_m"):
            assert moved > 0.2, scenario.name  # the target set off along its script
        scans = env.truth()
        assert all(np.isfinite([p.pose.x_m for p in scans.people]))
