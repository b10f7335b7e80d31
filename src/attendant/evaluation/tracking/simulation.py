"""Tracking and target lock measured in the simulator, with the robot following the target.

One episode runs a scenario in :class:`~attendant.sim.SimEnv`: every step the rig's
scans become leg and person detections (base frame, :func:`rig_detector`), the tracker works
in the map frame (the robot's true pose stands in for the localiser; the scenario's
map and registered seats suppress static structure) or in the odometry frame, the lock keeps
the target, and a plain pursuit controller (omnidirectional base, stay
``follow_distance_m`` away, hold when closer) keeps the target in view. Ground truth
(map frame) is compared with the tracks mapped into the map with the true robot pose:
``map_T_fixed = robot_map * pose_fixed^-1`` at each step (identity in the map frame).

Measured per episode: frames where the lock's target estimate is within
``kept_radius_m`` of the true target and nearer to it than to anyone else (kept), and, while the target walks and the lock
is LOCKED, position errors (m) and body yaw errors (rad).

:func:`with_crossing_bystanders` adds people who cross the target's path: one walking
against it along the corridor, one crossing between the robot and the target.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from attendant.perception import PeopleDetector
from attendant.perception.detector import merge_close
from attendant.sim import SimConfig, SimEnv
from attendant.tracking.lock import LockConfig, TargetLock
from attendant.tracking.static_map import MapBirthFilter
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.types import (
    Detection,
    DetectionKind,
    FloatArray,
    HumanState,
    LaserScan,
    LockState,
    Pose2D,
    Track,
    Twist2D,
    wrap_angle,
)
from attendant.world.scenario import PersonSpec, Scenario, Stand, Walk

RigDetectFn = Callable[[Sequence[LaserScan]], Sequence[Detection]]
"""``detect(scans) -> detections`` (legs and/or persons) in the robot base frame."""


def rig_detector(people: PeopleDetector, merge_distance_m: float = 0.1) -> RigDetectFn:
    """Legs (kind LEG) and people with torso yaw (kind PERSON) of one rig frame, base frame.

    The tracker groups the legs itself (two per track at most, guided by its
    predictions), which survives people passing close to each other better than the
    detector's prediction-free pairing; the people detections then only bring torso yaw
    (run the tracker with ``person_positions=False``). Legs seen by two scanners closer
    than ``merge_distance_m`` are merged.
    """

    def detect(scans: Sequence[LaserScan]) -> list[Detection]:
        pts: list[FloatArray] = []
        scores: list[float] = []
        for scan in scans:
            if scan.height_m is not None and scan.height_m > people.config.leg_scan_max_height_m:
                continue
            found = people.legs.detect(scan)
            if found:
                mount = scan.mount or Pose2D(0.0, 0.0, 0.0)
                pts.append(mount.transform_points(np.array([[d.x_m, d.y_m] for d in found])))
                scores.extend(d.score for d in found)
        persons = people.detect(scans)
        if not pts:
            return list(persons)
        xy, sc = merge_close(np.concatenate(pts), np.array(scores), merge_distance_m)
        stamp = max(s.stamp_s for s in scans)
        frame = people.config.frame_id
        legs = [
            Detection(stamp, frame, float(x), float(y), float(c), DetectionKind.LEG)
            for (x, y), c in zip(xy, sc, strict=True)
        ]
        return legs + list(persons)

    return detect


@dataclass(frozen=True)
class FollowConfig:
    """The pursuit controller used to keep the target in view.

    Attributes:
        follow_distance_m: stay this far from the target; hold when closer.
        gain_per_s: proportional gain on the distance error.
        yaw_gain_per_s: proportional gain on the bearing of the target.
        max_speed_mps: speed limit; max_turn_radps: turn-rate limit.
    """

    follow_distance_m: float = 1.0
    gain_per_s: float = 1.5
    yaw_gain_per_s: float = 2.5
    max_speed_mps: float = 1.2
    max_turn_radps: float = 2.0

    def __post_init__(self) -> None:
        for name in ("follow_distance_m", "gain_per_s", "yaw_gain_per_s", "max_speed_mps", "max_turn_radps"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")


@dataclass(frozen=True)
class EpisodeConfig:
    """One simulated tracking episode.

    Attributes:
        duration_s: simulated time (``None``: the scenario's duration).
        warmup_s: frames before this are not scored (the tracker confirms, the lock acquires).
        kept_radius_m: the target counts as kept when the lock's estimate is this close
            to it (its torso; a seated person's legs are about 0.45 m in front of the hips)
            and closer to it than to anyone else.
        map_frame: track in the map frame with the robot's true pose (standing in for the
            localiser), with the scenario's map and seats suppressing static structure;
            else in the odometry frame, without a map.
    """

    tracker: TrackerConfig = field(default_factory=lambda: TrackerConfig(person_positions=False))
    lock: LockConfig = field(default_factory=LockConfig)
    follow: FollowConfig = field(default_factory=FollowConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    duration_s: float | None = None
    warmup_s: float = 0.5
    kept_radius_m: float = 0.75
    map_frame: bool = True

    def __post_init__(self) -> None:
        if self.duration_s is not None and not self.duration_s > 0.0:
            raise ValueError(f"duration_s must be positive, got {self.duration_s}")
        if not (self.warmup_s >= 0.0 and self.kept_radius_m > 0.0):
            raise ValueError("need warmup_s >= 0 and kept_radius_m > 0")


@dataclass(frozen=True)
class EpisodeResult:
    """What one episode measured (errors in m and rad, one entry per scored walking frame)."""

    scenario: str
    seed: int
    frames: int
    kept_frames: int
    position_errors_m: tuple[float, ...]
    yaw_errors_rad: tuple[float, ...]
    reacquisitions: int
    lost_frames: int


def with_crossing_bystanders(scenario: Scenario, speed_mps: float = 1.1) -> Scenario:
    """The scenario plus two bystanders crossing the target's path (for tests and evaluation).

    The target walks at 1.0 m/s (so that the crossings happen where they are meant to).
    One bystander walks the corridor against the target, 1.3 m to its side, passing it
    and the robot; one crosses the corridor at 0.75 m/s just in front of the target (it
    crosses the target's line 0.8 m ahead of it), legs close to the target's for a moment.
    """
    t0 = scenario.target.start
    target = replace(scenario.target, speed_mps=1.0)
    oncoming = PersonSpec(
        person_id="oncoming",
        start=Pose2D(t0.x_m + 11.0, t0.y_m + 1.3, math.pi),
        script=(Walk(((t0.x_m - 1.5, t0.y_m + 1.3),), speed_mps), Stand()),
        speed_mps=speed_mps,
    )
    cross_speed = 0.75
    y_start, y_end = 4.3, 0.7
    t_cross = (y_start - t0.y_m) / cross_speed
    x_cross = t0.x_m + 1.0 * t_cross + 0.8
    crosser = PersonSpec(
        person_id="crosser",
        start=Pose2D(x_cross, y_start, -math.pi / 2),
        script=(Walk(((x_cross, y_end),), cross_speed), Stand()),
        speed_mps=cross_speed,
    )
    return replace(
        scenario, name=f"{scenario.name}+crossing", target=target, others=(*scenario.others, oncoming, crosser)
    )


def _follow_command(target: Track | None, robot: Pose2D, cfg: FollowConfig) -> Twist2D:
    """Pursuit in the base frame: approach to ``follow_distance_m``, face the target."""
    if target is None:
        return Twist2D()
    local = robot.inverse().compose(Pose2D(target.x_m, target.y_m))
    dist = math.hypot(local.x_m, local.y_m)
    bearing = math.atan2(local.y_m, local.x_m)
    wz = max(-cfg.max_turn_radps, min(cfg.max_turn_radps, cfg.yaw_gain_per_s * bearing))
    if dist <= cfg.follow_distance_m:
        return Twist2D(0.0, 0.0, wz)
    speed = min(cfg.max_speed_mps, cfg.gain_per_s * (dist - cfg.follow_distance_m))
    return Twist2D(speed * local.x_m / dist, speed * local.y_m / dist, wz)


def run_episode(scenario: Scenario, detect: RigDetectFn, seed: int, config: EpisodeConfig) -> EpisodeResult:
    """Run one episode of ``scenario`` with seed ``seed`` (see the module docstring)."""
    env = SimEnv(scenario, config.sim)
    obs = env.reset(seed)
    truth = env.truth()
    birth_filter = MapBirthFilter(scenario.grid, seats=scenario.seats) if config.map_frame else None
    tracker = PeopleTracker(config.tracker, birth_filter=birth_filter)
    lock = TargetLock(config.lock)
    duration = config.duration_s if config.duration_s is not None else scenario.duration_s
    steps = round(duration / env.dt_s)
    frames = kept = lost = 0
    pos_err: list[float] = []
    yaw_err: list[float] = []
    for _ in range(steps):
        pose = truth.robot if config.map_frame else obs.odometry.pose
        tracks = tracker.update(detect(obs.scans), obs.stamp_s, pose)
        state = lock.update(tracks, obs.stamp_s, pose)
        estimate = lock.target()
        if obs.stamp_s >= config.warmup_s:
            frames += 1
            lost += state is LockState.LOST or state is LockState.NONE
            true_target = truth.target
            map_from_fixed = truth.robot.compose(pose.inverse())
            if estimate is not None:
                est = map_from_fixed.compose(estimate.pose)
                err = math.hypot(est.x_m - true_target.pose.x_m, est.y_m - true_target.pose.y_m)
                nearest_other = min(
                    (math.hypot(est.x_m - p.pose.x_m, est.y_m - p.pose.y_m) for p in truth.people if not p.is_target),
                    default=math.inf,
                )
                kept += err <= config.kept_radius_m and err < nearest_other
                if state is LockState.LOCKED and true_target.state is HumanState.WALKING:
                    pos_err.append(err)
                    yaw_err.append(abs(wrap_angle(est.yaw_rad - true_target.pose.yaw_rad)))
        obs, truth = env.step(_follow_command(estimate, pose, config.follow))
    return EpisodeResult(
        scenario=scenario.name,
        seed=seed,
        frames=frames,
        kept_frames=kept,
        position_errors_m=tuple(pos_err),
        yaw_errors_rad=tuple(yaw_err),
        reacquisitions=lock.reacquisitions,
        lost_frames=lost,
    )
