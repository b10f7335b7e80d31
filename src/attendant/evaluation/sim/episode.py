"""The simulator benchmark's episode: our simulator's timed steps, and the untimed recording IR-SIM replays.

The scene is a shipped scenario file (``scenario2`` by default), loaded at run time: its
map, seats and people, the robot following the target with :class:`GroundTruthFollower`.
The recording holds, step by step, the states the timed steps of the same seed pass
through (the robot's pose and the people's legs and torsos as our ray caster has them).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from attendant.sim.config import SimConfig
from attendant.sim.env import SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.types import FloatArray, Pose2D
from attendant.world.scenario import Scenario, load_scenario, resolve_scenario

DEFAULT_SCENARIO = "scenario2"
"""The shipped scenario the benchmark runs unless told otherwise."""

WARMUP_STEPS = 20
"""Untimed steps before timing (first calls pay for caches and lazy imports)."""


def bench_scenario(name_or_path: str = DEFAULT_SCENARIO) -> Scenario:
    """The scenario file ``name_or_path`` (a shipped name or a path), loaded as it is."""
    return load_scenario(resolve_scenario(name_or_path))


AWARE_CROWD = ("crowd", "validation", 10007)
"""The generated world of the robot-aware benchmark: the target and 7 others walking the other way."""


def aware_crowd_scenario(folder: Path) -> Scenario:
    """:data:`AWARE_CROWD` written into ``folder`` and loaded, every person robot-aware (8 people)."""
    from attendant.scenarios.generate import generate, write_scenario

    family, split, seed = AWARE_CROWD
    base = load_scenario(write_scenario(generate(family, split, seed), folder))
    return dataclasses.replace(
        base,
        target=dataclasses.replace(base.target, aware=True),
        others=tuple(dataclasses.replace(o, aware=True) for o in base.others),
    )


def time_sim_steps(scenario: Scenario, steps: int, seed: int, config: SimConfig | None = None) -> FloatArray:
    """Wall and CPU time (ms) of each of ``steps`` calls of ``SimEnv.step`` ``(2, steps)``, robot following.

    ``WARMUP_STEPS`` untimed steps come first. CPU time is this process's (it excludes
    time spent waiting for the processor on a busy machine).
    """
    cfg = config if config is not None else SimConfig()
    env = SimEnv(scenario, cfg)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=cfg.robot))
    env.reset(seed)
    truth = env.truth()
    out = np.zeros((2, steps))
    for k in range(-WARMUP_STEPS, steps):
        cmd = follower.command(truth)
        t0, c0 = time.perf_counter(), time.process_time()
        _, truth = env.step(cmd)
        if k >= 0:
            out[:, k] = ((time.perf_counter() - t0) * 1e3, (time.process_time() - c0) * 1e3)
    return out


@dataclass(frozen=True)
class Frame:
    """One recorded step: the robot's pose and the people's obstacles as our simulator had them.

    Attributes:
        robot: robot pose (map frame).
        torso_pose: ``(P, 3)`` torso x, y (m) and yaw (rad).
        torso_z_m: ``(P, 2)`` the torso's height interval (m).
        legs_xy_m: ``(2P, 2)`` leg centres (m), left then right per person.
        legs_z_m: ``(2P, 2)`` the legs' height intervals (m).
    """

    robot: Pose2D
    torso_pose: FloatArray
    torso_z_m: FloatArray
    legs_xy_m: FloatArray
    legs_z_m: FloatArray


@dataclass(frozen=True)
class Recording:
    """An untimed episode: its frames, the people's torso outlines ``(P, V, 2)`` and leg radii ``(2P,)``."""

    frames: tuple[Frame, ...]
    torso_local_xy_m: FloatArray
    leg_radius_m: FloatArray


def record_episode(scenario: Scenario, steps: int, seed: int, config: SimConfig) -> Recording:
    """The states of the timed steps of :func:`time_sim_steps` (same seed, same policy), untimed."""
    env = SimEnv(scenario, config)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
    env.reset(seed)
    truth = env.truth()
    frames = []
    for k in range(-WARMUP_STEPS, steps):
        _, truth = env.step(follower.command(truth))
        if k < 0:
            continue
        dyn = env._dynamic  # the people's obstacles this step, as the ray caster sees them
        n_vert = max(1, dyn.segment_z_m.shape[0] // max(1, len(truth.people)))
        frames.append(
            Frame(
                truth.robot,
                np.array([[p.pose.x_m, p.pose.y_m, p.pose.yaw_rad] for p in truth.people]).reshape(-1, 3),
                dyn.segment_z_m[::n_vert].copy(),
                dyn.circle_xy_m.copy(),
                dyn.circle_z_m.copy(),
            )
        )
    geometry = env._geometry
    return Recording(tuple(frames), geometry.torso_local_xy_m.copy(), geometry.leg_radius_m.copy())
