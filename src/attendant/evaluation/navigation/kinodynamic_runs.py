"""Our kinodynamic planner on the planning benchmark's problems: a cold plan, then warm replans.

The planner runs with the closed loop's settings: a cold plan from rest, then warm
replans while the robot moves ``REPLAN_STEP_S`` along each plan and the people move on at
their constant velocity; cold plans and warm replans are reported apart.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from attendant.evaluation.navigation.length_reference import LengthReference
from attendant.evaluation.navigation.plan_scores import ColdResult, median_p95, score_trajectory, summary
from attendant.evaluation.navigation.problems import PlanningProblem
from attendant.navigation.collision import PredictedPerson
from attendant.navigation.errors import PlanningError
from attendant.navigation.planner import KinodynamicPlanner, PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import Pose2D, Twist2D

REPLAN_STEP_S = 0.2
"""The robot moves this long along each plan before the next warm replan (s)."""


def run_ours(
    problems: Sequence[PlanningProblem],
    refs: Sequence[LengthReference],
    cfg: PlannerConfig,
    seed: int,
    replans: int,
) -> tuple[dict[str, Any], list[ColdResult]]:
    """Our planner on every problem: one cold plan, then ``replans`` warm replans ``REPLAN_STEP_S`` apart.

    Problem ``i`` plans with ``np.random.default_rng([seed, i])``. Returns the summary (top
    level: the cold plans; ``warm_replans``: the replans; ``winning_candidate_counts``: how
    often each kind of candidate won) and, per problem, the cold plan's :class:`ColdResult`.
    A replan's length ratio is over the reference from where it starts.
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

    def summarise(r: dict[str, list[Any]]) -> dict[str, Any]:
        return summary(r["ok"], r["ms"], r["cpu"], r["ratio"], r["map"], r["people"])

    out = summarise(rows[False])
    out.update(median_p95("cold_plan_ms", rows[False]["ms"]))
    out.update(median_p95("cold_plan_cpu_ms", rows[False]["cpu"]))
    out["warm_replans"] = summarise(rows[True])
    out["winning_candidate_counts"] = sources
    return out, cold
