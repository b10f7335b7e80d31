"""Commands of the attending behaviours: ``waiting-position``, ``follow-demo``, ``bench behaviour``."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.cli import Command, emit
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.behaviour.waiting_position import WaitingPosition
    from attendant.types import Pose2D
    from attendant.world.scenario import Scenario


def _add_waiting(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenario",
        nargs="+",
        help="scenario YAML (or a shipped name such as scenario2) whose target ends seated; several give "
        "an overview figure",
    )
    parser.add_argument(
        "--plot",
        type=Path,
        help="write a PNG: the score maps (paper's Fig. 6) for one scenario, an overview (Fig. 9) for several",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _load(name: str) -> Scenario:
    from attendant.world.scenario import load_scenario, resolve_scenario

    return load_scenario(resolve_scenario(name))


def _plot_path(path: Path | None) -> None:
    """Reject an unusable ``--plot`` path before any work is done (a user error, exit 2)."""
    if path is None:
        return
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise AttendantError(f"--plot {path}: the file name must end in .png, .pdf or .svg")
    if not path.parent.is_dir():
        raise AttendantError(f"--plot {path}: folder {path.parent} does not exist")


def _solve_scenario(name: str) -> tuple[Scenario, Pose2D, list[Pose2D], WaitingPosition, dict[str, Any]]:
    """Load a scenario and solve its waiting position; return the scene, the result and the figures."""
    from attendant.behaviour.waiting_position import WaitingPositionPlanner, bearing_from_front_rad

    scenario = _load(name)
    target = scenario.final_target_pose()
    if target is None:
        raise AttendantError(
            f"{scenario.source}: field 'target.script': the target does not end seated (no final 'sit'), "
            "so there is no waiting position to compute"
        )
    others = [p.start for p in scenario.others if p.pedestrian is None]
    skipped = [p.person_id for p in scenario.others if p.pedestrian is not None]
    if skipped:
        print(f"attendant: ignoring replayed pedestrians without a start pose: {', '.join(skipped)}", file=sys.stderr)
    scenario.grid.distance_m  # noqa: B018  (the map's distance transform, computed once per map)
    planner = WaitingPositionPlanner()
    times_ms = []
    for _ in range(6):  # the first call in a process also pays one-time set-up; report both
        t0 = time.perf_counter()
        result = planner.solve(scenario.grid, scenario.seats, target, others, scenario.robot_start)
        times_ms.append((time.perf_counter() - t0) * 1e3)
    compute_ms = sorted(times_ms[1:])[len(times_ms[1:]) // 2]
    x, y = result.pose.x_m, result.pose.y_m
    d_others = [math.hypot(x - p.x_m, y - p.y_m) for p in others]
    at: dict[str, float | None] = {"f_ob": None, "f_pos": None, "f_sd": None}
    candidates = 0
    if result.maps is not None:
        candidates = int(result.maps.candidates.sum())
        if result.found:
            x0, _, y0, _ = result.maps.extent_m
            res = scenario.grid.resolution_m
            ix, iy = math.floor((x - x0) / res), math.floor((y - y0) / res)
            for key in at:
                at[key] = round(float(getattr(result.maps, key)[iy, ix]), 4)
    out: dict[str, Any] = {
        "scenario": scenario.name,
        # the seated person as the scenario places them: the hips on the seat (the running
        # attendant searches around the tracked legs, about 0.45 m further in front)
        "target_x_m": round(target.x_m, 3),
        "target_y_m": round(target.y_m, 3),
        "target_reference": "hips on the seat",
        "found": result.found,
        "x_m": round(x, 3),
        "y_m": round(y, 3),
        "yaw_deg": round(math.degrees(result.pose.yaw_rad), 1),
        "score": round(result.score, 4),
        **at,
        "distance_to_target_m": round(result.pose.distance_to(target), 3),
        "bearing_from_target_front_deg": round(math.degrees(bearing_from_front_rad(target, x, y)), 1),
        "min_distance_to_others_m": round(min(d_others), 3) if d_others else None,
        "compute_ms": round(compute_ms, 2),
        "first_call_ms": round(times_ms[0], 2),
        "candidates": candidates,
        "reason": result.reason,
    }
    if not result.found:
        print(f"attendant: {scenario.name}: {result.reason}", file=sys.stderr)
    return scenario, target, others, result, out


def _run_waiting(args: argparse.Namespace) -> int:
    _plot_path(args.plot)
    solved = [_solve_scenario(name) for name in args.scenario]
    outs = [item[-1] for item in solved]
    out: dict[str, Any] = outs[0] if len(outs) == 1 else {"scenarios": outs}
    if args.plot is not None:
        from attendant.viz.score_maps import WaitingScene, plot_score_maps, plot_waiting_overview

        scenes = [
            WaitingScene(sc.name, sc.grid, tuple(sc.seats), target, tuple(others), sc.robot_start, result)
            for sc, target, others, result, _ in solved
        ]
        if len(scenes) == 1:
            one = scenes[0]
            plot_score_maps(
                args.plot,
                one.result,
                one.grid,
                one.seats,
                one.target,
                one.others,
                one.robot,
                title=f"{one.name}: waiting position",
            )
        else:
            plot_waiting_overview(args.plot, scenes)
        out["plot"] = str(args.plot)
    if len(outs) > 1 and not args.json:
        for o in outs:
            emit(o, False)
            print()
        if args.plot is not None:
            print(f"plot: {args.plot}")
        return 0
    emit(out, args.json)
    return 0


def _add_follow(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML (or a shipped name) whose target walks first")
    parser.add_argument("--plot", type=Path, help="write the follow destinations (paper's Fig. 5 style) to this PNG")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--dwell-s", type=float, default=3.0, help="seconds the target stands still at the end")


def _run_follow(args: argparse.Namespace) -> int:
    import numpy as np

    from attendant.behaviour.follow import FollowConfig, Follower
    from attendant.behaviour.rollout import follow_rollout, walk_positions
    from attendant.world.scenario import Walk

    _plot_path(args.plot)
    if not (math.isfinite(args.dwell_s) and args.dwell_s >= 0):
        raise AttendantError(f"--dwell-s must be a finite number >= 0, got {args.dwell_s}")
    scenario = _load(args.scenario)
    spec = scenario.target
    waypoints = [(spec.start.x_m, spec.start.y_m)]
    speed = spec.speed_mps if spec.speed_mps is not None else 1.0
    for action in spec.script:
        if not isinstance(action, Walk):
            break
        waypoints.extend(action.waypoints_xy_m)
        if action.speed_mps is not None:
            speed = action.speed_mps
    if len(waypoints) < 2:
        raise AttendantError(
            f"{scenario.source}: field 'target.script': the target's script does not start with a walk"
        )
    dt_s = 0.025
    cfg = FollowConfig()
    walk = walk_positions(np.array(waypoints), speed, dt_s, args.dwell_s)
    t0 = time.perf_counter()
    trace = follow_rollout(Follower(cfg), walk, scenario.robot_start, dt_s, grid=scenario.grid)
    step_us = (time.perf_counter() - t0) / len(walk) * 1e6
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    walking = np.r_[False, np.hypot(*np.diff(trace.target_xy_m, axis=0).T) > 1e-9]
    goals = trace.goal_xy_m
    jumps = np.hypot(*np.diff(goals, axis=0).T)
    jumps = jumps[np.isfinite(jumps)]
    settle = walking & (trace.stamps_s > 3.0)
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "steps": len(walk),
        "walk_speed_mps": speed,
        "median_distance_walking_m": round(float(np.median(gap[settle])), 3) if settle.any() else None,
        "min_distance_m": round(float(gap.min()), 3),
        "final_distance_m": round(float(gap[-1]), 3),
        "holding_fraction": round(float(trace.holding.mean()), 3),
        "holding_at_end": bool(trace.holding[-1]),
        "max_goal_step_m": round(float(jumps.max()), 3) if jumps.size else None,
        "follower_step_us": round(step_us, 1),
    }
    if args.plot is not None:
        from attendant.viz.score_maps import plot_follow

        ahead = np.flatnonzero(settle & ~trace.holding)
        snapshot = int(ahead[len(ahead) // 2]) if ahead.size else len(walk) // 2
        plot_follow(args.plot, trace, cfg, snapshot, scenario.grid, scenario.seats, title=f"{scenario.name}: following")
        out["plot"] = str(args.plot)
    emit(out, args.json)
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--repeats", type=int, default=200, help="solves per case (default 200)")


def _run_bench(args: argparse.Namespace) -> int:
    import numpy as np

    from attendant.behaviour.follow import FollowConfig, Follower, FollowerState
    from attendant.behaviour.waiting_position import WaitingConfig, WaitingPositionPlanner
    from attendant.types import Pose2D, Track
    from attendant.world.furniture import Seat, SeatKind
    from attendant.world.grid import OCCUPIED, OccupancyGrid
    from attendant.world.scenario import shipped_scenarios

    if args.repeats < 1:
        raise AttendantError(f"--repeats must be >= 1, got {args.repeats}")
    cfg = WaitingConfig()
    planner = WaitingPositionPlanner(cfg)
    res = 0.05
    # A 10 m x 10 m room at 5 cm with a wall stub, so the 8 m x 8 m candidate area lies inside it.
    data = np.zeros((200, 200), dtype=np.int8)
    data[:4, :] = data[-4:, :] = data[:, :4] = data[:, -4:] = OCCUPIED
    data[130:136, 40:160] = OCCUPIED
    grid = OccupancyGrid(data, res)
    chair = Seat("chair", SeatKind.CHAIR, Pose2D(5.0, 5.0, -math.pi / 2), backrest_height_m=0.85)
    target = chair.sitting_pose()
    bystander = Pose2D(4.2, 4.2, 0.0)
    grid.distance_m  # noqa: B018  (the map's distance transform, computed once per map, not per solve)

    def timed(
        robot: Pose2D, others: list[Pose2D], g: OccupancyGrid, seats: list[Seat], t: Pose2D
    ) -> tuple[list[float], list[float]]:
        """Wall-clock and process-CPU milliseconds of ``args.repeats`` solves."""
        wall, cpu = [], []
        for _ in range(args.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            planner.solve(g, seats, t, others, robot)
            wall.append((time.perf_counter() - t0) * 1e3)
            cpu.append((time.process_time() - c0) * 1e3)
        return wall, cpu

    load_before = os.getloadavg()[0]
    main, main_cpu = timed(Pose2D(6.5, 2.5, 0.0), [bystander], grid, [chair], target)
    # The robot behind the wall stub: the nearest near-tie is out of sight, so path lengths come
    # from fast marching.
    occluded, occluded_cpu = timed(Pose2D(5.0, 7.5, 0.0), [bystander], grid, [chair], target)
    per_scenario: dict[str, float] = {}
    for path in shipped_scenarios():
        sc = _load(str(path))
        pose = sc.final_target_pose()
        if pose is None:
            continue
        sc.grid.distance_m  # noqa: B018
        others = [p.start for p in sc.others if p.pedestrian is None]
        ts, _ = timed(sc.robot_start, others, sc.grid, list(sc.seats), pose)
        per_scenario[sc.name] = round(float(np.median(ts)), 2)

    follower = Follower(FollowConfig())
    track = Track(1, 0.0, "map", 5.0, 3.0, 1.0, 0.2, 0.2, np.eye(5))
    follow_times = []
    state = FollowerState()
    for k in range(args.repeats):
        t0 = time.perf_counter()
        step = follower.step(state, track, Pose2D(3.5, 2.8, 0.0), k * 0.025, grid)
        follow_times.append((time.perf_counter() - t0) * 1e6)
        state = step.state
    out = {
        "area_m": cfg.area_size_m,
        "resolution_m": res,
        "cells": int((cfg.area_size_m / res) ** 2),
        "repeats": args.repeats,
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
    emit(out, args.json)
    return 0


COMMANDS = [
    Command(
        path=("waiting-position",),
        help="the waiting position beside the scenario's seated target, placed at the hips on the seat "
        "(paper's Eq. 1-4; the running attendant searches around the tracked legs, about 0.45 m in front)",
        add_arguments=_add_waiting,
        run=_run_waiting,
    ),
    Command(
        path=("follow-demo",),
        help="follow the scenario target's scripted walk with an ideal robot (paper's Fig. 5)",
        add_arguments=_add_follow,
        run=_run_follow,
    ),
    Command(
        path=("bench", "behaviour"),
        help="time the waiting position (8 m x 8 m at 5 cm) and the follower",
        add_arguments=_add_bench,
        run=_run_bench,
    ),
]
