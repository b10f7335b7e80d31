"""Episodes of the hard recognition benchmark: a generated world simulated through the attendant's own perception.

One episode is one scenario of a family (:mod:`attendant.scenarios.families`) for one seed of a
split, simulated at ``rate_hz`` (10 Hz: the attendant decides at 10 Hz) with the robot following
the target on ground truth (:class:`~attendant.sim.gt_follower.GroundTruthFollower`: 1 m behind,
holding still within 1 m). Every frame goes through what the closed loop runs before its
recogniser: the default leg detector on the four scans, the people tracker in the map frame (the
robot's true pose) and the target lock; the recogniser's input is the lock's target while it is
``LOCKED`` (else none), exactly as :class:`~attendant.system.stages.StateMachineRecogniser` gets it.
So a target the tracker lost or swapped for a bystander reaches the recogniser as it would on the
robot. Per frame the episode keeps the target's ground truth, that track, whether the track is on
the target (within :data:`ON_TARGET_M` of them), the robot's position, and a summary of the scan
points around the track (:data:`SCAN_COLUMNS`): at waist height, what the torso features and the
rise watch (:mod:`attendant.system.rising`) need; at shin height, the legs' spread.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.records import STATE_CODES, TRACK_COASTING, TRACK_MEASURED, TRACK_NONE
from attendant.recognition.features import seat_geometry
from attendant.system.config import AttendantConfig
from attendant.system.rising import RiseConfig, waist_points
from attendant.types import FloatArray, HumanState, LaserScan, LockState, Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import Scenario, Sit, Walk

if TYPE_CHECKING:
    from attendant.scenarios.generate import Generated

ON_TARGET_M = 0.8
"""A track this close to the target's true centre is theirs (a seated person's legs are ~0.45 m ahead), m."""
WAIST_RADIUS_M = 0.5
"""Waist-height points this close to the tracked legs are the torso (m)."""
SHIN_RADIUS_M = 0.4
"""Shin-height points this close to the tracked legs are the legs (m)."""
TAIL_S = 3.0
"""An episode ends this long after the target finished its script (s), or at the scenario's duration."""

SCAN_COLUMNS = (
    "waist_count",
    "waist_dx_m",
    "waist_dy_m",
    "waist_width_m",
    "shin_count",
    "shin_spread_m",
    "rise_count",
    "rise_x_m",
    "rise_y_m",
)
"""Per frame: waist points within :data:`WAIST_RADIUS_M` of the track (count, centroid minus the track, m,
and the largest distance between two of them, m); shin points within :data:`SHIN_RADIUS_M` (count, largest
distance); and what the rise watch sees for the nearest seat (``rise_seat``): the waist points within its
``radius_m`` of the point ``torso_behind_m`` behind the track (count, centroid in the map frame, m). NaN
(counts 0) without a track."""


@dataclass(frozen=True, eq=False)
class HardEpisode:
    """One simulated world, the target's ``N`` frames.

    Attributes:
        family, split, seed: where the scenario came from (``seed`` also seeds the simulator).
        seats: the registered seats.
        stamps_s: ``(N,)`` frame times (s).
        truth_xy_m, truth_vel_mps: ``(N, 2)`` the target's true centre (m) and velocity (m/s).
        truth_yaw_rad: ``(N,)``; truth_state: ``(N,)`` index into ``STATE_CODES``.
        track_xy_m, track_vel_mps: ``(N, 2)`` the lock's target track (NaN when none).
        track_yaw_rad: ``(N,)``; track_status: ``(N,)`` ``TRACK_NONE`` / ``TRACK_MEASURED`` / ``TRACK_COASTING``.
        on_target: ``(N,)`` that track is the target's.
        robot_xy_m: ``(N, 2)`` the robot's true position (m).
        scan: ``(N, len(SCAN_COLUMNS))``; rise_seat: ``(N,)`` seat index of the rise columns (-1: none).
    """

    family: str
    split: str
    seed: int
    seats: tuple[Seat, ...]
    stamps_s: FloatArray
    truth_xy_m: FloatArray
    truth_vel_mps: FloatArray
    truth_yaw_rad: FloatArray
    truth_state: NDArray[np.int64]
    track_xy_m: FloatArray
    track_vel_mps: FloatArray
    track_yaw_rad: FloatArray
    track_status: NDArray[np.int64]
    on_target: NDArray[np.bool_]
    robot_xy_m: FloatArray
    scan: FloatArray
    rise_seat: NDArray[np.int64]


def _largest_gap(points: FloatArray) -> float:
    """The largest distance between two of ``points`` ``(M, 2)`` (m); 0 for fewer than two."""
    if points.shape[0] < 2:
        return 0.0
    d = points[:, None, :] - points[None, :, :]
    return float(np.sqrt(np.max(np.sum(d * d, axis=2))))


def _scan_points(scans: Sequence[LaserScan], pose: Pose2D, below_m: float) -> FloatArray:
    """Valid end points ``(M, 2)`` (map frame) of the scans mounted lower than ``below_m``."""
    out = [
        pose.transform_points(s.mount.transform_points(s.points_xy()))
        for s in scans
        if s.mount is not None and s.height_m is not None and s.height_m < below_m
    ]
    return np.vstack(out) if out else np.zeros((0, 2))


def scan_summary(
    scans: Sequence[LaserScan], pose: Pose2D, track_xy: FloatArray, seats: Sequence[Seat], rising: RiseConfig
) -> tuple[FloatArray, int]:
    """One frame's :data:`SCAN_COLUMNS` around the tracked position ``track_xy`` ``(2,)`` (map frame, m), and ``rise_seat``."""
    row = np.full(len(SCAN_COLUMNS), np.nan)
    row[[0, 4, 6]] = 0.0
    if not np.all(np.isfinite(track_xy)):
        return row, -1
    waist = waist_points(scans, pose, rising.waist_min_height_m)
    shin = _scan_points(scans, pose, rising.waist_min_height_m)
    near = waist[np.hypot(*(waist - track_xy).T) <= WAIST_RADIUS_M] if waist.size else waist
    if near.shape[0]:
        row[0], row[3] = near.shape[0], _largest_gap(near)
        row[1:3] = near.mean(axis=0) - track_xy
    legs = shin[np.hypot(*(shin - track_xy).T) <= SHIN_RADIUS_M] if shin.size else shin
    if legs.shape[0]:
        row[4], row[5] = legs.shape[0], _largest_gap(legs)
    if not seats:
        return row, -1
    fronts, yaws = seat_geometry(seats)
    k = int(np.argmin(np.hypot(*(fronts - track_xy).T)))
    centre = track_xy - rising.torso_behind_m * np.array([math.cos(yaws[k]), math.sin(yaws[k])])
    torso = waist[np.hypot(*(waist - centre).T) <= rising.radius_m] if waist.size else waist
    if torso.shape[0]:
        row[6] = torso.shape[0]
        row[7:9] = torso.mean(axis=0)
    return row, k


def in_memory_scenario(generated: Generated) -> Scenario:
    """The :class:`Scenario` of a :class:`~attendant.scenarios.generate.Generated` draw, as its file would load."""
    d = generated.draft
    where = Path(f"<{generated.name}>")
    return Scenario(
        generated.name,
        generated.description,
        where,
        where,
        d.canvas.grid(),
        d.seats,
        d.robot_start,
        d.target,
        d.others,
        d.duration_s,
    )


def _target_end(scenario: Scenario) -> tuple[FloatArray, bool]:
    """Where the target's script ends (m) and whether it ends seated."""
    last = scenario.target.script[-1] if scenario.target.script else None
    if isinstance(last, Sit):
        p = scenario.seat(last.seat_id).sitting_pose(last.offset_across_m)
        return np.array([p.x_m, p.y_m]), True
    walks = [a for a in scenario.target.script if isinstance(a, Walk)]
    end = walks[-1].waypoints_xy_m[-1] if walks else (scenario.target.start.x_m, scenario.target.start.y_m)
    return np.array(end), False


def simulate_hard_episode(family_name: str, split: str, seed: int, rate_hz: float = 10.0) -> HardEpisode:
    """Generate ``family_name``'s scenario for ``seed`` of ``split`` and simulate it (see the module docstring)."""
    from attendant.perception.detector import PeopleDetector, load_default_detector
    from attendant.scenarios.generate import generate
    from attendant.sim import SimConfig, SimEnv
    from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
    from attendant.tracking.lock import TargetLock
    from attendant.tracking.static_map import MapBirthFilter
    from attendant.tracking.tracker import PeopleTracker

    scenario = in_memory_scenario(generate(family_name, split, seed))
    att = AttendantConfig()
    sim_cfg = SimConfig(rate_hz=rate_hz)
    env = SimEnv(scenario, sim_cfg)
    env.reset(seed)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=sim_cfg.robot))
    detector = PeopleDetector(load_default_detector(att.detector.legs), att.detector)
    tracker = PeopleTracker(att.tracker, MapBirthFilter(scenario.grid))
    lock = TargetLock(att.lock)
    end, seated_end = _target_end(scenario)
    rows: dict[str, list[Any]] = {
        k: [] for k in ("t", "txy", "tvel", "tyaw", "ts", "kxy", "k", "kst", "on", "rxy", "scan", "rs")
    }
    truth = env.truth()
    done_s = 0.0
    for _ in range(int(scenario.duration_s * rate_hz)):
        obs, truth = env.step(follower.command(truth))
        tracks = tracker.update(detector.detect(obs.scans), obs.stamp_s, truth.robot)
        state = lock.update(tracks, obs.stamp_s, truth.robot)
        target = lock.target() if state is LockState.LOCKED else None
        person = truth.target
        txy = np.array([person.pose.x_m, person.pose.y_m])
        kxy = np.array([target.x_m, target.y_m]) if target is not None else np.full(2, np.nan)
        summary, rise_seat = scan_summary(obs.scans, truth.robot, kxy, scenario.seats, att.rising)
        rows["t"].append(obs.stamp_s)
        rows["txy"].append(txy)
        rows["tvel"].append(person.velocity_xy_mps)
        rows["tyaw"].append(person.pose.yaw_rad)
        rows["ts"].append(STATE_CODES.index(person.state))
        rows["k"].append(
            (target.vx_mps, target.vy_mps, target.yaw_rad) if target is not None else (math.nan, math.nan, math.nan)
        )
        rows["kst"].append(TRACK_NONE if target is None else (TRACK_COASTING if target.coasting else TRACK_MEASURED))
        rows["on"].append(bool(target is not None and math.dist(kxy, txy) <= ON_TARGET_M))
        rows["rxy"].append((truth.robot.x_m, truth.robot.y_m))
        rows["scan"].append(summary)
        rows["rs"].append(rise_seat)
        rows["kxy"].append(kxy)
        at_end = math.dist(txy, end) < 0.35
        finished = person.state is HumanState.SITTING if seated_end else math.hypot(*person.velocity_xy_mps) < 0.05
        done_s = done_s + 1.0 / rate_hz if at_end and finished else 0.0
        if done_s >= TAIL_S:
            break
    k = np.asarray(rows["k"], dtype=np.float64).reshape(-1, 3)
    return HardEpisode(
        family=family_name,
        split=split,
        seed=seed,
        seats=scenario.seats,
        stamps_s=np.asarray(rows["t"], dtype=np.float64),
        truth_xy_m=np.asarray(rows["txy"], dtype=np.float64).reshape(-1, 2),
        truth_vel_mps=np.asarray(rows["tvel"], dtype=np.float64).reshape(-1, 2),
        truth_yaw_rad=np.asarray(rows["tyaw"], dtype=np.float64),
        truth_state=np.asarray(rows["ts"], dtype=np.int64),
        track_xy_m=np.asarray(rows["kxy"], dtype=np.float64).reshape(-1, 2),
        track_vel_mps=np.ascontiguousarray(k[:, :2]),
        track_yaw_rad=np.ascontiguousarray(k[:, 2]),
        track_status=np.asarray(rows["kst"], dtype=np.int64),
        on_target=np.asarray(rows["on"], dtype=bool),
        robot_xy_m=np.asarray(rows["rxy"], dtype=np.float64).reshape(-1, 2),
        scan=np.asarray(rows["scan"], dtype=np.float64).reshape(-1, len(SCAN_COLUMNS)),
        rise_seat=np.asarray(rows["rs"], dtype=np.int64),
    )
