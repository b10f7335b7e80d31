"""Simulated training and test frames for the leg detector: a ground-truth follower in the shipped scenarios.

A robot follows the target of each shipped scenario (or of the scenario files of
``SimDataConfig.scenarios``: a generated family's train or validation worlds) at a distance
drawn per episode, one episode per scenario in turn; every cluster of a shin-height scan
within ``match_radius_m`` of a true leg is a leg and every other one a non-leg.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from attendant.evaluation.perception.dataset import NOT_LEG, UNLABELLED, ClusterSet, LabellingConfig, label_scans
from attendant.types import FloatArray, LaserScan, Pose2D, Twist2D


@dataclass(frozen=True)
class SimDataConfig:
    """Simulated training scans: how many, sampled every ``stride_steps`` steps, following distances (m).

    ``scenarios``: scenario names or files the episodes cycle through (empty: the shipped ones).
    """

    scans: int = 2000
    stride_steps: int = 6
    follow_distance_range_m: tuple[float, float] = (0.8, 4.5)
    seed: int = 0
    scenarios: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.scans < 0 or self.stride_steps < 1:
            raise ValueError("scans must be >= 0 and stride_steps >= 1")
        lo, hi = self.follow_distance_range_m
        if not 0.0 < lo <= hi:
            raise ValueError("follow_distance_range_m must be 0 < lo <= hi")


@dataclass(frozen=True, eq=False)
class SimFrame:
    """One simulated rig frame: its scans, each person's true legs ``(2, 2)`` (map frame), poses, robot pose."""

    scans: tuple[LaserScan, ...]
    robot: Pose2D
    legs_xy_m: tuple[FloatArray, ...]
    people: tuple[Pose2D, ...]
    walking: tuple[bool, ...]


def _follow_command(robot: Pose2D, target: Pose2D, distance_m: float) -> Twist2D:
    """A ground-truth follower: hold ``distance_m`` from the target, facing it."""
    local = robot.inverse().transform_points(np.array([[target.x_m, target.y_m]]))[0]
    rng_m = float(np.hypot(local[0], local[1]))
    bearing = math.atan2(local[1], local[0])
    gain = 1.2 * (rng_m - distance_m) / max(rng_m, 1e-6)
    return Twist2D(
        float(np.clip(gain * local[0], -1.0, 1.0)), float(np.clip(gain * local[1], -1.0, 1.0)), 1.5 * bearing
    )


def simulated_frames(config: SimDataConfig, frames: int) -> Iterator[SimFrame]:
    """``frames`` rig frames from the scenarios of ``config`` in turn, episodes seeded from ``config.seed``."""
    from attendant.sim import SimEnv
    from attendant.world.scenario import load_scenario, resolve_scenario, shipped_scenarios

    files = [resolve_scenario(n) for n in config.scenarios] if config.scenarios else shipped_scenarios()
    scenarios = [load_scenario(p) for p in files]
    rng = np.random.default_rng(config.seed)
    produced = 0
    episode = 0
    while produced < frames:
        scenario = scenarios[episode % len(scenarios)]
        env = SimEnv(scenario)
        env.reset(int(rng.integers(2**31)))
        lo, hi = config.follow_distance_range_m
        distance = float(rng.uniform(lo, hi))
        steps = int(scenario.duration_s / env.dt_s)
        truth = env.truth()
        for k in range(steps):
            target = truth.target.pose
            obs, truth = env.step(_follow_command(truth.robot, target, distance))
            if k % config.stride_steps:
                continue
            yield SimFrame(
                scans=obs.scans,
                robot=truth.robot,
                legs_xy_m=tuple(p.legs_xy_m for p in truth.people),
                people=tuple(p.pose for p in truth.people),
                walking=tuple(p.state.value == "walking" for p in truth.people),
            )
            produced += 1
            if produced >= frames:
                return
        episode += 1


def legs_in_scanner_frame(frame: SimFrame, scan: LaserScan) -> FloatArray:
    """All true legs of ``frame`` ``(2P, 2)`` in the frame of ``scan`` (mounted on the robot)."""
    mount = scan.mount or Pose2D(0.0, 0.0, 0.0)
    sensor = frame.robot.compose(mount)
    legs = np.concatenate(frame.legs_xy_m) if frame.legs_xy_m else np.zeros((0, 2))
    return sensor.inverse().transform_points(legs)


def simulated_clusters(
    config: SimDataConfig, labelling: LabellingConfig, leg_scan_max_height_m: float = 0.6
) -> ClusterSet:
    """Labelled clusters of ``config.scans`` simulated shin-height scans (unmatched clusters are non-legs)."""
    pairs: list[tuple[LaserScan, FloatArray | None]] = []
    for frame in simulated_frames(config, max(1, config.scans // 2)):
        for scan in frame.scans:
            if scan.height_m is not None and scan.height_m > leg_scan_max_height_m:
                continue
            pairs.append((scan, legs_in_scanner_frame(frame, scan)))
            if len(pairs) >= config.scans:
                break
        if len(pairs) >= config.scans:
            break
    sets = label_scans(pairs, labelling.segmentation, labelling.candidates, labelling.match_radius_m)
    labels = np.where(sets.labels == UNLABELLED, NOT_LEG, sets.labels)
    return ClusterSet(sets.features, labels, sets.scan_index, sets.candidate, sets.missed_labels)
