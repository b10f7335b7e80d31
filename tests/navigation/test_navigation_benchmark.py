"""The planning benchmark: its reference, the rest-to-rest edges, the space-time RRT* and the figures."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
from nav_test_maps import room

from attendant.evaluation.navigation import benchmark, rest_to_rest, rrtstar
from attendant.evaluation.navigation.length_reference import length_reference
from attendant.evaluation.navigation.plan_scores import ColdResult, paired_comparison
from attendant.evaluation.navigation.problems import PlanningProblem
from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.types import Pose2D


def test_paired_comparison_counts_only_problems_both_solved() -> None:
    ours = [ColdResult(1.0, 5.0, 0.01), ColdResult(1.1, 6.0, 0.02), ColdResult(None, None, 0.03)]
    theirs = [ColdResult(1.05, 6.0, 0.01), ColdResult(None, None, 0.02), ColdResult(1.2, 7.0, 0.03)]
    out = paired_comparison(ours, theirs)
    assert out["problems"] == 3 and out["both_succeeded"] == 1
    assert out["ours_success_rate"] == out["rrtstar_success_rate"] == 2 / 3
    assert out["ours_length_ratio_median"] == 1.0 and out["rrtstar_length_ratio_median"] == 1.05
    assert out["ours_shorter_fraction"] == 1.0 and out["ours_faster_fraction"] == 1.0
    assert out["rrtstar_faster_fraction"] == 0.0
    assert out["duration_ratio_median"] == 5.0 / 6.0


# --- the reference, the rest-to-rest edges and the space-time RRT* ------------------------------

LOOP = benchmark.loop_planner_config()

needs_ompl = pytest.mark.skipif(
    importlib.util.find_spec("ompl") is None,
    reason="OMPL is not installed (the peers extra: pip install -e '.[peers]')",
)


def test_the_benchmark_runs_the_closed_loops_planner_settings() -> None:
    from attendant.system.build import build_attendant
    from attendant.system.config import AttendantConfig

    att = build_attendant(room(), (), AttendantConfig(adaptive=False, localize=False), Pose2D(1.0, 1.0, 0.0))
    assert att.planner.cfg == LOOP  # what the closed loop plans with
    assert LOOP.max_expansions == 120 and LOOP.max_speed_mps == 1.5 and LOOP.map_margin_m == 0.15


def test_the_length_reference_is_the_shortest_path_for_the_footprint() -> None:
    grid = room(8.0, 5.0, boxes=False)
    goal = Pose2D(6.5, 2.5, 0.0)
    free = length_reference(grid, goal, [], LOOP)
    # straight and slanted runs: the distance into the goal's 0.1 m disc
    assert free.length_from(1.5, 2.5) == pytest.approx(5.0 - LOOP.goal_tolerance_m, abs=0.005)
    assert free.length_from(1.5, 1.5) == pytest.approx(math.hypot(5.0, 1.0) - LOOP.goal_tolerance_m, abs=0.005)
    # a standing person midway: tangent, arc of the keep-out circle (0.3 + 0.3 + 0.15 m), tangent
    standing = length_reference(grid, goal, [PredictedPerson(4.0, 2.5, 0.0, 0.0, 0.3)], LOOP)
    a, r = 2.5, 0.75
    detour = 2 * math.sqrt(a * a - r * r) + r * (math.pi - 2 * math.acos(r / a)) - LOOP.goal_tolerance_m
    assert standing.length_from(1.5, 2.5) == pytest.approx(detour, abs=0.025)
    # walking people are not in it (waiting for them costs no length); off the free space it is infinite
    walking = length_reference(grid, goal, [PredictedPerson(4.0, 2.5, 1.0, 0.0, 0.3)], LOOP)
    assert walking.length_from(1.5, 2.5) == pytest.approx(free.length_from(1.5, 2.5))
    assert math.isinf(free.length_from(0.2, 2.5))  # 0.15 m from the wall, inside the 0.45 m clearance


def test_rest_to_rest_edges_take_exactly_their_time_within_the_limits() -> None:
    d = 3.0
    fastest = rest_to_rest.rest_to_rest_min_time(d, LOOP)
    assert fastest == pytest.approx(d / LOOP.max_speed_mps + LOOP.max_speed_mps / LOOP.max_accel_mps2)
    for duration in (fastest, fastest + 2.0):
        t = np.linspace(0.0, duration, 2001)
        s, v = rest_to_rest.rest_to_rest_profile(d, duration, t, LOOP)
        assert s[0] == 0.0 and s[-1] == pytest.approx(d) and v[0] == 0.0 and v[-1] == pytest.approx(0.0, abs=1e-9)
        assert v.max() <= LOOP.max_speed_mps + 1e-9
        assert np.abs(np.diff(v) / np.diff(t)).max() <= LOOP.max_accel_mps2 + 1e-6
        assert np.all(np.diff(s) >= -1e-12)


def test_an_edge_is_valid_only_forward_in_time_within_the_limits_and_clear_of_people() -> None:
    grid = room(8.0, 5.0, boxes=False)
    a, b = (1.5, 2.5), (6.5, 2.5)
    empty = CollisionChecker.build(grid, [], 0.3, 0.45, 0.15, 8.0, 0.2)
    slowest_ok = rest_to_rest.rest_to_rest_min_time(5.0, LOOP)
    assert rest_to_rest.edge_valid(empty, a, b, 0.0, slowest_ok + 0.01, LOOP)
    assert not rest_to_rest.edge_valid(empty, a, b, 0.0, slowest_ok - 0.1, LOOP)  # too fast for the limits
    assert not rest_to_rest.edge_valid(empty, b, a, 5.0, 1.0, LOOP)  # backwards in time
    # a person crossing the segment's middle at 2 s: the edge that passes there then is invalid,
    # the same edge 10 s later is valid (the walker has gone by)
    crossing = CollisionChecker.build(grid, [PredictedPerson(4.0, 0.5, 0.0, 1.0, 0.3)], 0.3, 0.45, 0.15, 20.0, 0.2)
    duration = slowest_ok + 0.01  # the profile is symmetric: the middle at half time
    assert not rest_to_rest.edge_valid(crossing, a, b, 2.0 - duration / 2, 2.0 + duration / 2, LOOP)
    assert rest_to_rest.edge_valid(crossing, a, b, 10.0, 10.0 + duration, LOOP)


def test_a_schedule_becomes_a_trajectory_through_its_waypoints_at_its_times() -> None:
    pts = np.array([[1.0, 1.0], [3.0, 1.0], [3.0, 2.0]])
    times = np.array([0.0, 4.0, 7.0])
    traj = rest_to_rest.scheduled_trajectory(pts, times, LOOP)
    for p, t in zip(pts, times, strict=True):
        k = int(np.argmin(np.abs(traj.t_s - t)))
        assert traj.t_s[k] == pytest.approx(t) and np.allclose(traj.positions[k], p)
        assert np.allclose(traj.velocities[k], 0.0)
    assert np.hypot(traj.vx_mps, traj.vy_mps).max() <= LOOP.max_speed_mps + 1e-9
    assert traj.length_m == pytest.approx(3.0)


def _crossing_problem() -> PlanningProblem:
    """A room with a person walking across the straight way a little after the robot would pass."""
    grid = room(8.0, 5.0, boxes=False)
    walker = PredictedPerson(4.0, 4.3, 0.0, -0.8, 0.3)  # crosses y = 2.5 at about 2.2 s
    return PlanningProblem("room", grid, Pose2D(1.5, 2.5, 0.0), Pose2D(6.5, 2.5, 0.0), (walker,))


@needs_ompl
def test_space_time_rrtstar_sees_the_walker_where_it_will_be() -> None:
    prob = _crossing_problem()
    checker = CollisionChecker.build(prob.grid, prob.people, 0.3, 0.45, 0.15, 8.0, 0.2)
    fastest = rest_to_rest.rest_to_rest_min_time(5.0, LOOP)
    # straight at full speed meets the walker (seen frozen where it starts, the way would look clear)
    assert not rest_to_rest.edge_valid(checker, (1.5, 2.5), (6.5, 2.5), 0.0, fastest + 0.01, LOOP)
    assert checker.valid_point(4.0, 2.5, 0.0)
    ref = prob.length_reference(LOOP)
    out, per_problem = rrtstar.run_rrtstar([prob], [ref], LOOP, [0.3], seed=0)
    assert out["available"] and "space-time" in out["people_model"]
    assert out["success_rate"] == 1.0 and per_problem[0].ratio is not None
    assert per_problem[0].ratio >= 1.0 - 0.01  # never shorter than the lower bound (up to the grid)
    assert out["min_people_gap_m"] >= LOOP.person_margin_m - 1e-9  # it kept clear of the walker in time


@needs_ompl
def test_the_benchmark_reports_cold_and_warm_plans_and_both_rrtstar_budgets() -> None:
    out = benchmark.run_planning_benchmark(1, 0, 1, 0.02, True)
    ours, rrt = out["ours"], out["rrtstar"]
    for key in ("success_rate", "cold_plan_ms_median", "length_ratio_median"):
        assert key in ours and key in rrt and key in out["rrtstar_fixed_budget"]
    assert ours["plans"] == 3 and ours["warm_replans"]["plans"] >= 1
    assert rrt["budget_ms_median"] == pytest.approx(ours["cold_plan_ms_median"])
    assert "space-time" in rrt["people_model"] and out["cold_plans_vs_rrtstar"]["problems"] == 3
    assert "120 expansions" in out["planner_settings"]


def test_without_ompl_rrtstar_is_reported_unavailable(monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_ompl(name: str, *args: object, **kwargs: object) -> object:
        if name == "ompl" or name.startswith("ompl."):
            raise ImportError("No module named 'ompl'")
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", no_ompl)
    prob = _crossing_problem()
    out, per_problem = rrtstar.run_rrtstar([prob], [prob.length_reference(LOOP)], LOOP, [0.01], seed=0)
    assert out["available"] is False and "not installed" in out["reason"] and per_problem == []
