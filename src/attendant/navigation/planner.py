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
   ``T <= promising_slack * T(start) + 1 s``) and the nearest node is expanded towards it
   (:mod:`attendant.navigation.planner_search`, nodes kept in
   :class:`~attendant.navigation.planner_tree.SearchTree`).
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
   ``refine_time_slack`` slower (:mod:`attendant.navigation.planner_refinement`).

Standing people (slower than ``static_person_speed_mps``) are also drawn into the
field's map, so the field leads around them as around furniture, and they are avoided
at all times (walking people only up to ``prediction_horizon_s``).

Replanning each cycle is warm-started from the tail of the previous trajectory (from
the sample nearest the robot): the tail itself, with the robot's offset in position
and velocity blended away over ``reuse_blend_s``, and the tail shortcut, string-pulled
and re-timed from the current state; the faster valid one is the warm plan. It is kept unless the
new search's result is faster by more than ``warm_start_hysteresis``; the tree's
search budget is cut to ``warm_expansions`` when the warm plan is valid
(:mod:`attendant.navigation.planner_warm_start`).

Parameters are those of :class:`~attendant.navigation.planner_config.PlannerConfig`; this
module holds the planner itself (:class:`KinodynamicPlanner`: field cache, checks of start
and goal, choice among the tree's, the refined and the warm plan).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.navigation.arrival_field import ArrivalField, arrival_time_field
from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.navigation.errors import GoalEnclosed, NoPathFound, StartInCollision
from attendant.navigation.planner_config import PlannerConfig
from attendant.navigation.planner_refinement import (
    pull_polyline,
    pursuit_timing,
    refine_trajectory,
    segment_clear,
    shortcut_polyline,
    trajectory_from_samples,
)
from attendant.navigation.planner_search import grow_tree
from attendant.navigation.planner_warm_start import warm_candidate
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray, Pose2D, Twist2D
from attendant.world.grid import OccupancyGrid

__all__ = [
    "KinodynamicPlanner",
    "PlanStats",
    "PlannerConfig",
    "pull_polyline",
    "pursuit_timing",
    "segment_clear",
    "shortcut_polyline",
    "trajectory_from_samples",
]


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
        fresh: ArrivalField | None
        try:
            fresh = arrival_time_field(marked, goal, cfg.field_config())
        except GoalEnclosed:
            if not keep:
                raise
            fresh = None  # the people's discs wall the goal in: the field without them, as below
        if fresh is None or (
            keep and start_xy_m is not None and not np.isfinite(fresh.time_at(np.reshape(start_xy_m, (1, 2)))[0])
        ):
            # The discs close every way through the field; the tree may still find a gap.
            key = ()
            fresh = arrival_time_field(grid, goal, cfg.field_config())
        f = fresh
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
        result start at 0 (now); positions are in the map frame (m), sampled every
        ``integration_step_s``. The start velocity is rotated into the map frame and capped
        at ``max_speed_mps``. Plans keep a map clearance of::

            c = min(robot_radius_m + map_margin_m, clearance(start), clearance(goal))

        (so that a start or goal already closer to the map can still be left or reached) and
        the gap ``robot_radius_m + radius + person_margin_m`` to every predicted person.

        Three candidates compete: the warm plan ``W`` from the previous trajectory
        (:func:`~attendant.navigation.planner_warm_start.warm_candidate`), the tree's plan ``P``
        (:func:`~attendant.navigation.planner_search.grow_tree`, with ``warm_expansions``
        expansions if ``W`` exists, else ``max_expansions``) and its refinement ``R``
        (:func:`~attendant.navigation.planner_refinement.refine_trajectory`). With ``L`` the
        length (m) and ``D`` the duration (s) of a trajectory, ``R`` replaces ``P`` when::

            L(R) < L(P)  and  D(R) <= (1 + refine_time_slack) * D(P),

        and ``W`` replaces the result ``B`` unless ``D(B) < (1 - warm_start_hysteresis) * D(W)``.
        The winner is kept for the next call's warm start and reported in :attr:`last_stats`.

        Raises :class:`~attendant.navigation.errors.EmptyMapError`,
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

        warm = None if self._previous is None else warm_candidate(cfg, self._previous, p0, v0, goal_xy, checker)
        budget = cfg.warm_expansions if warm is not None else cfg.max_expansions
        tree_traj, expansions, nodes = grow_tree(cfg, p0, v0, goal_xy, field, checker, rng, budget)
        source = "tree"
        best = tree_traj
        if tree_traj is not None:
            refined = refine_trajectory(cfg, tree_traj, p0, v0, goal_xy, checker)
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
