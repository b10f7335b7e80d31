"""OMPL's RRT* in space-time on the planning benchmark's problems, judged like our planner.

RRT* (OMPL, optional) plans in space-time (:mod:`attendant.evaluation.navigation.ompl_space_time`),
so that it sees the people where they will be. The solution is executed as validated:
its rest-to-rest edges at the times of its states. Its budget is wall-clock time per problem.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from attendant.evaluation.navigation.length_reference import LengthReference
from attendant.evaluation.navigation.plan_scores import ColdResult, median_p95, score_trajectory, summary
from attendant.evaluation.navigation.problems import PlanningProblem
from attendant.evaluation.navigation.rest_to_rest import scheduled_trajectory
from attendant.navigation.planner import PlannerConfig


def run_rrtstar(
    problems: Sequence[PlanningProblem],
    refs: Sequence[LengthReference],
    cfg: PlannerConfig,
    budgets_s: Sequence[float],
    seed: int,
) -> tuple[dict[str, Any], list[ColdResult]]:
    """OMPL's RRT* in space-time on every problem, ``budgets_s[i]`` of wall-clock time (s) for problem ``i``.

    OMPL's random generator is seeded with ``seed + 1``. Returns the summary and
    per-problem results; without OMPL ``{"available": False, "reason": ...}`` and no results.
    """
    try:
        from ompl import base as ob
        from ompl import util as ou
    except ImportError as exc:
        return {"available": False, "reason": f"OMPL is not installed ({exc}); pip install ompl==2.0.1"}, []
    from attendant.evaluation.navigation.ompl_space_time import rrtstar_people_model, space_time_problem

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
        st = space_time_problem(prob, ref, cfg)
        t0, c0 = time.perf_counter(), time.thread_time()
        st.planner.solve(ob.timedPlannerTerminationCondition(budget_s))
        traj = None
        if st.pdef.hasExactSolution():
            path = st.pdef.getSolutionPath()
            states = np.array([[path.getState(j)[k] for k in range(3)] for j in range(path.getStateCount())])
            traj = scheduled_trajectory(states[:, :2], states[:, 2] / st.scale, cfg)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
        times.append(1e3 * wall)
        cpu_times.append(1e3 * cpu)
        sc = score_trajectory(traj, prob.goal, st.checker, cfg) if traj is not None else None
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
        del st
    out = summary(ok_all, times, cpu_times, ratios, map_gaps, people_gaps)
    out.update(median_p95("cold_plan_ms", times))
    out.update(median_p95("cold_plan_cpu_ms", cpu_times))
    out["available"] = True
    out["people_model"] = rrtstar_people_model()
    out["budget_ms_median"] = 1e3 * float(np.median(budgets_s)) if len(budgets_s) else None
    return out, per_problem
