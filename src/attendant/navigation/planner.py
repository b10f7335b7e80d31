"""Randomized kinodynamic planning guided by an arrival-time field (after Ardiyanto and Miura).

The search grows a tree of feasible motions of the omnidirectional base
(:mod:`attendant.navigation.motion`: velocity targets held for
``control_duration_s`` under speed and acceleration limits) from the robot's
current state:

1. The arrival-time field ``T`` (fast marching from the goal, slower near
   obstacles: :mod:`attendant.navigation.arrival_field`) ranks nodes by
   ``f = t + w * T(p)`` (time so far plus weighted time to go). With probability
   ``1 - exploration_probability`` the best open node is expanded; otherwise a
   point is drawn from the field's *promising region* (cells with
   ``T <= promising_slack * T(start)``) and the nearest node is expanded towards it.
2. An expansion tries a handful of controls at once: the field's steepest descent
   ``-grad T`` at full speed, a braking arrival at the goal, a stop (wait for people
   to pass), and random perturbations of the descent direction and speed.
3. Every step of every motion is checked against the inflated map and against the
   people predicted at constant velocity in (x, y, t)
   (:class:`~attendant.navigation.collision.CollisionChecker`); valid motions become
   nodes unless their (x, y, t) cell was already reached.
4. The best new node of each expansion within ``connect_radius_m`` of the goal tries
   to finish with a braking arrival (checked like any motion); the first node at rest
   at the goal ends the search. The node sequence is then
   refined heuristically: its waypoints are shortcut where the straight line is
   clear of the map, string-pulled (inner vertices moved towards their neighbours'
   midpoint while both segments stay clear) and re-timed by a pure-pursuit rollout
   under the same limits (lookahead halved if the first rollout collides); the refined
   trajectory replaces the tree's if it is valid in (x, y, t), shorter, and at most
   ``refine_time_slack`` slower.

Standing people (slower than ``static_person_speed_mps``) are also drawn into the
field's map, so the field leads around them as around furniture, and they are avoided
at all times (walking people only up to ``prediction_horizon_s``).

Replanning each cycle is warm-started from the tail of the previous trajectory (from
the sample nearest the robot): the tail itself, with the robot's offset in position
and velocity blended away over ``reuse_blend_s``, and the tail shortcut, string-pulled
and re-timed from the current state; the faster valid one is the warm plan. It is kept unless the
new search's result is faster by more than ``warm_start_hysteresis``; the tree's
search budget is cut to ``warm_expansions`` when the warm plan is valid.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.navigation.arrival_field import ArrivalField, ArrivalFieldConfig, arrival_time_field
from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.navigation.errors import NoPathFound, StartInCollision
from attendant.navigation.motion import arrive_rollout, pursue_polyline, rollout
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray, Pose2D, Twist2D
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class PlannerConfig:
    """Parameters of :class:`KinodynamicPlanner` (SI units).

    Attributes:
        max_speed_mps: speed limit |v| (m/s).
        max_accel_mps2: acceleration limit |a| (m/s^2).
        brake_fraction: share of ``max_accel_mps2`` used for planned braking.
        robot_radius_m: footprint radius (m).
        map_margin_m: extra clearance to the map kept by plans (m).
        person_margin_m: extra gap to predicted people (m).
        prediction_horizon_s: how far ahead walking people's constant-velocity predictions are
            used (s); standing people are avoided at all times.
        safe_clearance_m: clearance from which the field runs at full speed (m).
        min_speed_fraction: field speed fraction at the inflated boundary.
        control_duration_s: how long each control of the tree is held (s).
        integration_step_s: integration and collision-check step (s); also the
            trajectory's sample spacing.
        num_random_controls: random controls tried per expansion besides the
            descent, arrival and stop controls.
        angle_noise_rad: standard deviation of the random controls' direction about the descent (rad).
        heuristic_weight: ``w`` in ``f = t + w * T``.
        exploration_probability: chance an expansion explores towards a sample.
        promising_slack: samples come from cells with ``T <= slack * T(start)``.
        max_expansions: search budget (expansions) for a cold plan.
        warm_expansions: search budget when the warm-started plan is valid.
        goal_tolerance_m: the goal is reached within this distance (m) ...
        goal_speed_mps: ... at a speed below this (m/s).
        visited_cell_m: spatial size of the duplicate-pruning cells (m).
        visited_time_s: temporal size of the duplicate-pruning cells (s).
        lookahead_m: pure-pursuit lookahead of the refinement (m).
        connect_radius_m: new nodes this close to the goal try to finish with a braking arrival (m).
        connect_time_s: longest such arrival (s).
        warm_start_hysteresis: keep the warm plan unless the new one is this much faster (fraction).
        field_reuse_m: the arrival-time field is reused while the goal moves less than this (m).
        static_person_speed_mps: people slower than this are drawn into the field as obstacles (m/s).
        reuse_position_tolerance_m: the previous trajectory's tail is reused when the robot is this
            close to it (m) ...
        reuse_blend_s: ... blending the offset away over this time (s).
        pull_iterations: string-pulling passes over the shortcut polyline in the refinement.
        refine_time_slack: the refined trajectory replaces the tree's when it is shorter and at
            most this fraction slower.
        fmm_order: fast-marching order (1 or 2).
        field_cell_factor: the field's cells span this many map cells a side.
    """

    max_speed_mps: float = 1.0
    max_accel_mps2: float = 1.0
    brake_fraction: float = 0.8
    robot_radius_m: float = 0.30
    map_margin_m: float = 0.10
    person_margin_m: float = 0.15
    prediction_horizon_s: float = 8.0
    safe_clearance_m: float = 0.80
    min_speed_fraction: float = 0.15
    control_duration_s: float = 0.8
    integration_step_s: float = 0.1
    num_random_controls: int = 5
    angle_noise_rad: float = 0.8
    heuristic_weight: float = 1.3
    exploration_probability: float = 0.15
    promising_slack: float = 1.6
    max_expansions: int = 400
    warm_expansions: int = 8
    goal_tolerance_m: float = 0.10
    goal_speed_mps: float = 0.15
    visited_cell_m: float = 0.25
    visited_time_s: float = 1.0
    lookahead_m: float = 0.5
    connect_radius_m: float = 3.0
    connect_time_s: float = 5.0
    warm_start_hysteresis: float = 0.05
    field_reuse_m: float = 0.10
    static_person_speed_mps: float = 0.2
    reuse_position_tolerance_m: float = 0.15
    reuse_blend_s: float = 1.0
    pull_iterations: int = 3
    refine_time_slack: float = 0.10
    fmm_order: int = 2
    field_cell_factor: int = 2

    def __post_init__(self) -> None:
        positive = (
            "max_speed_mps",
            "max_accel_mps2",
            "brake_fraction",
            "control_duration_s",
            "integration_step_s",
            "heuristic_weight",
            "promising_slack",
            "goal_tolerance_m",
            "goal_speed_mps",
            "visited_cell_m",
            "visited_time_s",
            "lookahead_m",
            "connect_radius_m",
            "connect_time_s",
        )
        for name in positive:
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value}")
        if not self.prediction_horizon_s > 0:
            raise ValueError(f"prediction_horizon_s must be positive (inf allowed), got {self.prediction_horizon_s}")
        for name in (
            "robot_radius_m",
            "map_margin_m",
            "person_margin_m",
            "warm_start_hysteresis",
            "field_reuse_m",
            "static_person_speed_mps",
            "reuse_position_tolerance_m",
            "reuse_blend_s",
            "refine_time_slack",
        ):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.brake_fraction > 1:
            raise ValueError(f"brake_fraction must be <= 1, got {self.brake_fraction}")
        if not 0 <= self.exploration_probability <= 1:
            raise ValueError(f"exploration_probability must be in [0, 1], got {self.exploration_probability}")
        if self.control_duration_s < self.integration_step_s:
            raise ValueError("control_duration_s must be at least integration_step_s")
        if self.max_expansions < 1 or min(self.warm_expansions, self.num_random_controls, self.pull_iterations) < 0:
            raise ValueError("max_expansions must be >= 1, warm_expansions and num_random_controls >= 0")

    def field_config(self) -> ArrivalFieldConfig:
        """The arrival-time field's configuration matching these limits."""
        return ArrivalFieldConfig(
            max_speed_mps=self.max_speed_mps,
            robot_radius_m=self.robot_radius_m,
            safe_clearance_m=max(self.safe_clearance_m, self.robot_radius_m + 1e-3),
            min_speed_fraction=self.min_speed_fraction,
            fmm_order=self.fmm_order,
            cell_factor=self.field_cell_factor,
        )

    @property
    def brake_mps2(self) -> float:
        """Deceleration used for planned stops (m/s^2)."""
        return self.brake_fraction * self.max_accel_mps2


@dataclass(frozen=True)
class PlanStats:
    """What the last :meth:`KinodynamicPlanner.plan` did.

    Attributes:
        expansions: tree expansions made.
        nodes: nodes in the tree.
        source: which candidate won: ``"tree"``, ``"refined"`` or ``"warm"``.
        field_recomputed: whether the arrival-time field was computed afresh.
    """

    expansions: int
    nodes: int
    source: str
    field_recomputed: bool


class _Tree:
    """Nodes of the search tree, stored as growing lists (positions, velocities, times, parents)."""

    def __init__(self, p0: FloatArray, v0: FloatArray) -> None:
        self.pos: list[FloatArray] = [p0.copy()]
        self.vel: list[FloatArray] = [v0.copy()]
        self.t: list[float] = [0.0]
        self.parent: list[int] = [-1]
        self.seg_p: list[FloatArray] = [np.zeros((0, 2))]
        self.seg_v: list[FloatArray] = [np.zeros((0, 2))]
        self._xy = np.zeros((64, 2))
        self._xy[0] = p0

    def add(self, parent: int, seg_p: FloatArray, seg_v: FloatArray, dt_s: float) -> int:
        self.pos.append(seg_p[-1].copy())
        self.vel.append(seg_v[-1].copy())
        self.t.append(self.t[parent] + seg_p.shape[0] * dt_s)
        self.parent.append(parent)
        self.seg_p.append(seg_p)
        self.seg_v.append(seg_v)
        n = len(self.pos)
        if n > self._xy.shape[0]:
            self._xy = np.vstack([self._xy, np.zeros_like(self._xy)])
        self._xy[n - 1] = seg_p[-1]
        return n - 1

    def nearest(self, xy: FloatArray) -> int:
        """Index of the node closest to ``xy`` ``(2,)``."""
        d = self._xy[: len(self.pos)] - xy
        return int(np.argmin(d[:, 0] ** 2 + d[:, 1] ** 2))

    def branch(self, node: int) -> list[int]:
        """Node indices from the root to ``node``."""
        out = []
        while node >= 0:
            out.append(node)
            node = self.parent[node]
        return out[::-1]


def trajectory_from_samples(
    p0: FloatArray, v0: FloatArray, pos: FloatArray, vel: FloatArray, dt_s: float
) -> Trajectory:
    """A trajectory starting at ``(p0, v0)`` followed by samples ``(S, 2)`` every ``dt_s``."""
    p = np.vstack([p0[None, :], pos])
    v = np.vstack([v0[None, :], vel])
    t = dt_s * np.arange(p.shape[0], dtype=np.float64)
    return Trajectory(t, p[:, 0].copy(), p[:, 1].copy(), v[:, 0].copy(), v[:, 1].copy())


def pursuit_timing(
    cfg: PlannerConfig, p0: FloatArray, v0: FloatArray, polyline: FloatArray, max_time_s: float, lookahead_m: float
) -> Trajectory | None:
    """The pure-pursuit rollout along ``polyline`` ``(M, 2)`` from ``(p0, v0)`` under ``cfg``'s limits.

    Stepped every ``cfg.integration_step_s`` for at most ``max_time_s``; None when it does not
    come to rest at the polyline's end within that time.
    """
    steps = math.ceil(max_time_s / cfg.integration_step_s)
    pos, vel, reached = pursue_polyline(
        p0,
        v0,
        polyline,
        cfg.integration_step_s,
        steps,
        cfg.max_speed_mps,
        cfg.max_accel_mps2,
        cfg.brake_mps2,
        lookahead_m,
        cfg.goal_tolerance_m,
        cfg.goal_speed_mps,
    )
    if not reached:
        return None
    return trajectory_from_samples(p0, v0, pos, vel, cfg.integration_step_s)


def segment_clear(a: FloatArray, b: FloatArray, checker: CollisionChecker, step_m: float) -> bool:
    """Whether points every ``step_m`` from ``a`` to ``b`` (both ``(2,)``) have the checker's map clearance."""
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / step_m) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return bool(np.all(checker.map_clearance(a[None, :] + s * (b - a)[None, :]) >= checker.map_clearance_m))


def pull_polyline(points: FloatArray, checker: CollisionChecker, step_m: float, iterations: int) -> FloatArray:
    """String-pulling of ``points`` ``(K, 2)``: move each inner vertex towards its neighbours' midpoint.

    Each vertex tries the full move, then half, then a quarter, and keeps the first
    whose two segments are map-clear; ends are fixed. Returns ``(K, 2)``.
    """
    pts = np.array(points, dtype=np.float64)
    for _ in range(iterations):
        for i in range(1, pts.shape[0] - 1):
            target = 0.5 * (pts[i - 1] + pts[i + 1])
            for frac in (1.0, 0.5, 0.25):
                cand = pts[i] + frac * (target - pts[i])
                if segment_clear(pts[i - 1], cand, checker, step_m) and segment_clear(
                    cand, pts[i + 1], checker, step_m
                ):
                    pts[i] = cand
                    break
    return pts


def shortcut_polyline(points: FloatArray, checker: CollisionChecker, step_m: float) -> FloatArray:
    """Greedy shortcut of ``points`` ``(M, 2)``: from each kept point, jump to the farthest point in map-clear view.

    A segment is clear when points every ``step_m`` along it have the checker's map
    clearance. Returns the kept points ``(K, 2)`` (first and last always kept).
    """
    kept = [0]
    i = 0
    m = points.shape[0]
    while i < m - 1:
        nxt = i + 1
        for j in range(m - 1, i + 1, -1):
            if segment_clear(points[i], points[j], checker, step_m):
                nxt = j
                break
        kept.append(nxt)
        i = nxt
    return np.asarray(points[kept])


class KinodynamicPlanner:
    """Plans time-parameterised, collision-free trajectories for the omnidirectional base.

    Holds the last arrival-time field and the last trajectory between calls (for
    reuse and warm starts). See the module docstring for the method.
    """

    def __init__(self, cfg: PlannerConfig) -> None:
        self.cfg = cfg
        self._field: ArrivalField | None = None
        self._field_source: OccupancyGrid | None = None
        self._field_people: tuple[tuple[int, int, int], ...] = ()
        self._previous: Trajectory | None = None
        self.last_stats: PlanStats | None = None

    def reset(self) -> None:
        """Forget the warm-start trajectory (the field cache is kept)."""
        self._previous = None

    def field_for(
        self,
        grid: OccupancyGrid,
        goal_xy_m: FloatArray,
        people: Sequence[PredictedPerson] = (),
        start_xy_m: FloatArray | None = None,
    ) -> tuple[ArrivalField, bool]:
        """The arrival-time field to ``goal_xy_m`` ``(2,)``, reused when the goal barely moved.

        People slower than ``static_person_speed_mps`` are drawn into the field's map as
        discs of ``radius + person_margin_m`` (except discs holding the goal or the start),
        so that the field leads around standing people as around furniture. If the
        discs cut the start off from the goal, the field of the map alone is used.
        """
        goal = np.asarray(goal_xy_m, dtype=np.float64).reshape(2)
        cfg = self.cfg
        keep = []
        for p in people:
            if math.hypot(p.vx_mps, p.vy_mps) > cfg.static_person_speed_mps:
                continue
            reach = p.radius_m + cfg.person_margin_m + cfg.robot_radius_m
            ends = [goal] if start_xy_m is None else [goal, np.asarray(start_xy_m, dtype=np.float64)]
            if any(math.hypot(p.x_m - e[0], p.y_m - e[1]) < reach for e in ends):
                continue
            keep.append(p)
        key = tuple((round(p.x_m / 0.05), round(p.y_m / 0.05), round(p.radius_m / 0.05)) for p in keep)
        f = self._field
        if (
            f is not None
            and self._field_source is grid
            and self._field_people == key
            and float(np.hypot(*(f.goal_xy_m - goal))) <= cfg.field_reuse_m
        ):
            return f, False
        marked = grid
        if keep:
            cells = grid.cell_to_world(np.argwhere(np.ones(grid.data.shape, dtype=bool))[:, ::-1])
            mask = np.zeros(cells.shape[0], dtype=bool)
            for p in keep:
                mask |= np.hypot(cells[:, 0] - p.x_m, cells[:, 1] - p.y_m) <= p.radius_m + cfg.person_margin_m
            marked = grid.with_occupied(mask.reshape(grid.data.shape))
        f = arrival_time_field(marked, goal, cfg.field_config())
        if keep and start_xy_m is not None and not np.isfinite(f.time_at(np.reshape(start_xy_m, (1, 2)))[0]):
            # The discs close every way through the field; the tree may still find a gap.
            key = ()
            f = arrival_time_field(grid, goal, cfg.field_config())
        self._field = f
        self._field_source = grid
        self._field_people = key
        return f, True

    def checker(
        self, grid: OccupancyGrid, people: Sequence[PredictedPerson], map_clearance_m: float
    ) -> CollisionChecker:
        """The (x, y, t) collision checker plans are held to."""
        return CollisionChecker.build(
            grid,
            people,
            self.cfg.robot_radius_m,
            map_clearance_m,
            self.cfg.person_margin_m,
            self.cfg.prediction_horizon_s,
            self.cfg.static_person_speed_mps,
        )

    def plan(
        self,
        start: Pose2D,
        start_velocity: Twist2D,
        goal: Pose2D,
        grid: OccupancyGrid,
        people_predicted: Sequence[PredictedPerson],
        rng: np.random.Generator,
    ) -> Trajectory:
        """A trajectory from ``start`` (moving at ``start_velocity``, base frame) to rest at ``goal``.

        ``people_predicted`` are the tracked people now, in the map frame. Times in the
        result start at 0 (now). Raises :class:`~attendant.navigation.errors.EmptyMapError`,
        :class:`GoalOffMap`, :class:`GoalInCollision`, :class:`StartInCollision` or
        :class:`NoPathFound`; on any error the warm-start memory is cleared.
        """
        try:
            return self._plan(start, start_velocity, goal, grid, people_predicted, rng)
        except Exception:
            self._previous = None
            raise

    def _plan(
        self,
        start: Pose2D,
        start_velocity: Twist2D,
        goal: Pose2D,
        grid: OccupancyGrid,
        people: Sequence[PredictedPerson],
        rng: np.random.Generator,
    ) -> Trajectory:
        cfg = self.cfg
        goal_xy = np.array([goal.x_m, goal.y_m], dtype=np.float64)
        p0 = np.array([start.x_m, start.y_m], dtype=np.float64)
        field, recomputed = self.field_for(grid, goal_xy, people, p0)
        c, s = math.cos(start.yaw_rad), math.sin(start.yaw_rad)
        v0 = np.array(
            [
                c * start_velocity.vx_mps - s * start_velocity.vy_mps,
                s * start_velocity.vx_mps + c * start_velocity.vy_mps,
            ]
        )
        speed0 = float(np.hypot(*v0))
        if speed0 > cfg.max_speed_mps:
            v0 = v0 * (cfg.max_speed_mps / speed0)
        if not np.all(np.isfinite(p0)) or not bool(grid.inside(p0[None, :])[0]):
            raise StartInCollision(f"start ({start.x_m:.2f}, {start.y_m:.2f}) m is off the map")
        start_clear = float(grid.clearance_m(p0[None, :])[0])
        if start_clear < cfg.robot_radius_m:
            raise StartInCollision(
                f"start ({start.x_m:.2f}, {start.y_m:.2f}) m has clearance {start_clear:.2f} m "
                f"< robot radius {cfg.robot_radius_m:.2f} m"
            )
        goal_clear = float(grid.clearance_m(goal_xy[None, :])[0])
        required = min(cfg.robot_radius_m + cfg.map_margin_m, start_clear, goal_clear)
        checker = self.checker(grid, people, required)
        if float(checker.people_gap(p0[None, :], 0.0)[0]) < -cfg.person_margin_m:
            raise StartInCollision(f"start ({start.x_m:.2f}, {start.y_m:.2f}) m overlaps a person")
        if not np.isfinite(field.time_at(p0[None, :])[0]):
            raise NoPathFound(
                f"goal ({goal.x_m:.2f}, {goal.y_m:.2f}) m cannot be reached from "
                f"({start.x_m:.2f}, {start.y_m:.2f}) m on this map (standing people included)"
            )

        warm = self._warm_candidate(p0, v0, goal_xy, checker)
        budget = cfg.warm_expansions if warm is not None else cfg.max_expansions
        tree_traj, expansions, nodes = self._search(p0, v0, goal_xy, field, checker, rng, budget)
        source = "tree"
        best = tree_traj
        if tree_traj is not None:
            refined = self._refine(tree_traj, p0, v0, goal_xy, checker)
            if (
                refined is not None
                and refined.length_m < tree_traj.length_m
                and refined.duration_s <= (1.0 + cfg.refine_time_slack) * tree_traj.duration_s
            ):
                best, source = refined, "refined"
        if warm is not None and (
            best is None or best.duration_s >= (1.0 - cfg.warm_start_hysteresis) * warm.duration_s
        ):
            best, source = warm, "warm"
        self.last_stats = PlanStats(expansions, nodes, source, recomputed)
        if best is None:
            raise NoPathFound(
                f"no collision-free trajectory to ({goal.x_m:.2f}, {goal.y_m:.2f}) m within {expansions} expansions"
            )
        self._previous = best
        return best

    def _valid(self, traj: Trajectory, checker: CollisionChecker) -> bool:
        return bool(np.all(checker.valid(traj.positions[1:], traj.t_s[1:])))

    def _warm_candidate(
        self, p0: FloatArray, v0: FloatArray, goal_xy: FloatArray, checker: CollisionChecker
    ) -> Trajectory | None:
        prev = self._previous
        if prev is None:
            return None
        pts = prev.positions
        if float(np.hypot(*(pts[-1] - goal_xy))) > 0.5:
            return None
        nearest = int(np.argmin(np.hypot(*(pts - p0).T)))
        if float(np.hypot(*(pts[nearest] - p0))) > 0.5:
            return None
        stride = max(1, round(self.cfg.control_duration_s / self.cfg.integration_step_s))
        tail = np.vstack([p0[None, :], pts[nearest + 1 :: stride], goal_xy[None, :]])
        max_time = 2.0 * max(prev.duration_s, 1.0) + 5.0
        # The old tail blended onto the current state, and the shortcut tail re-timed: the faster
        # valid one; if neither is valid, the whole tail followed closely.
        found = [t for t in (self._reuse_tail(prev, nearest, p0, v0, goal_xy, checker),) if t is not None]
        short = pursuit_timing(self.cfg, p0, v0, self._tighten(tail, checker), max_time, self.cfg.lookahead_m)
        if short is not None and self._valid(short, checker):
            found.append(short)
        if not found:
            dense = np.vstack([p0[None, :], pts[nearest + 1 :], goal_xy[None, :]])
            close = pursuit_timing(self.cfg, p0, v0, dense, max_time, 0.5 * self.cfg.lookahead_m)
            if close is not None and self._valid(close, checker):
                found.append(close)
        return min(found, key=lambda t: t.duration_s) if found else None

    def _tighten(self, points: FloatArray, checker: CollisionChecker) -> FloatArray:
        """Greedy shortcut, then string-pulling of a path ``(K, 2)``."""
        step = 0.5 * checker.grid.resolution_m
        return pull_polyline(shortcut_polyline(points, checker, step), checker, step, self.cfg.pull_iterations)

    def _reuse_tail(
        self,
        prev: Trajectory,
        index: int,
        p0: FloatArray,
        v0: FloatArray,
        goal_xy: FloatArray,
        checker: CollisionChecker,
    ) -> Trajectory | None:
        """The previous trajectory from sample ``index`` on, blended onto the current state.

        The offsets in position ``e_p`` and velocity ``e_v`` decay over ``blend_s`` by a cubic
        Hermite correction ``e(s) = h00(s) e_p + h10(s) T e_v`` of the velocity; positions are
        re-integrated. Rejected when the offset is large or any limit or check fails.
        """
        cfg = self.cfg
        dt = cfg.integration_step_s
        e_p = p0 - prev.positions[index]
        e_v = v0 - prev.velocities[index]
        if float(np.hypot(*e_p)) > cfg.reuse_position_tolerance_m or float(np.hypot(*e_v)) > 0.3:
            return None
        vel = prev.velocities[index:].copy()
        n = vel.shape[0]
        if n < 2:
            return None
        k = max(1, min(n - 1, round(cfg.reuse_blend_s / dt)))
        span = k * dt
        sfrac = np.minimum(np.arange(n, dtype=np.float64) / k, 1.0)[:, None]
        dh00 = 6.0 * sfrac**2 - 6.0 * sfrac
        dh10 = 3.0 * sfrac**2 - 4.0 * sfrac + 1.0
        vel += np.where(sfrac < 1.0, dh00 * e_p[None, :] / span + dh10 * e_v[None, :], 0.0)
        pos = p0[None, :] + np.vstack([np.zeros((1, 2)), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])
        speed_ok = float(np.hypot(vel[:, 0], vel[:, 1]).max()) <= cfg.max_speed_mps + 1e-9
        acc = np.diff(vel, axis=0) / dt
        acc_ok = float(np.hypot(acc[:, 0], acc[:, 1]).max()) <= cfg.max_accel_mps2 + 1e-9
        end_ok = (
            float(np.hypot(*(pos[-1] - goal_xy))) <= cfg.goal_tolerance_m
            and float(np.hypot(*vel[-1])) <= cfg.goal_speed_mps
        )
        if not (speed_ok and acc_ok and end_ok):
            return None
        traj = Trajectory(dt * np.arange(n, dtype=np.float64), pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1])
        return traj if self._valid(traj, checker) else None

    def _refine(
        self,
        traj: Trajectory,
        p0: FloatArray,
        v0: FloatArray,
        goal_xy: FloatArray,
        checker: CollisionChecker,
    ) -> Trajectory | None:
        stride = max(1, round(self.cfg.control_duration_s / self.cfg.integration_step_s))
        pts = traj.positions
        wp = np.vstack([pts[:-1:stride], goal_xy[None, :]])
        poly = self._tighten(wp, checker)
        for lookahead in (self.cfg.lookahead_m, 0.5 * self.cfg.lookahead_m):
            refined = pursuit_timing(self.cfg, p0, v0, poly, 1.5 * traj.duration_s + 2.0, lookahead)
            if refined is not None and self._valid(refined, checker):
                return refined
        return None

    def _controls(
        self, node_p: FloatArray, field: ArrivalField, toward: FloatArray | None, rng: np.random.Generator
    ) -> tuple[FloatArray, np.ndarray]:
        """Velocity targets ``(K, 2)`` and arrive-row mask ``(K,)`` for one expansion.

        Speeds are capped by ``sqrt(2 * brake * d)`` for the straight distance ``d`` to the
        goal, so that nodes near the goal can still stop there.
        """
        cfg = self.cfg
        if toward is None:
            g = field.gradient_at(node_p[None, :])[0]
            direction = -g
        else:
            direction = toward - node_p
        norm = float(np.hypot(*direction))
        base = math.atan2(direction[1], direction[0]) if norm > 1e-9 else float(rng.uniform(-math.pi, math.pi))
        angles = base + rng.normal(0.0, cfg.angle_noise_rad, cfg.num_random_controls)
        to_goal = float(np.hypot(*(field.goal_xy_m - node_p)))
        cap = min(cfg.max_speed_mps, math.sqrt(2.0 * cfg.brake_mps2 * to_goal))
        speeds = cap * rng.uniform(0.3, 1.0, cfg.num_random_controls)
        rand = np.stack([speeds * np.cos(angles), speeds * np.sin(angles)], axis=1)
        descent = cap * np.array([[math.cos(base), math.sin(base)]])
        targets = np.vstack([descent, np.zeros((1, 2)), np.zeros((1, 2)), rand])
        arrive = np.zeros(targets.shape[0], dtype=bool)
        arrive[1] = True
        return targets, arrive

    def _connect(self, tree: _Tree, node: int, goal_xy: FloatArray, checker: CollisionChecker) -> int:
        """Try to finish at the goal from ``node`` with the braking arrival law; the goal node or -1."""
        cfg = self.cfg
        if float(np.hypot(*(tree.pos[node] - goal_xy))) > cfg.connect_radius_m:
            return -1
        n = math.ceil(cfg.connect_time_s / cfg.integration_step_s)
        pos, vel = arrive_rollout(
            tree.pos[node],
            tree.vel[node],
            goal_xy,
            n,
            cfg.integration_step_s,
            cfg.max_speed_mps,
            cfg.max_accel_mps2,
            cfg.brake_mps2,
        )
        at_goal = (np.hypot(*(pos - goal_xy).T) <= cfg.goal_tolerance_m) & (
            np.hypot(vel[:, 0], vel[:, 1]) <= cfg.goal_speed_mps
        )
        hits = np.flatnonzero(at_goal)
        if hits.size == 0:
            return -1
        cut = int(hits[0]) + 1
        times = tree.t[node] + cfg.integration_step_s * np.arange(1, cut + 1, dtype=np.float64)
        if not bool(np.all(checker.valid(pos[:cut], times))):
            return -1
        return tree.add(node, pos[:cut], vel[:cut], cfg.integration_step_s)

    def _search(
        self,
        p0: FloatArray,
        v0: FloatArray,
        goal_xy: FloatArray,
        field: ArrivalField,
        checker: CollisionChecker,
        rng: np.random.Generator,
        budget: int,
    ) -> tuple[Trajectory | None, int, int]:
        cfg = self.cfg
        dt = cfg.integration_step_s
        n_steps = max(1, round(cfg.control_duration_s / dt))
        tree = _Tree(p0, v0)
        t_start = float(field.time_at(p0[None, :])[0])
        heap: list[tuple[float, int]] = [(cfg.heuristic_weight * t_start, 0)]
        visited: set[tuple[int, int, int]] = set()
        promising = np.argwhere(field.time_s <= cfg.promising_slack * t_start + 1.0)
        cell_origin = field.origin_xy_m + 0.5 * field.resolution_m
        expansions = 0
        goal_node = -1
        while expansions < budget and goal_node < 0:
            toward: FloatArray | None = None
            if len(tree.pos) > 1 and rng.random() < cfg.exploration_probability and promising.size:
                iy, ix = promising[int(rng.integers(promising.shape[0]))]
                sample = cell_origin + field.resolution_m * np.array([ix, iy], dtype=np.float64)
                node = tree.nearest(sample)
                toward = sample
            elif heap:
                _, node = heapq.heappop(heap)
            else:
                break
            expansions += 1
            targets, arrive = self._controls(tree.pos[node], field, toward, rng)
            pos, vel = rollout(
                tree.pos[node],
                tree.vel[node],
                targets,
                arrive,
                goal_xy,
                n_steps,
                dt,
                cfg.max_speed_mps,
                cfg.max_accel_mps2,
                cfg.brake_mps2,
            )
            times = tree.t[node] + dt * np.arange(1, n_steps + 1, dtype=np.float64)
            ok = checker.valid(pos, times[None, :])
            dist_goal = np.hypot(pos[..., 0] - goal_xy[0], pos[..., 1] - goal_xy[1])
            at_goal = (dist_goal <= cfg.goal_tolerance_m) & (np.hypot(vel[..., 0], vel[..., 1]) <= cfg.goal_speed_mps)
            reach = at_goal & np.cumprod(ok, axis=1).astype(bool)
            hit_rows = np.flatnonzero(reach.any(axis=1))
            if hit_rows.size:
                k = int(hit_rows[0])
                cut = int(np.flatnonzero(reach[k])[0]) + 1
                goal_node = tree.add(node, pos[k, :cut], vel[k, :cut], dt)
                break
            rows = np.flatnonzero(ok.all(axis=1))
            if rows.size == 0:
                continue
            ends = pos[rows, -1]
            h = field.time_at(ends)
            cells = np.floor(ends / cfg.visited_cell_m).astype(np.int64)
            t_bin = math.floor(times[-1] / cfg.visited_time_s)
            best_child, best_h = -1, math.inf
            for r, k in enumerate(rows.tolist()):
                key = (int(cells[r, 0]), int(cells[r, 1]), t_bin)
                if key in visited or not math.isfinite(float(h[r])):
                    continue
                visited.add(key)
                child = tree.add(node, pos[k], vel[k], dt)
                heapq.heappush(heap, (tree.t[child] + cfg.heuristic_weight * float(h[r]), child))
                if float(h[r]) < best_h:
                    best_child, best_h = child, float(h[r])
            if best_child >= 0:
                goal_node = self._connect(tree, best_child, goal_xy, checker)
        if goal_node < 0:
            return None, expansions, len(tree.pos)
        branch = tree.branch(goal_node)[1:]
        seg_p = np.vstack([tree.seg_p[i] for i in branch])
        seg_v = np.vstack([tree.seg_v[i] for i in branch])
        return trajectory_from_samples(p0, v0, seg_p, seg_v, dt), expansions, len(tree.pos)
