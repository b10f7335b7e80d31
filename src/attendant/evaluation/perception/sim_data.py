"""Simulated training and test frames for the leg detector: a ground-truth follower in the shipped scenarios.

A robot follows the target of each shipped scenario (or of the scenario files of
``SimDataConfig.scenarios``: a generated family's train or validation worlds) at a distance
drawn per episode, one episode per scenario in turn; every cluster of a shin-height scan
within ``match_radius_m`` of a true leg is a leg and every other one a non-leg.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from attendant.evaluation.perception.dataset import NOT_LEG, UNLABELLED, ClusterSet, LabellingConfig, label_scans
from attendant.types import FloatArray, LaserScan, Pose2D, Twist2D

if TYPE_CHECKING:
    from attendant.world.scenario import Scenario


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


@dataclass(frozen=True)
class SimEpisode:
    """One episode of :func:`simulated_frames`: its scenario file, seed, following distance (m) and frames."""

    scenario: Path
    seed: int
    distance_m: float
    frames: int


def episode_plan(config: SimDataConfig, frames: int) -> list[SimEpisode]:
    """The episodes that make ``frames`` rig frames, in order: scenarios in turn, seeds and distances from ``config.seed``."""
    from attendant.sim.config import SimConfig
    from attendant.world.scenario import load_scenario, resolve_scenario, shipped_scenarios

    files = [resolve_scenario(n) for n in config.scenarios] if config.scenarios else shipped_scenarios()
    durations = [load_scenario(p).duration_s for p in files]
    dt_s = SimConfig().dt_s
    rng = np.random.default_rng(config.seed)
    plan: list[SimEpisode] = []
    produced = 0
    while produced < frames:
        k = len(plan) % len(files)
        seed = int(rng.integers(2**31))
        lo, hi = config.follow_distance_range_m
        distance = float(rng.uniform(lo, hi))
        steps = int(durations[k] / dt_s)
        n = min(-(-steps // config.stride_steps), frames - produced)
        plan.append(SimEpisode(files[k], seed, distance, n))
        produced += n
    return plan


def episode_frames(episode: SimEpisode, stride_steps: int, scenario: Scenario | None = None) -> Iterator[SimFrame]:
    """The rig frames of one planned episode: a ground-truth follower, a frame every ``stride_steps`` steps."""
    from attendant.sim import SimEnv
    from attendant.world.scenario import load_scenario

    scenario = scenario if scenario is not None else load_scenario(episode.scenario)
    env = SimEnv(scenario)
    env.reset(episode.seed)
    steps = int(scenario.duration_s / env.dt_s)
    truth = env.truth()
    produced = 0
    for k in range(steps):
        target = truth.target.pose
        obs, truth = env.step(_follow_command(truth.robot, target, episode.distance_m))
        if k % stride_steps:
            continue
        yield SimFrame(
            scans=obs.scans,
            robot=truth.robot,
            legs_xy_m=tuple(p.legs_xy_m for p in truth.people),
            people=tuple(p.pose for p in truth.people),
            walking=tuple(p.state.value == "walking" for p in truth.people),
        )
        produced += 1
        if produced >= episode.frames:
            return


def simulated_frames(config: SimDataConfig, frames: int) -> Iterator[SimFrame]:
    """``frames`` rig frames from the scenarios of ``config`` in turn, episodes seeded from ``config.seed``."""
    from attendant.world.scenario import load_scenario

    loaded: dict[Path, Scenario] = {}
    for episode in episode_plan(config, frames):
        scenario = loaded.setdefault(episode.scenario, load_scenario(episode.scenario))
        yield from episode_frames(episode, config.stride_steps, scenario)


def shin_pairs(
    frames: Iterable[SimFrame], limit: int | None = None, leg_scan_max_height_m: float = 0.6
) -> list[tuple[LaserScan, FloatArray]]:
    """The shin-height scans of ``frames`` with their true legs in the scanner's frame, at most ``limit`` (None: all)."""
    pairs: list[tuple[LaserScan, FloatArray]] = []
    for frame in frames:
        for scan in frame.scans:
            if scan.height_m is not None and scan.height_m > leg_scan_max_height_m:
                continue
            pairs.append((scan, legs_in_scanner_frame(frame, scan)))
            if limit is not None and len(pairs) >= limit:
                return pairs
    return pairs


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
    frames = simulated_frames(config, max(1, config.scans // 2))
    return label_pairs(shin_pairs(frames, config.scans, leg_scan_max_height_m), labelling)


def label_pairs(pairs: Sequence[tuple[LaserScan, FloatArray | None]], labelling: LabellingConfig) -> ClusterSet:
    """The labelled clusters of shin scans with their true legs (unmatched clusters are non-legs)."""
    sets = label_scans(list(pairs), labelling.segmentation, labelling.candidates, labelling.match_radius_m)
    labels = np.where(sets.labels == UNLABELLED, NOT_LEG, sets.labels)
    return ClusterSet(sets.features, labels, sets.scan_index, sets.candidate, sets.missed_labels)
