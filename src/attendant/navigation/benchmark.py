"""Planning benchmark: seeded problems on the shipped map (and variants), our planner vs OMPL's RRT*.

Problems: start, goal and 0-3 people (standing, or walking at constant velocity)
on the corridor map, the corridor with the scenarios' seats drawn in, and the
corridor with seeded box clutter. Our planner plans cold, then replans
``replans`` times while the robot moves 0.2 s along each plan (warm starts). RRT*
(OMPL) plans each problem cold with a fixed CPU-time budget, the same map/people
validity checker (people at their current position: a geometric planner has no
time axis) and its path is timed by the same pure-pursuit rollout under the same
limits (or, where pursuit would cut a corner into an obstacle, stop-and-go along the
exact polyline). Every trajectory of either planner is then judged by the same (x, y, t)
checker against the map and the people predicted at constant velocity.

RRT* runs twice: with the fixed budget, and with *the same budget* as ours, i.e. on each
problem exactly the CPU time our cold plan took there.

Figures: success rate (a valid trajectory returned), planning time, path length
over the *arrival-time optimum* (the steepest-descent path of the full-resolution
clearance-weighted arrival-time field from the same start, which ignores people),
the trajectory's duration (start at rest to rest at the goal, under the same limits),
and the smallest footprint-to-obstacle and footprint-to-person gaps; and, problem by
problem, the cold plans of both compared where both succeeded.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.navigation.arrival_field import ArrivalField, ArrivalFieldConfig, arrival_time_field
from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.navigation.errors import PlanningError
from attendant.navigation.planner import KinodynamicPlanner, PlannerConfig, pursuit_timing
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray, Pose2D, Twist2D
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import load_scenario, shipped_scenarios


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """One benchmark problem: robot at rest at ``start``, go to ``goal`` among ``people``."""

    map_name: str
    grid: OccupancyGrid
    start: Pose2D
    goal: Pose2D
    people: tuple[PredictedPerson, ...]


def benchmark_maps(rng: np.random.Generator) -> list[tuple[str, OccupancyGrid]]:
    """The corridor, the corridor with every shipped scenario's seats, and a seeded cluttered corridor."""
    scenarios = [load_scenario(p) for p in shipped_scenarios()]
    base = scenarios[0].grid
    cells = base.cell_to_world(np.argwhere(np.ones(base.data.shape, dtype=bool))[:, ::-1])
    seats_mask = np.zeros(base.data.shape, dtype=bool)
    for sc in scenarios:
        for seat in sc.seats:
            seats_mask |= seat.contains(cells).reshape(base.data.shape)
    clutter = np.zeros(base.data.shape, dtype=bool)
    x0, x1, y0, y1 = base.extent_m
    for _ in range(7):
        w, h = rng.uniform(0.3, 0.9, 2)
        cx = rng.uniform(x0 + 2.5, x1 - 2.5)
        cy = rng.uniform(y0 + 1.2, y1 - 1.2)
        clutter |= ((np.abs(cells[:, 0] - cx) <= w / 2) & (np.abs(cells[:, 1] - cy) <= h / 2)).reshape(base.data.shape)
    return [
        ("corridor", base),
        ("corridor_seats", base.with_occupied(seats_mask)),
        ("corridor_clutter", base.with_occupied(clutter)),
    ]


def make_problems(
    maps: Sequence[tuple[str, OccupancyGrid]], per_map: int, cfg: PlannerConfig, rng: np.random.Generator
) -> list[PlanningProblem]:
    """``per_map`` seeded problems on each map.

    Start and goal have 0.5 m clearance, are 4 m or more apart and connected in
    the arrival-time field, also with the standing people drawn in; people start 1.5 m
    or more from the start, 1.2 m from the goal, and do not come within 1.5 m of the
    start in the first 2 s.
    """
    problems: list[PlanningProblem] = []
    for name, grid in maps:
        free = grid.cell_to_world(np.argwhere(grid.distance_m >= 0.5)[:, ::-1])
        made = 0
        while made < per_map:
            s, g = free[rng.integers(free.shape[0], size=2)]
            if float(np.hypot(*(s - g))) < 4.0:
                continue
            field = arrival_time_field(grid, g, cfg.field_config())
            if not np.isfinite(field.time_at(s[None, :])[0]):
                continue
            people: list[PredictedPerson] = []
            for _ in range(int(rng.integers(0, 4))):
                p = free[rng.integers(free.shape[0])]
                if rng.random() < 0.25:
                    v = np.zeros(2)
                else:
                    heading = rng.choice([0.0, math.pi]) + rng.normal(0.0, 0.4)
                    v = rng.uniform(0.5, 1.3) * np.array([math.cos(heading), math.sin(heading)])
                ts = np.linspace(0.0, 2.0, 9)[:, None]
                track = p[None, :] + ts * v[None, :]
                if np.hypot(*(p - g)) < 1.2 or np.min(np.hypot(*(track - s).T)) < 1.5:
                    continue
                people.append(PredictedPerson(float(p[0]), float(p[1]), float(v[0]), float(v[1]), 0.30))
            if not _passable_with_standing(grid, s, g, people, cfg):
                continue
            problems.append(
                PlanningProblem(
                    name,
                    grid,
                    Pose2D(float(s[0]), float(s[1]), float(rng.uniform(-math.pi, math.pi))),
                    Pose2D(float(g[0]), float(g[1]), 0.0),
                    tuple(people),
                )
            )
            made += 1
    return problems


def _passable_with_standing(
    grid: OccupancyGrid, start: FloatArray, goal: FloatArray, people: Sequence[PredictedPerson], cfg: PlannerConfig
) -> bool:
    """Whether the goal stays reachable with the standing people drawn into the map (else the problem is unfair)."""
    standing = [p for p in people if math.hypot(p.vx_mps, p.vy_mps) <= cfg.static_person_speed_mps]
    if not standing:
        return True
    cells = grid.cell_to_world(np.argwhere(np.ones(grid.data.shape, dtype=bool))[:, ::-1])
    mask = np.zeros(cells.shape[0], dtype=bool)
    for p in standing:
        mask |= np.hypot(cells[:, 0] - p.x_m, cells[:, 1] - p.y_m) <= p.radius_m + cfg.person_margin_m
    fc = cfg.field_config()
    full = ArrivalFieldConfig(fc.max_speed_mps, fc.robot_radius_m, fc.safe_clearance_m, fc.min_speed_fraction, 2, 1)
    field = arrival_time_field(grid.with_occupied(mask.reshape(grid.data.shape)), goal, full)
    return bool(np.isfinite(field.time_at(start[None, :])[0]))


@dataclass(frozen=True)
class TrajectoryScore:
    """How one trajectory fares under the common checker.

    Attributes:
        valid: collision-free in (x, y, t) and ends at rest within tolerance of the goal.
        length_m: path length (m).
        duration_s: time from the start to the end of the trajectory, at rest at the goal (s).
        map_gap_m: smallest gap between the footprint and a blocked cell's surface (m).
        people_gap_m: smallest gap between the footprint and a person's disc (m), inf without people.
    """

    valid: bool
    length_m: float
    duration_s: float
    map_gap_m: float
    people_gap_m: float


def score_trajectory(traj: Trajectory, goal: Pose2D, checker: CollisionChecker, cfg: PlannerConfig) -> TrajectoryScore:
    """Judge ``traj`` against ``checker`` (map and people in (x, y, t)) and the goal tolerance."""
    pts = traj.positions
    ok = bool(np.all(checker.valid(pts[1:], traj.t_s[1:])))
    end_ok = (
        float(np.hypot(pts[-1, 0] - goal.x_m, pts[-1, 1] - goal.y_m)) <= cfg.goal_tolerance_m + 1e-9
        and float(np.hypot(traj.vx_mps[-1], traj.vy_mps[-1])) <= cfg.goal_speed_mps + 1e-9
    )
    map_gap = float(checker.map_clearance(pts).min()) - 0.5 * checker.grid.resolution_m - checker.robot_radius_m
    pos, vel, rad = checker.people_pos, checker.people_vel, checker.people_radius
    people_gap = math.inf
    if pos.shape[0]:
        t = traj.t_s[:, None]
        inside = t <= checker.people_horizon[None, :]
        d = np.hypot(pts[:, 0, None] - (pos[:, 0] + vel[:, 0] * t), pts[:, 1, None] - (pos[:, 1] + vel[:, 1] * t))
        gaps = (d - rad[None, :] - checker.robot_radius_m)[inside]
        people_gap = float(gaps.min()) if gaps.size else math.inf
    return TrajectoryScore(ok and end_ok, traj.length_m, traj.duration_s, map_gap, people_gap)


def optimum_length(field: ArrivalField, start: Pose2D, tolerance_m: float) -> float:
    """Length (m) of the steepest-descent path of ``field`` from ``start`` (the arrival-time optimum)."""
    path = field.descent_path(np.array([start.x_m, start.y_m]), 0.5 * field.resolution_m, tolerance_m)
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T)))


def pursue_timing(
    start: Pose2D, polyline: FloatArray, cfg: PlannerConfig, max_time_s: float, lookahead_m: float
) -> Trajectory | None:
    """Time a geometric path ``(M, 2)`` from rest by the planner's pure-pursuit rollout, or None if it stalls."""
    return pursuit_timing(cfg, np.array([start.x_m, start.y_m]), np.zeros(2), polyline, max_time_s, lookahead_m)


def stop_and_go_timing(polyline: FloatArray, cfg: PlannerConfig) -> Trajectory:
    """Time a geometric path ``(M, 2)`` exactly: each segment from rest to rest, trapezoidal speed.

    The robot stays on the polyline (no corner is cut) within the speed and
    acceleration limits; samples every ``integration_step_s`` plus each vertex.
    """
    a, vmax, dt = cfg.max_accel_mps2, cfg.max_speed_mps, cfg.integration_step_s
    ts, xs, ys, vxs, vys = [0.0], [float(polyline[0, 0])], [float(polyline[0, 1])], [0.0], [0.0]
    t0 = 0.0
    for p, q in itertools.pairwise(polyline):
        length = float(np.hypot(*(q - p)))
        if length < 1e-9:
            continue
        u = (q - p) / length
        peak = min(vmax, math.sqrt(a * length))
        t_acc = peak / a
        t_cruise = (length - peak * t_acc) / peak
        total = 2 * t_acc + t_cruise
        times = np.append(np.arange(dt, total, dt), total)
        acc = np.minimum(times, t_acc)
        dec = np.clip(times - t_acc - t_cruise, 0.0, t_acc)
        dist = 0.5 * a * acc**2 + peak * np.clip(times - t_acc, 0.0, t_cruise) + peak * dec - 0.5 * a * dec**2
        speed = np.where(times < t_acc, a * times, np.where(times < t_acc + t_cruise, peak, peak - a * dec))
        speed[-1] = 0.0
        ts.extend((t0 + times).tolist())
        xs.extend((p[0] + u[0] * dist).tolist())
        ys.extend((p[1] + u[1] * dist).tolist())
        vxs.extend((u[0] * speed).tolist())
        vys.extend((u[1] * speed).tolist())
        t0 += total
    return Trajectory(np.asarray(ts), np.asarray(xs), np.asarray(ys), np.asarray(vxs), np.asarray(vys))


def time_polyline(
    start: Pose2D, polyline: FloatArray, checker: CollisionChecker, cfg: PlannerConfig, max_time_s: float
) -> Trajectory | None:
    """The fastest of several timings of a geometric path that the checker accepts.

    Pure pursuit with the planner's lookahead and with 0.2 m (both may cut corners),
    then stop-and-go along the exact polyline; the first valid one in that order, else
    the last one tried (so that its failure is scored), or None if none reaches the goal.
    """
    tried: Trajectory | None = None
    for lookahead in (cfg.lookahead_m, 0.2):
        traj = pursue_timing(start, polyline, cfg, max_time_s, lookahead)
        if traj is not None:
            tried = traj
            if bool(np.all(checker.valid(traj.positions[1:], traj.t_s[1:]))):
                return traj
    exact = stop_and_go_timing(polyline, cfg)
    return exact if bool(np.all(checker.map_clearance(exact.positions) >= checker.map_clearance_m)) else tried


def _summary(
    successes: list[bool],
    times_ms: list[float],
    cpu_ms: list[float],
    ratios: list[float],
    map_gaps: list[float],
    people_gaps: list[float],
) -> dict[str, Any]:
    def stat(values: list[float], q: float) -> float | None:
        return float(np.percentile(values, q)) if values else None

    finite_people = [g for g in people_gaps if math.isfinite(g)]
    return {
        "plans": len(successes),
        "success_rate": float(np.mean(successes)) if successes else None,
        "plan_ms_median": stat(times_ms, 50),
        "plan_ms_p95": stat(times_ms, 95),
        "plan_cpu_ms_median": stat(cpu_ms, 50),
        "plan_cpu_ms_p95": stat(cpu_ms, 95),
        "length_ratio_median": stat(ratios, 50),
        "length_ratio_p95": stat(ratios, 95),
        "min_clearance_m": min(map_gaps) if map_gaps else None,
        "min_people_gap_m": min(finite_people) if finite_people else None,
    }


def reference_field(problem: PlanningProblem, cfg: PlannerConfig) -> ArrivalField:
    """The full-resolution arrival-time field the optimum is measured on."""
    fc = cfg.field_config()
    full = ArrivalFieldConfig(fc.max_speed_mps, fc.robot_radius_m, fc.safe_clearance_m, fc.min_speed_fraction, 2, 1)
    return arrival_time_field(problem.grid, np.array([problem.goal.x_m, problem.goal.y_m]), full)


@dataclass(frozen=True)
class ColdResult:
    """One problem's cold plan: its length over the optimum and duration (None: failed), its CPU time (s)."""

    ratio: float | None
    duration_s: float | None
    cpu_s: float


def run_ours(
    problems: Sequence[PlanningProblem],
    cfg: PlannerConfig,
    seed: int,
    replans: int,
) -> tuple[dict[str, Any], list[ColdResult]]:
    """Our planner on every problem: one cold plan, then ``replans`` warm replans 0.2 s apart.

    Returns the summary and, per problem, the cold plan's :class:`ColdResult`.
    """
    successes: list[bool] = []
    times: list[float] = []
    cpu_times: list[float] = []
    cold_times: list[float] = []
    cold_ok: list[bool] = []
    cold_cpu: list[float] = []
    warm_cpu: list[float] = []
    cold: list[ColdResult] = []
    warm_times: list[float] = []
    ratios: list[float] = []
    map_gaps: list[float] = []
    people_gaps: list[float] = []
    sources: dict[str, int] = {}
    step_s = 0.2
    for i, prob in enumerate(problems):
        rng = np.random.default_rng([seed, i])
        planner = KinodynamicPlanner(cfg)
        ref = reference_field(prob, cfg)
        start, velocity = prob.start, Twist2D()
        people = list(prob.people)
        for k in range(replans + 1):
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                traj: Trajectory | None = planner.plan(start, velocity, prob.goal, prob.grid, people, rng)
            except PlanningError:
                traj = None
            ms = 1e3 * (time.perf_counter() - t0)
            cpu = 1e3 * (time.thread_time() - c0)
            cpu_times.append(cpu)
            (cold_cpu if k == 0 else warm_cpu).append(cpu)
            times.append(ms)
            (cold_times if k == 0 else warm_times).append(ms)
            if traj is None:
                successes.append(False)
                if k == 0:
                    cold_ok.append(False)
                    cold.append(ColdResult(None, None, cpu / 1e3))
                break
            if planner.last_stats is not None:
                sources[planner.last_stats.source] = sources.get(planner.last_stats.source, 0) + 1
            checker = planner.checker(prob.grid, people, cfg.robot_radius_m + cfg.map_margin_m)
            sc = score_trajectory(traj, prob.goal, checker, cfg)
            successes.append(sc.valid)
            ratio = sc.length_m / max(optimum_length(ref, start, cfg.goal_tolerance_m), 1e-6) if sc.valid else None
            if k == 0:
                cold_ok.append(sc.valid)
                cold.append(ColdResult(ratio, sc.duration_s if sc.valid else None, cpu / 1e3))
            if ratio is not None:
                ratios.append(ratio)
                map_gaps.append(sc.map_gap_m)
                people_gaps.append(sc.people_gap_m)
            if traj.duration_s <= step_s + cfg.integration_step_s:
                break
            p, v = traj.sample(step_s)
            yaw = start.yaw_rad
            c, s = math.cos(yaw), math.sin(yaw)
            start = Pose2D(float(p[0]), float(p[1]), yaw)
            velocity = Twist2D(c * v[0] + s * v[1], -s * v[0] + c * v[1], 0.0)
            people = [
                PredictedPerson(q.x_m + q.vx_mps * step_s, q.y_m + q.vy_mps * step_s, q.vx_mps, q.vy_mps, q.radius_m)
                for q in people
            ]
    out = _summary(successes, times, cpu_times, ratios, map_gaps, people_gaps)
    out["cold_plan_ms_median"] = float(np.median(cold_times)) if cold_times else None
    out["cold_plan_ms_p95"] = float(np.percentile(cold_times, 95)) if cold_times else None
    out["warm_plan_ms_median"] = float(np.median(warm_times)) if warm_times else None
    out["cold_plan_cpu_ms_median"] = float(np.median(cold_cpu)) if cold_cpu else None
    out["cold_plan_cpu_ms_p95"] = float(np.percentile(cold_cpu, 95)) if cold_cpu else None
    out["warm_plan_cpu_ms_median"] = float(np.median(warm_cpu)) if warm_cpu else None
    out["cold_success_rate"] = float(np.mean(cold_ok)) if cold_ok else None
    out["winning_candidate_counts"] = sources
    return out, cold


def run_rrtstar(
    problems: Sequence[PlanningProblem], cfg: PlannerConfig, budgets_s: Sequence[float], seed: int
) -> tuple[dict[str, Any], list[ColdResult]]:
    """OMPL's RRT* on every problem (cold), ``budgets_s[i]`` of CPU time for problem ``i``, and per-problem results.

    Without OMPL: ``{"available": False, "reason": ...}`` and no results.
    """
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as exc:
        return {"available": False, "reason": f"OMPL is not installed ({exc}); pip install ompl==2.0.1"}, []
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    successes: list[bool] = []
    times: list[float] = []
    cpu_times: list[float] = []
    ratios: list[float] = []
    map_gaps: list[float] = []
    people_gaps: list[float] = []
    per_problem: list[ColdResult] = []
    for prob, budget_s in zip(problems, budgets_s, strict=True):
        grid = prob.grid
        checker = CollisionChecker.build(
            grid,
            prob.people,
            cfg.robot_radius_m,
            cfg.robot_radius_m + cfg.map_margin_m,
            cfg.person_margin_m,
            cfg.prediction_horizon_s,
            cfg.static_person_speed_mps,
        )
        ref = reference_field(prob, cfg)
        x0, x1, y0, y1 = grid.extent_m
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, x0)
        bounds.setHigh(0, x1)
        bounds.setLow(1, y0)
        bounds.setHigh(1, y1)
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)

        def valid(state: Any, chk: CollisionChecker = checker) -> bool:
            return chk.valid_point(state[0], state[1], 0.0)

        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(grid.resolution_m / space.getMaximumExtent())
        start = space.allocState()
        start[0], start[1] = prob.start.x_m, prob.start.y_m
        goal = space.allocState()
        goal[0], goal[1] = prob.goal.x_m, prob.goal.y_m
        ss.setStartAndGoalStates(start, goal, cfg.goal_tolerance_m)
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        ss.setPlanner(og.RRTstar(si))
        t0, c0 = time.perf_counter(), time.thread_time()
        # The budget is CPU time of this thread (the machine may be shared), checked by OMPL
        # between iterations; wall-clock time is reported beside it.
        solved = ss.solve(ob.PlannerTerminationCondition(lambda c0=c0, b=budget_s: time.thread_time() - c0 >= b))
        exact = bool(solved) and ss.haveExactSolutionPath()
        traj = None
        if exact:
            path = ss.getSolutionPath()
            poly = np.array([[path.getState(j)[0], path.getState(j)[1]] for j in range(path.getStateCount())])
            length = float(np.sum(np.hypot(*np.diff(poly, axis=0).T)))
            traj = time_polyline(prob.start, poly, checker, cfg, 4.0 * length + 5.0)
        times.append(1e3 * (time.perf_counter() - t0))
        cpu_times.append(1e3 * (time.thread_time() - c0))
        if traj is None:
            successes.append(False)
            per_problem.append(ColdResult(None, None, cpu_times[-1] / 1e3))
            continue
        sc = score_trajectory(traj, prob.goal, checker, cfg)
        successes.append(sc.valid)
        per_problem.append(ColdResult(None, None, cpu_times[-1] / 1e3))
        if sc.valid:
            ratio = sc.length_m / max(optimum_length(ref, prob.start, cfg.goal_tolerance_m), 1e-6)
            per_problem[-1] = ColdResult(ratio, sc.duration_s, cpu_times[-1] / 1e3)
            ratios.append(ratio)
            map_gaps.append(sc.map_gap_m)
            people_gaps.append(sc.people_gap_m)
    out = _summary(successes, times, cpu_times, ratios, map_gaps, people_gaps)
    out["available"] = True
    out["budget_ms_median"] = 1e3 * float(np.median(budgets_s)) if len(budgets_s) else None
    return out, per_problem


def paired_comparison(ours: Sequence[ColdResult], theirs: Sequence[ColdResult]) -> dict[str, Any]:
    """Cold plans of both planners on the same problems: success, and length and duration where both succeeded."""
    both = [(a, b) for a, b in zip(ours, theirs, strict=True) if a.ratio is not None and b.ratio is not None]
    out: dict[str, Any] = {
        "problems": len(ours),
        "ours_success_rate": float(np.mean([a.ratio is not None for a in ours])) if ours else None,
        "rrtstar_success_rate": float(np.mean([b.ratio is not None for b in theirs])) if theirs else None,
        "both_succeeded": len(both),
    }
    if both:
        ratio = np.array([[a.ratio, b.ratio] for a, b in both], dtype=np.float64)
        dur = np.array([[a.duration_s, b.duration_s] for a, b in both], dtype=np.float64)
        out.update(
            {
                "ours_length_ratio_median": float(np.median(ratio[:, 0])),
                "rrtstar_length_ratio_median": float(np.median(ratio[:, 1])),
                "ours_length_ratio_mean": float(np.mean(ratio[:, 0])),
                "rrtstar_length_ratio_mean": float(np.mean(ratio[:, 1])),
                "ours_shorter_fraction": float(np.mean(ratio[:, 0] < ratio[:, 1])),
                "ours_duration_s_median": float(np.median(dur[:, 0])),
                "rrtstar_duration_s_median": float(np.median(dur[:, 1])),
                "duration_ratio_median": float(np.median(dur[:, 0] / dur[:, 1])),
                "ours_faster_fraction": float(np.mean(dur[:, 0] < dur[:, 1])),
                "rrtstar_faster_fraction": float(np.mean(dur[:, 1] < dur[:, 0])),
            }
        )
    return out


def run_planning_benchmark(per_map: int, seed: int, replans: int, budget_s: float, with_ompl: bool) -> dict[str, Any]:
    """Both planners on the same seeded problems; one JSON-ready dictionary."""
    rng = np.random.default_rng(seed)
    cfg = PlannerConfig()
    maps = benchmark_maps(rng)
    problems = make_problems(maps, per_map, cfg, rng)
    ours, ours_cold = run_ours(problems, cfg, seed, replans)
    rrt: dict[str, Any] = {"available": False, "reason": "skipped (--no-ompl)"}
    matched: dict[str, Any] = dict(rrt)
    paired: dict[str, Any] = {}
    paired_matched: dict[str, Any] = {}
    if with_ompl:
        rrt, rrt_cold = run_rrtstar(problems, cfg, [budget_s] * len(problems), seed)
        if rrt_cold:
            paired = paired_comparison(ours_cold, rrt_cold)
            # the same time budget: RRT* gets, problem by problem, the CPU time our cold plan took
            matched, matched_cold = run_rrtstar(problems, cfg, [c.cpu_s for c in ours_cold], seed)
            paired_matched = paired_comparison(ours_cold, matched_cold)
    return {
        "problems": len(problems),
        "maps": [name for name, _ in maps],
        "people_per_problem_mean": float(np.mean([len(p.people) for p in problems])),
        "replans_per_problem": replans,
        "ours": ours,
        "rrtstar": rrt,
        "rrtstar_same_budget": matched,
        "cold_plans_vs_rrtstar": paired,
        "cold_plans_vs_rrtstar_same_budget": paired_matched,
    }
