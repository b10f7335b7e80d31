"""Localisation evaluation in the simulator: accuracy while tracking, and recovery from a wrong start.

The robot is driven by ground truth along a seeded route of straight, clear
segments through the scenario's free space (speed ``speed_mps``, yaw swinging
sinusoidally so that rotation is exercised too) while the people of the scenario
do what their scripts say. Two episodes with the same seed:

1. *tracking*: the filter starts at the true pose (0.05 m / 0.02 rad spread);
   RMSE of position and yaw over every step.
2. *recovery*: the filter starts 1 m and 30 deg off (with the default initial
   spread, 0.5 m / 15 deg, as Nav2's initial pose); ``converged_s`` is the first time
   after which the error stays within 0.10 m and 3 deg to the end of the episode.
3. *confident recovery*: the same wrong start with a tight spread (0.05 m / 0.02
   rad), so that no particle is near the truth and only injection can recover:
   ``converged_confident_s``.

Odometry alone (dead reckoning from the true start) is reported beside the filter.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.navigation.localization import MclConfig, MonteCarloLocalizer
from attendant.types import FloatArray, Pose2D, Twist2D, wrap_angle
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import Scenario

CONVERGED_XY_M = 0.10
CONVERGED_YAW_RAD = math.radians(3.0)


@dataclass(frozen=True)
class RouteConfig:
    """How the evaluation drives the robot.

    Attributes:
        speed_mps: cruise speed (m/s).
        yaw_rate_amplitude_radps: amplitude of the sinusoidal yaw rate (rad/s).
        yaw_period_s: its period (s).
        waypoint_clearance_m: clearance of route waypoints (m).
        segment_clearance_m: clearance along route segments (m).
        min_segment_m: shortest route segment (m).
        waypoint_tolerance_m: a waypoint is reached this close (m).
    """

    speed_mps: float = 0.6
    yaw_rate_amplitude_radps: float = 0.4
    yaw_period_s: float = 12.0
    waypoint_clearance_m: float = 0.7
    segment_clearance_m: float = 0.5
    min_segment_m: float = 2.0
    waypoint_tolerance_m: float = 0.2


def waypoint_route(
    grid: OccupancyGrid, start: Pose2D, count: int, cfg: RouteConfig, rng: np.random.Generator
) -> FloatArray:
    """``count`` waypoints ``(count, 2)`` joined by clear straight segments, from ``start``.

    A segment keeps ``segment_clearance_m`` (or the clearance of its first point, if less).
    """
    free = grid.cell_to_world(np.argwhere(grid.distance_m >= cfg.waypoint_clearance_m)[:, ::-1])
    if free.shape[0] == 0:
        raise ValueError("the map has no cell with the route's clearance")
    pts: list[FloatArray] = []
    here = np.array([start.x_m, start.y_m])
    for _ in range(50 * count):
        if len(pts) == count:
            break
        cand = free[rng.integers(free.shape[0])]
        length = float(np.hypot(*(cand - here)))
        if length < cfg.min_segment_m:
            continue
        s = np.linspace(0.0, 1.0, max(2, math.ceil(length / (0.5 * grid.resolution_m))))[:, None]
        need = min(cfg.segment_clearance_m, float(grid.clearance_m(here[None, :])[0]) - 0.01)
        if float(grid.clearance_m(here[None, :] + s * (cand - here)[None, :]).min()) < need:
            continue
        pts.append(cand)
        here = cand
    if not pts:
        raise ValueError("no clear route segment from the start")
    return np.asarray(pts)


def route_command(robot: Pose2D, waypoint: FloatArray, stamp_s: float, cfg: RouteConfig) -> Twist2D:
    """Base-frame command towards ``waypoint`` ``(2,)`` at cruise speed (slowing within 0.5 m), yaw swinging."""
    d = waypoint - np.array([robot.x_m, robot.y_m])
    dist = float(np.hypot(*d))
    speed = min(cfg.speed_mps, dist)
    v = d * (speed / max(dist, 1e-9))
    c, s = math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)
    wz = cfg.yaw_rate_amplitude_radps * math.sin(2.0 * math.pi * stamp_s / cfg.yaw_period_s)
    return Twist2D(c * v[0] + s * v[1], -s * v[0] + c * v[1], wz)


def _free_offset(grid: OccupancyGrid, pose: Pose2D, distance_m: float, yaw_rad: float) -> Pose2D:
    """``pose`` moved ``distance_m`` in the first of 8 directions that lands on a free cell, turned ``yaw_rad``."""
    for k in range(8):
        a = math.pi / 4 + k * math.pi / 4
        cand = Pose2D(pose.x_m + distance_m * math.cos(a), pose.y_m + distance_m * math.sin(a), pose.yaw_rad + yaw_rad)
        if bool(grid.is_free(np.array([[cand.x_m, cand.y_m]]))[0]):
            return Pose2D(cand.x_m, cand.y_m, wrap_angle(cand.yaw_rad))
    return Pose2D(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad + yaw_rad))


def run_episode(
    scenario: Scenario,
    seed: int,
    duration_s: float,
    initial_offset_m: float,
    initial_offset_yaw_rad: float,
    init_std: tuple[float, float] | None,
    mcl_cfg: MclConfig,
    route_cfg: RouteConfig,
) -> dict[str, Any]:
    """One driven episode; per-step errors of the filter and of odometry, and update timings."""
    from attendant.sim import SimEnv

    env = SimEnv(scenario)
    obs = env.reset(seed)
    truth = env.truth()
    route = waypoint_route(scenario.grid, truth.robot, 40, route_cfg, np.random.default_rng([seed, 1]))
    mcl = MonteCarloLocalizer(scenario.grid, mcl_cfg, np.random.default_rng([seed, 2]))
    guess = _free_offset(scenario.grid, truth.robot, initial_offset_m, initial_offset_yaw_rad)
    if init_std is None:
        mcl.initialize(guess)
    else:
        mcl.initialize(guess, init_std[0], init_std[1])
    odom0 = obs.odometry.pose
    start = truth.robot
    stamps, err_xy, err_yaw, odo_xy, odo_yaw, particles = [], [], [], [], [], []
    update_ms: list[float] = []
    update_cpu_ms: list[float] = []
    wp = 0
    for _ in range(round(duration_s / env.dt_s)):
        t0, c0 = time.perf_counter(), time.thread_time()
        est = mcl.update(obs.odometry, obs.scans)
        if est.updated:
            update_ms.append(1e3 * (time.perf_counter() - t0))
            update_cpu_ms.append(1e3 * (time.thread_time() - c0))
        robot = truth.robot
        dead = start.compose(odom0.inverse().compose(obs.odometry.pose))
        stamps.append(obs.stamp_s)
        err_xy.append(math.hypot(est.pose.x_m - robot.x_m, est.pose.y_m - robot.y_m))
        err_yaw.append(abs(wrap_angle(est.pose.yaw_rad - robot.yaw_rad)))
        odo_xy.append(math.hypot(dead.x_m - robot.x_m, dead.y_m - robot.y_m))
        odo_yaw.append(abs(wrap_angle(dead.yaw_rad - robot.yaw_rad)))
        particles.append(est.num_particles)
        if math.hypot(route[wp, 0] - robot.x_m, route[wp, 1] - robot.y_m) < route_cfg.waypoint_tolerance_m:
            wp = (wp + 1) % route.shape[0]
        obs, truth = env.step(route_command(robot, route[wp], obs.stamp_s, route_cfg))
    return {
        "stamp_s": np.asarray(stamps),
        "err_xy_m": np.asarray(err_xy),
        "err_yaw_rad": np.asarray(err_yaw),
        "odom_err_xy_m": np.asarray(odo_xy),
        "odom_err_yaw_rad": np.asarray(odo_yaw),
        "update_ms": np.asarray(update_ms),
        "update_cpu_ms": np.asarray(update_cpu_ms),
        "particles": np.asarray(particles),
    }


def converged_time(stamps: FloatArray, err_xy: FloatArray, err_yaw: FloatArray) -> float | None:
    """First stamp (s) after which the error stays within 0.10 m and 3 deg to the end; None if never."""
    bad = (err_xy > CONVERGED_XY_M) | (err_yaw > CONVERGED_YAW_RAD)
    if bad[-1]:
        return None
    idx = np.flatnonzero(bad)
    return float(stamps[0]) if idx.size == 0 else float(stamps[idx[-1] + 1])


def evaluate_localization(scenario: Scenario, seed: int, duration_s: float, mcl_cfg: MclConfig) -> dict[str, Any]:
    """The figures of ``attendant eval localization`` (JSON-ready)."""
    route = RouteConfig()
    track = run_episode(scenario, seed, duration_s, 0.0, 0.0, (0.05, 0.02), mcl_cfg, route)
    lost = run_episode(scenario, seed, duration_s, 1.0, math.radians(30.0), None, mcl_cfg, route)
    sure = run_episode(scenario, seed, duration_s, 1.0, math.radians(30.0), (0.05, 0.02), mcl_cfg, route)

    def rmse(values: FloatArray) -> float:
        return float(np.sqrt(np.mean(values**2)))

    upd = np.concatenate([track["update_ms"], lost["update_ms"]])
    cpu = np.concatenate([track["update_cpu_ms"], lost["update_cpu_ms"]])
    return {
        "scenario": scenario.name,
        "seed": seed,
        "duration_s": duration_s,
        "rmse_xy_m": rmse(track["err_xy_m"]),
        "rmse_yaw_deg": math.degrees(rmse(track["err_yaw_rad"])),
        "max_err_xy_m": float(track["err_xy_m"].max()),
        "odometry_rmse_xy_m": rmse(track["odom_err_xy_m"]),
        "odometry_rmse_yaw_deg": math.degrees(rmse(track["odom_err_yaw_rad"])),
        "update_ms_median": float(np.median(upd)),
        "update_ms_p95": float(np.percentile(upd, 95)),
        "update_cpu_ms_median": float(np.median(cpu)),
        "updates": int(upd.size),
        "particles_median": float(np.median(track["particles"])),
        "converged_s": converged_time(lost["stamp_s"], lost["err_xy_m"], lost["err_yaw_rad"]),
        "initial_error": {"xy_m": 1.0, "yaw_deg": 30.0},
        "recovery_final_err_xy_m": float(lost["err_xy_m"][-1]),
        "recovery_rmse_xy_m_after_5s": rmse(lost["err_xy_m"][lost["stamp_s"] >= 5.0]),
        "converged_confident_s": converged_time(sure["stamp_s"], sure["err_xy_m"], sure["err_yaw_rad"]),
    }
