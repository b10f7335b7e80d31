"""2000 generated scenarios (train seeds, every family) are written, load, and simulate for one second.

Each scenario is generated, written as its files, loaded back with the ordinary loader, and run
for :data:`SIM_STEPS` steps of the built-in simulator at 5 Hz (one simulated second: the four
scanners, every person moving by their script or replayed path), the ground-truth follower
driving the robot. The seeds are dealt round the families in turn (``ATTENDANT_SCENARIO_SEEDS``
sets the total, default 2000) and cut into :data:`CHUNKS` test cases, each holding every family,
so that ``pytest -n 2`` spreads them evenly. The simulator's laser noise pools are shrunk to
2^14 draws (from 2^20, 25 ms per reset): noise plays no part in whether a world loads and its
people move, and the 2000 resets would otherwise take a minute of processor time.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import attendant.sim.env as sim_env
from attendant.scenarios.families import FAMILIES, SPLITS
from attendant.scenarios.generate import generate, provenance, write_scenario
from attendant.sim import SimConfig, SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.world.scenario import Walk, load_scenario

TOTAL_SEEDS = int(os.environ.get("ATTENDANT_SCENARIO_SEEDS", "2000"))
CHUNKS = 20
SIM_STEPS = 5
RATE_HZ = 5.0


def _cases(chunk: int) -> list[tuple[str, int]]:
    """The ``(family, train seed)`` pairs of test case ``chunk``: every family, seeds dealt in turn."""
    names = list(FAMILIES)
    first = SPLITS["train"].first
    pairs = [(names[k % len(names)], first + k // len(names)) for k in range(TOTAL_SEEDS)]
    return pairs[chunk::CHUNKS]


def _from_rest_m(speed_mps: float, time_s: float, accel_mps2: float = 1.0) -> float:
    """How far (m) someone starting from rest gets in ``time_s`` towards ``speed_mps`` at the simulator's 1 m/s^2."""
    t_up = min(time_s, speed_mps / accel_mps2)
    return 0.5 * accel_mps2 * t_up**2 + speed_mps * (time_s - t_up)


def test_the_cases_cover_every_family_and_the_total() -> None:
    cases = [c for chunk in range(CHUNKS) for c in _cases(chunk)]
    assert len(cases) == len(set(cases)) == TOTAL_SEEDS
    assert {name for name, _ in _cases(0)} == set(FAMILIES)
    assert all(seed in SPLITS["train"] for _, seed in cases)


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_generated_scenarios_load_and_simulate(tmp_path, monkeypatch, chunk):
    monkeypatch.setattr(sim_env, "NOISE_POOL_SIZE", 2**14)
    config = SimConfig(rate_hz=RATE_HZ)
    follower_config = FollowerConfig(robot=config.robot)
    for name, seed in _cases(chunk):
        path = write_scenario(generate(name, "train", seed), tmp_path)
        scenario = load_scenario(path)
        assert provenance(scenario.description) == (name, "train", seed)
        env = SimEnv(scenario, config)
        env.reset(seed)
        follower = GroundTruthFollower(scenario, follower_config)
        truth = env.truth()
        before = {p.person_id: (p.pose.x_m, p.pose.y_m) for p in truth.people}
        for _ in range(SIM_STEPS):
            _, truth = env.step(follower.command(truth))
        assert truth.clearance_map_m > 0.0, scenario.name  # the robot starts clear and the follower keeps clear
        xy = np.array([[p.pose.x_m, p.pose.y_m] for p in truth.people])
        assert np.isfinite(xy).all(), scenario.name
        assert scenario.grid.is_free(xy).all(), scenario.name  # nobody walked into a wall or off the map
        for spec in (scenario.target, *scenario.others):
            first = spec.script[0] if spec.script else None
            if isinstance(first, Walk):  # sets off at once: must have got going
                p = truth.person(spec.person_id).pose
                moved = np.hypot(p.x_m - before[spec.person_id][0], p.y_m - before[spec.person_id][1])
                share = 0.2 if spec.aware else 0.4  # the robot-aware keep off walls and others: slower
                least = share * _from_rest_m(first.speed_mps or spec.speed_mps or 0.8, SIM_STEPS / RATE_HZ)
                assert moved > least, f"{scenario.name}: {spec.person_id} moved {moved:.2f} m in 1 s"
