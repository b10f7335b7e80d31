"""Planning benchmark: seeded problems on the shipped map (and variants), our planner vs OMPL's RRT*.

Problems: start, goal and 0-3 people (standing, or walking at constant velocity) on the
corridor map of the shipped scenarios, the corridor with every scenario's seats drawn in,
and the corridor with seeded box clutter.

Our planner runs with the closed loop's settings (``AttendantConfig().planner``, as
:func:`attendant.system.build.build_attendant` configures it): a cold plan from rest,
then ``replans`` warm replans while the robot moves 0.2 s along each plan; cold plans and
warm replans are reported apart.

RRT* (OMPL, optional) plans in space-time, so that it sees the people where they will be:
states ``(x, y, tau)`` with ``tau = TIME_WEIGHT * v_max * t``; an edge is driven rest to
rest along its straight segment in exactly its time span (accelerating and braking at
``a_max``, never faster than ``v_max``; edges that cannot are invalid), and the motion
validator checks that motion at the times it passes each point against the map and the
people predicted at constant velocity (the same :class:`CollisionChecker` rule as our
planner). The solution is executed as validated. Its budget is wall-clock time: on each
problem the time our cold plan took there (like for like), and a fixed longer budget.

Every trajectory of either planner is judged by the same (x, y, t) checker. Length
ratios are over a reference neither planner computes: the shortest path for the
footprint with the same map clearance, around the map and the standing people, from the
start into the goal's tolerance disc (fast marching at uniform speed on a grid twice as
fine as the map, :func:`length_reference`). Walking people are left out of it (waiting for
them costs no length), so it is a lower bound of every valid path's length.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import skfmm

from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.navigation.errors import PlanningError
from attendant.navigation.planner import KinodynamicPlanner, PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray, Pose2D, Twist2D
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import load_scenario, shipped_scenarios

TIME_WEIGHT = 0.3
"""RRT*'s third coordinate is ``TIME_WEIGHT * v_max * t`` (m): its cost, the space-time length, is
``sqrt(L^2 + (TIME_WEIGHT v_max t)^2)`` per edge, mostly the path length ``L``."""

RRT_HORIZON_FACTOR = 5.0
"""RRT*'s time axis ends at the prediction horizon plus this many times the reference's
straight-run time (``L_ref / v_max + v_max / a_max``, s): room for waiting and for stopping at every vertex."""

RRT_RANGE_FACTOR = 3.0
"""RRT*'s steering range is this many times OMPL's default (a fifth of the space's extent), so that
edges, which stop at both ends, can be long. With 20 ms per problem it solved 68 % and 77 % of the
benchmark's problems in two tries, against 72 % and 75 % with the default range: no clear difference."""

EDGE_CHECK_STEP_S = 0.05
"""An RRT* edge is checked at least every this many seconds (s) and every map cell along it."""

REPLAN_STEP_S = 0.2
"""The robot moves this long along each plan before the next warm replan (s)."""

REFERENCE_REFINE = 2
"""The length reference's grid has this many cells per map cell a side."""


def loop_planner_config() -> PlannerConfig:
    """The planner settings of the closed loop (``AttendantConfig().planner``)."""
    from attendant.system.config import AttendantConfig

    return AttendantConfig().planner


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """One benchmark problem: robot at rest at ``start``, go to ``goal`` among ``people``.

    ``reference``: its :func:`length_reference` (computed on demand when None).
    """

    map_name: str
    grid: OccupancyGrid
    start: Pose2D
    goal: Pose2D
    people: tuple[PredictedPerson, ...]
    reference: LengthReference | None = None

    def length_reference(self, cfg: PlannerConfig) -> LengthReference:
        """The problem's length reference."""
        if self.reference is not None:
            return self.reference
        return length_reference(self.grid, self.goal, self.people, cfg)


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
    """``per_map`` seeded problems on each map, each with its :func:`length_reference`.

    Start and goal have 0.5 m clearance and are 4 m or more apart; people start 1.5 m
    or more from the start, 1.2 m from the goal, and do not come within 1.5 m of the
    start in the first 2 s. A problem is kept only when the goal can be reached under the
    common checker's rule with the standing people in place (its reference is finite).
    """
    problems: list[PlanningProblem] = []
    for name, grid in maps:
        free = grid.cell_to_world(np.argwhere(grid.distance_m >= 0.5)[:, ::-1])
        made = 0
        while made < per_map:
            s, g = free[rng.integers(free.shape[0], size=2)]
            if float(np.hypot(*(s - g))) < 4.0:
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
            goal = Pose2D(float(g[0]), float(g[1]), 0.0)
            ref = length_reference(grid, goal, people, cfg)
            if not math.isfinite(ref.length_from(float(s[0]), float(s[1]))):
                continue
            start = Pose2D(float(s[0]), float(s[1]), float(rng.uniform(-math.pi, math.pi)))
            problems.append(PlanningProblem(name, grid, start, goal, tuple(people), ref))
            made += 1
    return problems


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


@dataclass(frozen=True, eq=False)
class LengthReference:
    """Shortest-path lengths to a goal on a fine grid (see :func:`length_reference`).

    Attributes:
        distance_m: ``(H, W)`` geodesic distance (m) to the goal's tolerance disc, ``inf`` where blocked.
        origin_xy_m: world position of the grid's corner (m).
        cell_m: cell size (m).
    """

    distance_m: FloatArray
    origin_xy_m: tuple[float, float]
    cell_m: float

    def length_from(self, x_m: float, y_m: float) -> float:
        """The reference length (m) from ``(x_m, y_m)``: bilinear between free cell centres, else the cell's own."""
        d = self.distance_m
        u = (x_m - self.origin_xy_m[0]) / self.cell_m - 0.5
        v = (y_m - self.origin_xy_m[1]) / self.cell_m - 0.5
        i0, j0 = math.floor(v), math.floor(u)
        if 0 <= i0 < d.shape[0] - 1 and 0 <= j0 < d.shape[1] - 1:
            block = d[i0 : i0 + 2, j0 : j0 + 2]
            if np.all(np.isfinite(block)):
                fu, fv = u - j0, v - i0
                top = block[0, 0] * (1 - fu) + block[0, 1] * fu
                bottom = block[1, 0] * (1 - fu) + block[1, 1] * fu
                return float(top * (1 - fv) + bottom * fv)
        i = min(max(math.floor(v + 0.5), 0), d.shape[0] - 1)
        j = min(max(math.floor(u + 0.5), 0), d.shape[1] - 1)
        return float(d[i, j])


def length_reference(
    grid: OccupancyGrid,
    goal: Pose2D,
    people: Sequence[PredictedPerson],
    cfg: PlannerConfig,
    refine: int = REFERENCE_REFINE,
) -> LengthReference:
    """The shortest path for the robot's footprint to the goal, independent of both planners.

    Free space is what the common checker accepts without people: a point whose map cell
    has clearance ``>= robot_radius_m + map_margin_m``, and that is at least ``robot_radius_m
    + radius + person_margin_m`` from every standing person (speed ``<=
    static_person_speed_mps``). On a grid ``refine`` times finer than the map, fast
    marching at uniform speed (scikit-fmm ``distance``, second order) gives the geodesic
    distance from the disc of ``goal_tolerance_m`` around the goal. Walking people are not
    in it: a valid path can wait for them, which costs no length, so the reference is a
    lower bound of every valid path's length (up to the grid's discretisation).
    """
    h = grid.resolution_m / refine
    rows, cols = grid.height * refine, grid.width * refine
    xs = grid.origin.x_m + (np.arange(cols) + 0.5) * h
    ys = grid.origin.y_m + (np.arange(rows) + 0.5) * h
    clear = np.repeat(np.repeat(grid.distance_m, refine, axis=0), refine, axis=1)
    free = clear >= cfg.robot_radius_m + cfg.map_margin_m
    gx, gy = np.meshgrid(xs, ys)
    for p in people:
        if math.hypot(p.vx_mps, p.vy_mps) <= cfg.static_person_speed_mps:
            free &= np.hypot(gx - p.x_m, gy - p.y_m) >= cfg.robot_radius_m + p.radius_m + cfg.person_margin_m
    phi = np.ma.MaskedArray(np.hypot(gx - goal.x_m, gy - goal.y_m) - cfg.goal_tolerance_m, mask=~free)
    dist = skfmm.distance(phi, dx=h, order=2)
    out = np.asarray(np.ma.filled(dist, np.inf), dtype=np.float64)
    out = np.where(free, np.maximum(out, 0.0), np.inf)  # inside the tolerance disc: 0
    return LengthReference(out, (grid.origin.x_m, grid.origin.y_m), h)


def rest_to_rest_min_time(distance_m: float, cfg: PlannerConfig) -> float:
    """Shortest time (s) to move ``distance_m`` from rest to rest under ``max_speed_mps`` and ``max_accel_mps2``."""
    a, v = cfg.max_accel_mps2, cfg.max_speed_mps
    if distance_m <= v * v / a:
        return 2.0 * math.sqrt(max(distance_m, 0.0) / a)
    return distance_m / v + v / a


def rest_to_rest_profile(
    distance_m: float, duration_s: float, t_s: FloatArray, cfg: PlannerConfig
) -> tuple[FloatArray, FloatArray]:
    """Distance (m) and speed (m/s) at times ``t_s`` of a rest-to-rest move taking exactly ``duration_s``.

    Accelerate at ``max_accel_mps2`` to the peak speed ``v_p``, cruise, brake at the same
    rate: ``v_p = (a T - sqrt(a^2 T^2 - 4 a d)) / 2``. Needs ``duration_s >=``
    :func:`rest_to_rest_min_time` (then ``v_p <= max_speed_mps``).
    """
    a = cfg.max_accel_mps2
    disc = max(a * a * duration_s * duration_s - 4.0 * a * distance_m, 0.0)
    vp = 0.5 * (a * duration_s - math.sqrt(disc))
    ta = vp / a
    t = np.clip(np.asarray(t_s, dtype=np.float64), 0.0, duration_s)
    acc = np.minimum(t, ta)
    dec = np.clip(t - (duration_s - ta), 0.0, ta)
    dist = 0.5 * a * acc**2 + vp * np.clip(t - ta, 0.0, duration_s - 2.0 * ta) + vp * dec - 0.5 * a * dec**2
    speed = np.where(t < ta, a * t, np.where(t < duration_s - ta, vp, vp - a * dec))
    return np.minimum(dist, distance_m), np.maximum(speed, 0.0)


def edge_motion(
    start_xy: tuple[float, float],
    end_xy: tuple[float, float],
    t0_s: float,
    t1_s: float,
    t_s: FloatArray,
    cfg: PlannerConfig,
) -> tuple[FloatArray, FloatArray]:
    """Positions ``(N, 2)`` and velocities ``(N, 2)`` at absolute times ``t_s`` of a rest-to-rest edge."""
    dx, dy = end_xy[0] - start_xy[0], end_xy[1] - start_xy[1]
    d = math.hypot(dx, dy)
    if d < 1e-12:
        n = np.asarray(t_s).shape[0]
        return np.tile(start_xy, (n, 1)).astype(np.float64), np.zeros((n, 2))
    s, v = rest_to_rest_profile(d, t1_s - t0_s, np.asarray(t_s) - t0_s, cfg)
    u = np.array([dx / d, dy / d])
    return np.asarray(start_xy) + s[:, None] * u, v[:, None] * u


def edge_valid(
    checker: CollisionChecker,
    start_xy: tuple[float, float],
    end_xy: tuple[float, float],
    t0_s: float,
    t1_s: float,
    cfg: PlannerConfig,
) -> bool:
    """Whether the rest-to-rest edge from ``start_xy`` at ``t0_s`` to ``end_xy`` at ``t1_s`` is feasible and clear.

    Feasible: time runs forward and the move fits the speed and acceleration limits.
    Clear: every ``EDGE_CHECK_STEP_S`` and every map cell along it the checker accepts
    the position at its time.
    """
    d = math.hypot(end_xy[0] - start_xy[0], end_xy[1] - start_xy[1])
    duration = t1_s - t0_s
    if not duration > 0.0 or duration < rest_to_rest_min_time(d, cfg) - 1e-9:
        return False
    n = max(math.ceil(d / checker.grid.resolution_m), math.ceil(duration / EDGE_CHECK_STEP_S)) + 1
    t = np.linspace(t0_s, t1_s, n)
    pts, _ = edge_motion(start_xy, end_xy, t0_s, t1_s, t, cfg)
    return bool(np.all(checker.valid(pts, t)))


def scheduled_trajectory(waypoints_xy: FloatArray, times_s: FloatArray, cfg: PlannerConfig) -> Trajectory:
    """The rest-to-rest edges through ``waypoints_xy`` ``(M, 2)`` at ``times_s`` ``(M,)``, sampled every integration step."""
    ts, pos, vel = [np.array([times_s[0]])], [waypoints_xy[:1]], [np.zeros((1, 2))]
    for k in range(waypoints_xy.shape[0] - 1):
        t0, t1 = float(times_s[k]), float(times_s[k + 1])
        t = np.append(np.arange(t0 + cfg.integration_step_s, t1 - 1e-9, cfg.integration_step_s), t1)
        p, v = edge_motion(tuple(waypoints_xy[k]), tuple(waypoints_xy[k + 1]), t0, t1, t, cfg)
        v[-1] = 0.0
        ts.append(t)
        pos.append(p)
        vel.append(v)
    t_all, p_all, v_all = np.concatenate(ts), np.concatenate(pos), np.concatenate(vel)
    return Trajectory(t_all - t_all[0], p_all[:, 0], p_all[:, 1], v_all[:, 0], v_all[:, 1])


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


@dataclass(frozen=True)
class ColdResult:
    """One problem's cold plan: length over the reference and duration (None: failed), CPU and wall time (s)."""

    ratio: float | None
    duration_s: float | None
    cpu_s: float
    wall_s: float = 0.0


def _stats(prefix: str, values: Sequence[float]) -> dict[str, float | None]:
    """``{prefix}_median`` and ``{prefix}_p95`` of ``values`` (None when empty)."""
    return {
        f"{prefix}_median": float(np.percentile(values, 50)) if len(values) else None,
        f"{prefix}_p95": float(np.percentile(values, 95)) if len(values) else None,
    }


def run_ours(
    problems: Sequence[PlanningProblem],
    refs: Sequence[LengthReference],
    cfg: PlannerConfig,
    seed: int,
    replans: int,
) -> tuple[dict[str, Any], list[ColdResult]]:
    """Our planner on every problem: one cold plan, then ``replans`` warm replans ``REPLAN_STEP_S`` apart.

    Returns the summary (top level: the cold plans; ``warm_replans``: the replans) and,
    per problem, the cold plan's :class:`ColdResult`. A replan's length ratio is over the
    reference from where it starts.
    """
    rows: dict[bool, dict[str, list[Any]]] = {
        w: {"ok": [], "ms": [], "cpu": [], "ratio": [], "map": [], "people": []} for w in (False, True)
    }
    cold: list[ColdResult] = []
    sources: dict[str, int] = {}
    for i, (prob, ref) in enumerate(zip(problems, refs, strict=True)):
        rng = np.random.default_rng([seed, i])
        planner = KinodynamicPlanner(cfg)
        start, velocity = prob.start, Twist2D()
        people = list(prob.people)
        for k in range(replans + 1):
            row = rows[k > 0]
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                traj: Trajectory | None = planner.plan(start, velocity, prob.goal, prob.grid, people, rng)
            except PlanningError:
                traj = None
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
            row["ms"].append(1e3 * wall)
            row["cpu"].append(1e3 * cpu)
            sc = None
            if traj is not None:
                if planner.last_stats is not None:
                    sources[planner.last_stats.source] = sources.get(planner.last_stats.source, 0) + 1
                checker = planner.checker(prob.grid, people, cfg.robot_radius_m + cfg.map_margin_m)
                sc = score_trajectory(traj, prob.goal, checker, cfg)
            ok = sc is not None and sc.valid
            row["ok"].append(ok)
            ratio = None
            if sc is not None and ok:
                ratio = sc.length_m / max(ref.length_from(start.x_m, start.y_m), 1e-6)
                row["ratio"].append(ratio)
                row["map"].append(sc.map_gap_m)
                row["people"].append(sc.people_gap_m)
            if k == 0:
                cold.append(ColdResult(ratio, sc.duration_s if sc is not None and ok else None, cpu, wall))
            if traj is None or traj.duration_s <= REPLAN_STEP_S + cfg.integration_step_s:
                break
            p, v = traj.sample(REPLAN_STEP_S)
            yaw = start.yaw_rad
            c, s = math.cos(yaw), math.sin(yaw)
            start = Pose2D(float(p[0]), float(p[1]), yaw)
            velocity = Twist2D(c * v[0] + s * v[1], -s * v[0] + c * v[1], 0.0)
            people = [
                PredictedPerson(
                    q.x_m + q.vx_mps * REPLAN_STEP_S, q.y_m + q.vy_mps * REPLAN_STEP_S, q.vx_mps, q.vy_mps, q.radius_m
                )
                for q in people
            ]

    def summary(r: dict[str, list[Any]]) -> dict[str, Any]:
        return _summary(r["ok"], r["ms"], r["cpu"], r["ratio"], r["map"], r["people"])

    out = summary(rows[False])
    out.update(_stats("cold_plan_ms", rows[False]["ms"]))
    out.update(_stats("cold_plan_cpu_ms", rows[False]["cpu"]))
    out["warm_replans"] = summary(rows[True])
    out["winning_candidate_counts"] = sources
    return out, cold


def rrt_time_horizon_s(reference_m: float, cfg: PlannerConfig) -> float:
    """The end of RRT*'s time axis (s) for a problem whose reference length is ``reference_m``."""
    straight = reference_m / cfg.max_speed_mps + cfg.max_speed_mps / cfg.max_accel_mps2
    return cfg.prediction_horizon_s + RRT_HORIZON_FACTOR * straight


def rrtstar_people_model() -> str:
    """How RRT* sees the people (``rrtstar.people_model``)."""
    return (
        "space-time: states (x, y, tau = "
        f"{TIME_WEIGHT} v_max t); each edge driven rest to rest along its segment in its time span, checked every "
        f"{EDGE_CHECK_STEP_S} s and every map cell against the map and every person predicted at constant velocity "
        "at the time the robot passes (standing people at all times, walking ones up to the prediction horizon), "
        "the same rule as our planner's"
    )


def _space_time_problem(prob: PlanningProblem, ref: LengthReference, cfg: PlannerConfig) -> Any:
    """OMPL's space information, problem definition and RRT* for ``prob`` in space-time (see the module doc)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    checker = CollisionChecker.build(
        prob.grid,
        prob.people,
        cfg.robot_radius_m,
        cfg.robot_radius_m + cfg.map_margin_m,
        cfg.person_margin_m,
        cfg.prediction_horizon_s,
        cfg.static_person_speed_mps,
    )
    scale = TIME_WEIGHT * cfg.max_speed_mps  # tau (m) per second
    reference = ref.length_from(prob.start.x_m, prob.start.y_m)
    tau_max = scale * rrt_time_horizon_s(reference, cfg)
    tau_goal_min = scale * reference / cfg.max_speed_mps  # no path arrives sooner

    # OMPL calls these methods by their C++ names
    class EdgeValidator(ob.MotionValidator):
        def checkMotion(self, s1: Any, s2: Any, *_last_valid: Any) -> bool:
            return edge_valid(checker, (s1[0], s1[1]), (s2[0], s2[1]), s1[2] / scale, s2[2] / scale, cfg)

    class GoalDisc(ob.GoalSampleableRegion):
        def distanceGoal(self, s: Any) -> float:
            return math.hypot(s[0] - prob.goal.x_m, s[1] - prob.goal.y_m)

        def sampleGoal(self, s: Any) -> None:
            s[0], s[1] = prob.goal.x_m, prob.goal.y_m
            s[2] = ou.RNG().uniformReal(tau_goal_min, tau_max)

        def maxSampleCount(self) -> int:
            return 1 << 30

    x0, x1, y0, y1 = prob.grid.extent_m
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis, (lo, hi) in enumerate(((x0, x1), (y0, y1), (0.0, tau_max))):
        bounds.setLow(axis, lo)
        bounds.setHigh(axis, hi)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: checker.valid_point(s[0], s[1], s[2] / scale))
    validator = EdgeValidator(si)
    si.setMotionValidator(validator)
    si.setup()
    pdef = ob.ProblemDefinition(si)
    start = space.allocState()
    start[0], start[1], start[2] = prob.start.x_m, prob.start.y_m, 0.0
    pdef.addStartState(start)
    goal = GoalDisc(si)
    goal.setThreshold(cfg.goal_tolerance_m)
    pdef.setGoal(goal)
    objective = ob.PathLengthOptimizationObjective(si)
    pdef.setOptimizationObjective(objective)
    planner = og.RRTstar(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    planner.setRange(RRT_RANGE_FACTOR * planner.getRange())
    # keep every Python-side object alive as long as OMPL holds pointers to it
    return planner, pdef, (si, space, validator, goal, objective, start, checker, scale)


def run_rrtstar(
    problems: Sequence[PlanningProblem],
    refs: Sequence[LengthReference],
    cfg: PlannerConfig,
    budgets_s: Sequence[float],
    seed: int,
) -> tuple[dict[str, Any], list[ColdResult]]:
    """OMPL's RRT* in space-time on every problem, ``budgets_s[i]`` of wall-clock time for problem ``i``.

    Returns the summary and per-problem results; without OMPL ``{"available": False,
    "reason": ...}`` and no results.
    """
    try:
        from ompl import base as ob
        from ompl import util as ou
    except ImportError as exc:
        return {"available": False, "reason": f"OMPL is not installed ({exc}); pip install ompl==2.0.1"}, []
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    ok_all: list[bool] = []
    times: list[float] = []
    cpu_times: list[float] = []
    ratios: list[float] = []
    map_gaps: list[float] = []
    people_gaps: list[float] = []
    per_problem: list[ColdResult] = []
    for prob, ref, budget_s in zip(problems, refs, budgets_s, strict=True):
        planner, pdef, keep = _space_time_problem(prob, ref, cfg)
        checker, scale = keep[-2], keep[-1]
        t0, c0 = time.perf_counter(), time.thread_time()
        planner.solve(ob.timedPlannerTerminationCondition(budget_s))
        traj = None
        if pdef.hasExactSolution():
            path = pdef.getSolutionPath()
            states = np.array([[path.getState(j)[k] for k in range(3)] for j in range(path.getStateCount())])
            traj = scheduled_trajectory(states[:, :2], states[:, 2] / scale, cfg)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
        times.append(1e3 * wall)
        cpu_times.append(1e3 * cpu)
        sc = score_trajectory(traj, prob.goal, checker, cfg) if traj is not None else None
        ok = sc is not None and sc.valid
        ok_all.append(ok)
        if sc is not None and ok:
            ratio = sc.length_m / max(ref.length_from(prob.start.x_m, prob.start.y_m), 1e-6)
            per_problem.append(ColdResult(ratio, sc.duration_s, cpu, wall))
            ratios.append(ratio)
            map_gaps.append(sc.map_gap_m)
            people_gaps.append(sc.people_gap_m)
        else:
            per_problem.append(ColdResult(None, None, cpu, wall))
        del planner, pdef, keep
    out = _summary(ok_all, times, cpu_times, ratios, map_gaps, people_gaps)
    out.update(_stats("cold_plan_ms", times))
    out.update(_stats("cold_plan_cpu_ms", cpu_times))
    out["available"] = True
    out["people_model"] = rrtstar_people_model()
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
    """Both planners on the same seeded problems; one JSON-ready dictionary.

    ``rrtstar``: RRT* with, problem by problem, the wall-clock time our cold plan took
    there (like for like); ``rrtstar_fixed_budget``: with ``budget_s`` each.
    """
    rng = np.random.default_rng(seed)
    cfg = loop_planner_config()
    maps = benchmark_maps(rng)
    problems = make_problems(maps, per_map, cfg, rng)
    refs = [p.length_reference(cfg) for p in problems]
    ours, ours_cold = run_ours(problems, refs, cfg, seed, replans)
    rrt: dict[str, Any] = {"available": False, "reason": "skipped (--no-ompl)"}
    fixed: dict[str, Any] = dict(rrt)
    paired: dict[str, Any] = {}
    paired_fixed: dict[str, Any] = {}
    if with_ompl:
        rrt, rrt_cold = run_rrtstar(problems, refs, cfg, [c.wall_s for c in ours_cold], seed)
        if rrt_cold:
            paired = paired_comparison(ours_cold, rrt_cold)
            fixed, fixed_cold = run_rrtstar(problems, refs, cfg, [budget_s] * len(problems), seed)
            paired_fixed = paired_comparison(ours_cold, fixed_cold)
    return {
        "problems": len(problems),
        "maps": [name for name, _ in maps],
        "people_per_problem_mean": float(np.mean([len(p.people) for p in problems])),
        "replans_per_problem": replans,
        "planner_settings": (
            f"the closed loop's (AttendantConfig().planner): v_max {cfg.max_speed_mps} m/s, a_max "
            f"{cfg.max_accel_mps2} m/s^2, map clearance {cfg.robot_radius_m + cfg.map_margin_m:.2f} m, "
            f"{cfg.max_expansions} expansions cold, {cfg.warm_expansions} warm"
        ),
        "reference": (
            "shortest path for the footprint with the same map clearance, around the map and the standing people, "
            f"into the goal's {cfg.goal_tolerance_m} m disc: fast marching at uniform speed on a "
            f"{problems[0].grid.resolution_m / REFERENCE_REFINE if problems else 0.0} m grid; walking people left "
            "out (waiting costs no length): a lower bound"
        ),
        "ours": ours,
        "rrtstar": rrt,
        "rrtstar_fixed_budget": fixed,
        "cold_plans_vs_rrtstar": paired,
        "cold_plans_vs_rrtstar_fixed_budget": paired_fixed,
    }
