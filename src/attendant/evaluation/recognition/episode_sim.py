"""Simulating one recognition episode: a random scene, through perception and tracking (or ground truth only).

Every frame records, per subject, the ground truth (torso position, velocity, body yaw,
state) and the track the pipeline (``PeopleDetector`` on the four scans,
``PeopleTracker`` in the map frame with the robot's true pose) associates with the
subject: the track that was the subject's last frame while it stays within ``keep_m``,
else the nearest confirmed track within ``acquire_m`` (else none: a missing frame). The
robot follows the first subject ``follow_distance_m`` behind (its motion only sets the
viewpoint, so it steers on ground truth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from attendant.evaluation.recognition.encounters import refresh_encounters
from attendant.evaluation.recognition.records import (
    STATE_CODES,
    TRACK_COASTING,
    TRACK_MEASURED,
    TRACK_NONE,
    DatasetConfig,
    EpisodeRecord,
    FeatureSource,
)
from attendant.evaluation.recognition.scenes import random_scene
from attendant.sim.config import HumanConfig
from attendant.sim.humans import BodyState, PersonModel, draw_people, episode_streams, initial_state, step_person
from attendant.types import FloatArray, HumanState, Pose2D, Track, Twist2D, wrap_angle
from attendant.world.scenario import Scenario, Sit, Walk


class TrackSource(Protocol):
    """Perception + tracking for one episode: observation and robot pose to map-frame tracks."""

    def __call__(self, scans: Sequence[Any], stamp_s: float, robot_pose: Pose2D) -> list[Track]:
        """Confirmed tracks after this frame's scans."""
        ...


def pipeline_track_source(scenario: Scenario) -> TrackSource:
    """The project's detector (``load_default_detector``) and ``PeopleTracker`` for ``scenario``."""
    from attendant.perception.detector import PeopleDetector, load_default_detector
    from attendant.tracking.static_map import MapBirthFilter
    from attendant.tracking.tracker import PeopleTracker, TrackerConfig

    detector = PeopleDetector(load_default_detector())
    tracker = PeopleTracker(TrackerConfig(fixed_frame_id="map"), MapBirthFilter(scenario.grid))

    def source(scans: Sequence[Any], stamp_s: float, robot_pose: Pose2D) -> list[Track]:
        return tracker.update(detector.detect(scans), stamp_s, robot_pose)

    return source


def _follow_command(robot: Pose2D, target_xy: FloatArray, distance_m: float) -> Twist2D:
    """A proportional follower: get to ``distance_m`` from the target, facing it (base-frame twist)."""
    dx, dy = float(target_xy[0] - robot.x_m), float(target_xy[1] - robot.y_m)
    dist = math.hypot(dx, dy)
    bearing = math.atan2(dy, dx)
    speed = float(np.clip(0.8 * (dist - distance_m), 0.0, 1.0))
    local = bearing - robot.yaw_rad
    return Twist2D(speed * math.cos(local), speed * math.sin(local), float(np.clip(1.5 * wrap_angle(local), -1.5, 1.5)))


def _associate(
    tracks: list[Track], truth_xy: FloatArray, previous: list[int | None], cfg: DatasetConfig
) -> list[Track | None]:
    """The track of each subject (see the module docstring); ``previous`` is updated in place."""
    by_id = {t.track_id: t for t in tracks}
    chosen: list[Track | None] = [None] * truth_xy.shape[0]
    used: set[int] = set()
    for i, xy in enumerate(truth_xy):
        tid = previous[i]
        if tid is not None and tid in by_id:
            t = by_id[tid]
            if math.hypot(t.x_m - xy[0], t.y_m - xy[1]) <= cfg.keep_m:
                chosen[i] = t
                used.add(tid)
    for i, xy in enumerate(truth_xy):
        if chosen[i] is not None:
            continue
        best: Track | None = None
        best_d = cfg.acquire_m
        for t in tracks:
            d = math.hypot(t.x_m - xy[0], t.y_m - xy[1])
            if t.track_id not in used and not t.coasting and d <= best_d:
                best, best_d = t, d
        chosen[i] = best
        if best is not None:
            used.add(best.track_id)
    for i, c in enumerate(chosen):
        previous[i] = c.track_id if c is not None else None
    return chosen


def _final_point(scenario: Scenario, spec_index: int) -> tuple[FloatArray, bool]:
    """Where a subject's script ends and whether it ends seated."""
    spec = (scenario.target, *scenario.others)[spec_index]
    last = spec.script[-1]
    if isinstance(last, Sit):
        p = scenario.seat(last.seat_id).sitting_pose(last.offset_across_m)
        return np.array([p.x_m, p.y_m]), True
    walk = [a for a in spec.script if isinstance(a, Walk)][-1]
    return np.array(walk.waypoints_xy_m[-1]), False


def _people(scenario: Scenario, seed: int, cfg: HumanConfig) -> tuple[tuple[PersonModel, ...], list[BodyState]]:
    """The scenario's people exactly as ``SimEnv.reset(seed)`` draws them (same random stream)."""
    specs = (scenario.target, *scenario.others)
    models = draw_people(specs, scenario.seats, cfg, np.random.default_rng(episode_streams(seed)[0]))
    return models, [initial_state(m, spec.start) for m, spec in zip(models, specs, strict=True)]


def simulate_episode(seed: int, cfg: DatasetConfig, source: FeatureSource) -> EpisodeRecord:
    """Draw a scene from ``seed`` and simulate it at ``cfg.rate_hz`` until done or ``cfg.max_duration_s``.

    PIPELINE runs the full simulator (robot, rig, people) and perception + tracking;
    TRUTH steps only the people, with the simulator's own person model and random
    stream, so their motion is the same as in the PIPELINE episode of the same seed.
    """
    from attendant.sim import SimConfig, SimEnv

    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    scenario = random_scene(rng, cfg.scenes, f"recognition-{seed}")
    sim_cfg = SimConfig(rate_hz=cfg.rate_hz)
    dt = sim_cfg.dt_s
    n_sub = 1 + len(scenario.others)
    finals = [_final_point(scenario, i) for i in range(n_sub)]
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "txy", "tvel", "tyaw", "tstate", "kxy", "kvel", "kyaw", "kstat")}
    previous: list[int | None] = [None] * n_sub
    still_s = np.zeros(n_sub)
    env = SimEnv(scenario, sim_cfg) if source is FeatureSource.PIPELINE else None
    tracks_of = pipeline_track_source(scenario) if env is not None else None
    models, states = _people(scenario, seed, sim_cfg.humans) if env is None else ((), [])
    if env is not None:
        env.reset(seed)
        truth = env.truth()
    for step in range(int(cfg.max_duration_s / dt)):
        assoc: list[Track | None] = [None] * n_sub
        if env is not None and tracks_of is not None:
            target = truth.people[0]
            cmd = _follow_command(truth.robot, np.array([target.pose.x_m, target.pose.y_m]), cfg.follow_distance_m)
            obs, truth = env.step(cmd)
            stamp = obs.stamp_s
            people = [(p.pose, p.velocity_xy_mps, p.state) for p in truth.people]
            txy = np.array([[p.pose.x_m, p.pose.y_m] for p in truth.people])
            assoc = _associate(tracks_of(obs.scans, stamp, truth.robot), txy, previous, cfg)
        else:
            states = [step_person(m, b, sim_cfg.humans, dt) for m, b in zip(models, states, strict=True)]
            stamp = (step + 1) * dt
            people = [(b.pose, b.velocity_xy_mps, b.state) for b in states]
            txy = np.array([[b.x_m, b.y_m] for b in states])
        rows["t"].append(stamp)
        rows["txy"].append(txy)
        rows["tvel"].append([p[1] for p in people])
        rows["tyaw"].append([p[0].yaw_rad for p in people])
        rows["tstate"].append([STATE_CODES.index(p[2]) for p in people])
        rows["kxy"].append([(t.x_m, t.y_m) if t else (math.nan, math.nan) for t in assoc])
        rows["kvel"].append([(t.vx_mps, t.vy_mps) if t else (math.nan, math.nan) for t in assoc])
        rows["kyaw"].append([t.yaw_rad if t else math.nan for t in assoc])
        rows["kstat"].append(
            [TRACK_NONE if t is None else (TRACK_COASTING if t.coasting else TRACK_MEASURED) for t in assoc]
        )
        for i, (pose, vel, state) in enumerate(people):
            end, seated = finals[i]
            at_end = math.hypot(pose.x_m - end[0], pose.y_m - end[1]) < 0.35
            done = (state is HumanState.SITTING) if seated else (at_end and math.hypot(*vel) < 0.05)
            still_s[i] = still_s[i] + dt if done else 0.0
        if np.all(still_s >= cfg.tail_s):
            break
    record = EpisodeRecord(
        seed=seed,
        seats=scenario.seats,
        stamps_s=np.asarray(rows["t"], dtype=np.float64),
        truth_xy_m=np.asarray(rows["txy"], dtype=np.float64).transpose(1, 0, 2),
        truth_vel_mps=np.asarray(rows["tvel"], dtype=np.float64).transpose(1, 0, 2),
        truth_yaw_rad=np.asarray(rows["tyaw"], dtype=np.float64).T,
        truth_state=np.asarray(rows["tstate"], dtype=np.int64).T,
        track_xy_m=np.asarray(rows["kxy"], dtype=np.float64).transpose(1, 0, 2),
        track_vel_mps=np.asarray(rows["kvel"], dtype=np.float64).transpose(1, 0, 2),
        track_yaw_rad=np.asarray(rows["kyaw"], dtype=np.float64).T,
        track_status=np.asarray(rows["kstat"], dtype=np.int64).T,
        encounters=(),
    )
    return refresh_encounters(record, cfg)
