"""The speed of the behaviours (``attendant bench behaviour``): the waiting position and the follower.

The waiting position is timed in a 10 m x 10 m room at 5 cm with a wall stub (so that the
8 m x 8 m candidate area lies inside it), a chair with the target seated and one
bystander: with the robot in sight of the chair, and behind the wall stub (the nearest
near-tie is out of sight, so path lengths come from fast marching); then on each shipped
scenario whose target ends seated. The follower is timed on a steadily walking target.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.behaviour.follow import FollowConfig, Follower, FollowerState
from attendant.behaviour.waiting_position import WaitingConfig, WaitingPositionPlanner
from attendant.types import Pose2D, Track
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OCCUPIED, OccupancyGrid
from attendant.world.scenario import load_scenario, shipped_scenarios

RESOLUTION_M = 0.05
"""Cell size of the bench room (m)."""
FOLLOW_DT_S = 0.025
"""Time between the follower's timed steps (s): the attendant's 40 Hz cycle."""


@dataclass(frozen=True, eq=False)
class BenchRoom:
    """The bench's room: the map, the chair, the target seated on it and the bystander (map frame)."""

    grid: OccupancyGrid
    chair: Seat
    target: Pose2D
    bystander: Pose2D


def bench_room() -> BenchRoom:
    """The 10 m x 10 m room at :data:`RESOLUTION_M` with walls, a wall stub, a chair and a bystander."""
    data = np.zeros((200, 200), dtype=np.int8)
    data[:4, :] = data[-4:, :] = data[:, :4] = data[:, -4:] = OCCUPIED
    data[130:136, 40:160] = OCCUPIED
    chair = Seat("chair", SeatKind.CHAIR, Pose2D(5.0, 5.0, -math.pi / 2), backrest_height_m=0.85)
    return BenchRoom(OccupancyGrid(data, RESOLUTION_M), chair, chair.sitting_pose(), Pose2D(4.2, 4.2, 0.0))


def _timed(
    planner: WaitingPositionPlanner,
    repeats: int,
    robot: Pose2D,
    others: list[Pose2D],
    grid: OccupancyGrid,
    seats: list[Seat],
    target: Pose2D,
) -> tuple[list[float], list[float]]:
    """Wall-clock and process-CPU milliseconds of ``repeats`` solves."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        planner.solve(grid, seats, target, others, robot)
        wall.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    return wall, cpu


def behaviour_bench(repeats: int) -> dict[str, Any]:
    """Time ``repeats`` waiting-position solves per case and ``repeats`` follower steps (JSON-ready figures).

    The figures: the candidate area (m) and its resolution (m) and cells; the median and
    95th percentile wall time (ms) and the median CPU time (ms) of a solve in sight of the
    chair and from behind the wall stub; the median (ms) per shipped scenario; the follower's
    median step (us); the 1-minute load average, the larger of before and after.
    """
    cfg = WaitingConfig()
    planner = WaitingPositionPlanner(cfg)
    room = bench_room()
    grid = room.grid
    grid.distance_m  # noqa: B018  (the map's distance transform, computed once per map, not per solve)
    load_before = os.getloadavg()[0]
    main, main_cpu = _timed(planner, repeats, Pose2D(6.5, 2.5, 0.0), [room.bystander], grid, [room.chair], room.target)
    occluded, occluded_cpu = _timed(
        planner, repeats, Pose2D(5.0, 7.5, 0.0), [room.bystander], grid, [room.chair], room.target
    )
    per_scenario: dict[str, float] = {}
    for path in shipped_scenarios():
        sc = load_scenario(path)
        pose = sc.final_target_pose()
        if pose is None:
            continue
        sc.grid.distance_m  # noqa: B018
        others = [p.start for p in sc.others if p.pedestrian is None]
        ts, _ = _timed(planner, repeats, sc.robot_start, others, sc.grid, list(sc.seats), pose)
        per_scenario[sc.name] = round(float(np.median(ts)), 2)

    follower = Follower(FollowConfig())
    track = Track(1, 0.0, "map", 5.0, 3.0, 1.0, 0.2, 0.2, np.eye(5))
    follow_times = []
    state = FollowerState()
    for k in range(repeats):
        t0 = time.perf_counter()
        step = follower.step(state, track, Pose2D(3.5, 2.8, 0.0), k * FOLLOW_DT_S, grid)
        follow_times.append((time.perf_counter() - t0) * 1e6)
        state = step.state
    return {
        "area_m": cfg.area_size_m,
        "resolution_m": RESOLUTION_M,
        "cells": int((cfg.area_size_m / RESOLUTION_M) ** 2),
        "repeats": repeats,
        "waiting_position_ms_median": round(float(np.median(main)), 3),
        "waiting_position_ms_p95": round(float(np.percentile(main, 95)), 3),
        "waiting_position_cpu_ms_median": round(float(np.median(main_cpu)), 3),
        "waiting_position_occluded_ms_median": round(float(np.median(occluded)), 3),
        "waiting_position_occluded_ms_p95": round(float(np.percentile(occluded, 95)), 3),
        "waiting_position_occluded_cpu_ms_median": round(float(np.median(occluded_cpu)), 3),
        "shipped_scenarios_ms_median": per_scenario,
        "follower_step_us_median": round(float(np.median(follow_times)), 1),
        "load_average_1min": round(max(load_before, os.getloadavg()[0]), 2),
    }
