"""Planning benchmark: seeded problems on the shipped map (and variants), our planner vs OMPL's RRT*.

Problems: start, goal and 0-3 people (standing, or walking at constant velocity) on the
corridor map of the shipped scenarios, the corridor with every scenario's seats drawn in,
and the corridor with seeded box clutter (:mod:`attendant.evaluation.navigation.problems`).

Our planner runs with the closed loop's settings (``AttendantConfig().planner``, as
:func:`attendant.system.build.build_attendant` configures it): a cold plan from rest,
then ``replans`` warm replans while the robot moves 0.2 s along each plan; cold plans and
warm replans are reported apart (:mod:`attendant.evaluation.navigation.kinodynamic_runs`).

RRT* (OMPL, optional) plans in space-time, so that it sees the people where they will be:
states ``(x, y, tau)`` with ``tau = TIME_WEIGHT * v_max * t``; an edge is driven rest to
rest along its straight segment in exactly its time span (accelerating and braking at
``a_max``, never faster than ``v_max``; edges that cannot are invalid), and the motion
validator checks that motion at the times it passes each point against the map and the
people predicted at constant velocity (the same :class:`CollisionChecker` rule as our
planner). The solution is executed as validated. Its budget is wall-clock time: on each
problem the time our cold plan took there (like for like), and a fixed longer budget
(:mod:`attendant.evaluation.navigation.rrtstar`, the OMPL adaptor
:mod:`attendant.evaluation.navigation.ompl_space_time`, the edges
:mod:`attendant.evaluation.navigation.rest_to_rest`).

Every trajectory of either planner is judged by the same (x, y, t) checker
(:mod:`attendant.evaluation.navigation.plan_scores`). Length
ratios are over a reference neither planner computes: the shortest path for the
footprint with the same map clearance, around the map and the standing people, from the
start into the goal's tolerance disc (fast marching at uniform speed on a grid twice as
fine as the map, :func:`~attendant.evaluation.navigation.length_reference.length_reference`). Walking people are left out of it (waiting for
them costs no length), so it is a lower bound of every valid path's length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from attendant.evaluation.navigation.kinodynamic_runs import run_ours
from attendant.evaluation.navigation.length_reference import REFERENCE_REFINE
from attendant.evaluation.navigation.plan_scores import paired_comparison
from attendant.evaluation.navigation.problems import benchmark_maps, make_problems
from attendant.evaluation.navigation.rrtstar import run_rrtstar
from attendant.navigation.planner import PlannerConfig


def loop_planner_config() -> PlannerConfig:
    """The planner settings of the closed loop (``AttendantConfig().planner``)."""
    from attendant.system.config import AttendantConfig

    return AttendantConfig().planner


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
