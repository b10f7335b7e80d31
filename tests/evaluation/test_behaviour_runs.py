"""The behaviour evaluations: the waiting position over a scenario, the follow demo, the bench."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from attendant.errors import AttendantError
from attendant.evaluation.behaviour.bench import RESOLUTION_M, behaviour_bench, bench_room
from attendant.evaluation.behaviour.follow import DT_S, follow_demo, scripted_walk
from attendant.evaluation.behaviour.waiting import solve_waiting_position
from attendant.world.scenario import Scenario, Sit, Walk, load_scenario, resolve_scenario, shipped_scenarios


def _scenario(name: str) -> Scenario:
    return load_scenario(resolve_scenario(name))


def test_the_waiting_position_of_a_seated_target() -> None:
    notes: list[str] = []
    solved = solve_waiting_position(_scenario("scenario4"), notes.append)
    fig = solved.figures
    assert notes == [] and solved.result.found and fig["found"] is True
    assert (fig["target_x_m"], fig["target_y_m"]) == (round(solved.target.x_m, 3), round(solved.target.y_m, 3))
    assert fig["distance_to_target_m"] == pytest.approx(
        math.hypot(fig["x_m"] - solved.target.x_m, fig["y_m"] - solved.target.y_m), abs=2e-3
    )
    assert fig["score"] == pytest.approx(fig["f_ob"] * fig["f_pos"] * fig["f_sd"], abs=1e-3)
    assert fig["min_distance_to_others_m"] >= 1.2 and len(solved.others) >= 1
    assert fig["compute_ms"] > 0 and fig["first_call_ms"] > 0 and fig["candidates"] > 0


def test_a_target_that_does_not_end_seated_has_no_waiting_position() -> None:
    scenario = _scenario("scenario1")
    target = scenario.target
    walk_only = dataclasses.replace(target, script=tuple(a for a in target.script if not isinstance(a, Sit)))
    with pytest.raises(AttendantError, match="does not end seated"):
        solve_waiting_position(dataclasses.replace(scenario, target=walk_only), lambda _m: None)


def test_the_follow_demo_keeps_about_a_metre_behind() -> None:
    demo = follow_demo(_scenario("scenario1"), dwell_s=3.0)
    fig = demo.figures
    assert fig["steps"] == len(demo.trace.stamps_s)
    assert demo.trace.stamps_s[1] == pytest.approx(DT_S)
    assert fig["median_distance_walking_m"] == pytest.approx(1.0, abs=0.1)
    assert fig["holding_at_end"] is True and bool(demo.trace.holding[-1])
    assert 0 <= demo.snapshot < fig["steps"] and not demo.trace.holding[demo.snapshot]


def test_the_scripted_walk_is_the_scripts_opening_walks() -> None:
    scenario = _scenario("scenario1")
    waypoints, speed = scripted_walk(scenario)
    walks: list[tuple[float, float]] = []
    for action in scenario.target.script:
        if not isinstance(action, Walk):
            break
        walks.extend(action.waypoints_xy_m)
    start = scenario.target.start
    assert np.allclose(waypoints, [(start.x_m, start.y_m), *walks]) and speed > 0
    seated_first = dataclasses.replace(
        scenario.target, script=tuple(a for a in scenario.target.script if not isinstance(a, Walk))
    )
    with pytest.raises(AttendantError, match="does not start with a walk"):
        scripted_walk(dataclasses.replace(scenario, target=seated_first))


def test_the_bench_room_and_figures() -> None:
    room = bench_room()
    assert room.grid.resolution_m == RESOLUTION_M and room.grid.data.shape == (200, 200)
    out = behaviour_bench(2)
    assert out["repeats"] == 2 and out["area_m"] == 8.0 and out["cells"] == 160 * 160
    assert set(out["shipped_scenarios_ms_median"]) == {p.stem for p in shipped_scenarios()}
    for key in ("waiting_position_ms_median", "waiting_position_occluded_ms_median", "follower_step_us_median"):
        assert out[key] > 0
