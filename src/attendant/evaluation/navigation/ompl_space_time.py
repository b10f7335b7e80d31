"""OMPL's RRT* set up on a planning benchmark problem in space-time (the optional peer's adaptor).

States are ``(x, y, tau)`` with ``tau = TIME_WEIGHT * v_max * t`` (m). An edge is driven
rest to rest along its straight segment in exactly its time span
(:mod:`attendant.evaluation.navigation.rest_to_rest`), and the motion validator checks
that motion at the times it passes each point against the map and the people predicted
at constant velocity (the same :class:`CollisionChecker` rule as our planner). The goal
is the disc of ``goal_tolerance_m`` around the goal at any time the robot could get there.

This module imports OMPL when it is imported: import it only once OMPL is known to be
installed (:func:`attendant.evaluation.navigation.rrtstar.run_rrtstar` does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from attendant.evaluation.navigation.length_reference import LengthReference
from attendant.evaluation.navigation.problems import PlanningProblem
from attendant.evaluation.navigation.rest_to_rest import EDGE_CHECK_STEP_S, edge_valid
from attendant.navigation.collision import CollisionChecker
from attendant.navigation.planner import PlannerConfig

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

if TYPE_CHECKING:
    # OMPL ships no type stubs, so its classes are Any, which a subclass may not be under
    # mypy --strict: the type checker sees the part of the two base classes used here.

    class _MotionValidator:
        """``ompl.base.MotionValidator``: decides whether the motion between two states is valid."""

        def __init__(self, si: Any) -> None: ...

    class _GoalSampleableRegion:
        """``ompl.base.GoalSampleableRegion``: a goal region that can be sampled."""

        def __init__(self, si: Any) -> None: ...

        def setThreshold(self, threshold: float) -> None: ...

else:
    _MotionValidator = ob.MotionValidator
    _GoalSampleableRegion = ob.GoalSampleableRegion


def rrt_time_horizon_s(reference_m: float, cfg: PlannerConfig) -> float:
    """The end of RRT*'s time axis (s) for a problem whose reference length is ``reference_m`` (m)."""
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


@dataclass(frozen=True, eq=False)
class SpaceTimeProblem:
    """RRT* set up on one problem.

    Attributes:
        planner: OMPL's ``RRTstar``, set up.
        pdef: its ``ProblemDefinition`` (the solution path is read from it).
        checker: the (x, y, t) checker of the problem's map and people.
        scale: ``tau`` per second of time (m/s).
        keep_alive: every other Python-side object OMPL holds pointers to, kept alive as long as this.
    """

    planner: Any
    pdef: Any
    checker: CollisionChecker
    scale: float
    keep_alive: tuple[Any, ...]


def space_time_problem(prob: PlanningProblem, ref: LengthReference, cfg: PlannerConfig) -> SpaceTimeProblem:
    """OMPL's space information, problem definition and RRT* for ``prob`` in space-time (see the module doc)."""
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
    class EdgeValidator(_MotionValidator):
        def checkMotion(self, s1: Any, s2: Any, *_last_valid: Any) -> bool:
            return edge_valid(checker, (s1[0], s1[1]), (s2[0], s2[1]), s1[2] / scale, s2[2] / scale, cfg)

    class GoalDisc(_GoalSampleableRegion):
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
    return SpaceTimeProblem(planner, pdef, checker, scale, (si, space, validator, goal, objective, start))
