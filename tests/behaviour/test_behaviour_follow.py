"""Following 1.0 m behind (Sec. III-C-1): the destination, the hold rule, smoothing, feasibility."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from attendant.behaviour.follow import FollowConfig, Follower, FollowerState, follow_goal, goal_behind
from attendant.behaviour.rollout import follow_rollout, walk_positions
from attendant.types import Pose2D, Track
from attendant.world.grid import OCCUPIED, OccupancyGrid

RES = 0.05


def track(x: float, y: float, vx: float, vy: float, yaw: float = 0.0, stamp: float = 0.0) -> Track:
    return Track(1, stamp, "map", x, y, vx, vy, yaw, np.eye(5))


def test_destination_is_one_metre_behind_along_the_motion_facing_the_person() -> None:
    cfg = FollowConfig()
    target = track(5.0, 2.0, 0.6, 0.8)
    goal = follow_goal(target, Pose2D(0.0, 0.0, 0.0), cfg)
    assert goal is not None
    assert goal.x_m == pytest.approx(5.0 - 0.6)
    assert goal.y_m == pytest.approx(2.0 - 0.8)
    assert goal.yaw_rad == pytest.approx(math.atan2(0.8, 0.6))


def test_holds_while_the_person_steps_within_one_metre() -> None:
    cfg = FollowConfig()
    robot = Pose2D(0.5, 0.0, 0.0)
    assert follow_goal(track(1.0, 0.5, -1.0, 0.0), robot, cfg) is None  # walking towards the robot
    assert follow_goal(track(1.0, 0.5, 0.0, 0.0), robot, cfg) is None  # standing
    assert follow_goal(track(1.6, 0.0, -1.0, 0.0), robot, cfg) is not None  # outside the radius
    # Walking away from the robot, which caught up a little: no hold, the goal is 1 m behind.
    away = follow_goal(track(1.4, 0.0, 1.0, 0.0), robot, cfg)
    assert away is not None and (away.x_m, away.y_m) == pytest.approx((0.4, 0.0))


def test_stopped_person_uses_body_yaw_then_last_motion() -> None:
    cfg = FollowConfig()
    still = track(5.0, 5.0, 0.0, 0.05, yaw=math.pi / 2)
    goal = follow_goal(still, Pose2D(0.0, 0.0, 0.0), cfg)
    assert goal is not None
    assert (goal.x_m, goal.y_m) == pytest.approx((5.0, 4.0))
    follower = Follower(cfg)
    state = follower.step(FollowerState(), track(5.0, 5.0, 1.0, 0.0), Pose2D(0.0, 5.0), 0.0).state
    step = follower.step(state, still, Pose2D(0.0, 5.0), 0.1)
    assert step.goal is not None
    assert (step.goal.x_m, step.goal.y_m) == pytest.approx((4.0, 5.0))  # last motion, not the yaw


def test_hold_hysteresis() -> None:
    cfg = FollowConfig(hold_radius_m=1.0, release_margin_m=0.1)
    follower = Follower(cfg)
    robot = Pose2D(0.0, 0.0, 0.0)
    state = FollowerState()
    held = []
    for k, x in enumerate([1.5, 0.95, 1.05, 1.09, 1.12, 1.05]):  # a person walking across, 0.3 m/s
        step = follower.step(state, track(x, 0.0, 0.0, 0.3), robot, 0.1 * k)
        state = step.state
        held.append(step.goal is None)
    assert held == [False, True, True, True, False, False]


def test_a_standing_target_keeps_the_hold_until_stopped_release_m() -> None:
    # the robot stood aside from a stopped person's line: it is not drawn back onto it
    cfg = FollowConfig(hold_radius_m=1.0, release_margin_m=0.1, stopped_release_m=1.6)
    follower = Follower(cfg)
    robot = Pose2D(0.0, 0.0, 0.0)
    state = FollowerState()
    held = []
    for k, (x, vx) in enumerate([(0.95, 0.0), (1.2, 0.0), (1.55, 0.05), (1.65, 0.0), (1.2, 0.0), (0.9, 0.0)]):
        step = follower.step(state, track(x, 0.0, vx, 0.0), robot, 0.1 * k)
        state = step.state
        held.append(step.goal is None)
    assert held == [True, True, True, False, False, True]
    # a target walking on from within the hold is released at the usual margin
    walking = follower.step(FollowerState(holding=True), track(1.2, 0.0, 0.0, 0.5), robot, 1.0)
    assert walking.goal is not None


def test_direction_smoothing_is_first_order() -> None:
    cfg = FollowConfig(direction_time_constant_s=0.4)
    follower = Follower(cfg)
    robot = Pose2D(-3.0, 0.0, 0.0)
    state = follower.step(FollowerState(), track(0.0, 0.0, 1.0, 0.0), robot, 0.0).state
    step = follower.step(state, track(0.0, 0.0, 0.0, 1.0), robot, 0.025)  # a sudden 90 deg turn
    alpha = 1.0 - math.exp(-0.025 / 0.4)
    assert step.state.direction_rad == pytest.approx(alpha * math.pi / 2)
    assert step.goal is not None
    assert step.goal.distance_to(Pose2D(0.0, 0.0)) == pytest.approx(1.0)


def test_goal_pushed_out_of_an_obstacle_onto_free_ground() -> None:
    data = np.zeros((100, 100), dtype=np.int8)
    data[:, :30] = OCCUPIED  # a wall whose face is at x = 1.5 m
    grid = OccupancyGrid(data, RES)
    cfg = FollowConfig()
    target = track(2.0, 2.5, 1.0, 0.0)  # walking away from the wall: 1 m behind is inside it
    goal = goal_behind(target, 0.0, cfg, grid)
    xy = np.array([[goal.x_m, goal.y_m]])
    assert grid.is_free(xy)[0]
    assert grid.clearance_m(xy)[0] - 0.5 * RES >= cfg.clearance_m
    assert cfg.min_distance_m - 1e-9 <= goal.distance_to(target.pose) <= cfg.distance_m + 1e-9
    assert goal.yaw_rad == pytest.approx(math.atan2(target.y_m - goal.y_m, target.x_m - goal.x_m))
    free_goal = goal_behind(track(5.0, 2.5, 1.0, 0.0), 0.0, cfg, grid)
    assert (free_goal.x_m, free_goal.y_m) == pytest.approx((4.0, 2.5))


def test_rollout_keeps_one_metre_behind_through_a_gentle_turn() -> None:
    dt = 0.025
    walk = walk_positions(np.array([[2.0, 2.6], [7.0, 2.5], [10.2, 1.9]]), 1.0, dt, dwell_s=2.0)
    trace = follow_rollout(Follower(FollowConfig()), walk, Pose2D(1.0, 2.6, 0.0), dt)
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    walking = trace.stamps_s < 8.2
    assert not trace.holding[walking].any()  # catching up round the turn does not make it hold
    assert gap[walking].min() >= 0.95
    assert np.median(gap[walking & (trace.stamps_s > 4.0)]) == pytest.approx(1.0, abs=0.02)
    # The target stops dead from 1 m/s: the robot holds and brakes (1 m/s^2) to a stop
    # about v^2 / 2a = 0.5 m further on, clear of the person's body.
    assert trace.holding[-1]
    assert gap[-1] == pytest.approx(0.5, abs=0.05)


def test_goals_move_smoothly_through_a_right_angle_turn() -> None:
    dt = 0.025
    walk = walk_positions(np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 6.0]]), 1.0, dt, dwell_s=0.0)
    trace = follow_rollout(Follower(FollowConfig()), walk, Pose2D(-1.0, 0.0, 0.0), dt)
    steps = np.hypot(*np.diff(trace.goal_xy_m, axis=0).T)
    assert np.nanmax(steps) < 0.1  # no jumps at the corner (1 m/s, 25 ms steps)
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    assert gap.min() >= 0.45


def test_person_stepping_back_towards_the_robot_makes_it_hold() -> None:
    dt = 0.025
    walk = walk_positions(np.array([[0.0, 0.0], [4.0, 0.0], [3.8, 0.0]]), 1.0, dt, dwell_s=1.5)
    trace = follow_rollout(Follower(FollowConfig()), walk, Pose2D(-1.0, 0.0, 0.0), dt, robot_accel_mps2=2.0)
    assert trace.holding.any()
    moved = np.hypot(*np.diff(trace.robot_xy_m, axis=0).T)
    held = trace.holding[:-1] & trace.holding[1:]
    assert np.all(np.diff(moved[held]) <= 1e-12)  # it only brakes while holding
    assert moved[-1] < 1e-9  # and ends at rest
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    assert gap.min() >= 0.45


def test_non_finite_input_holds() -> None:
    cfg = FollowConfig()
    assert follow_goal(track(math.nan, 0.0, 1.0, 0.0), Pose2D(0.0, 0.0), cfg) is None
    assert follow_goal(track(3.0, 0.0, math.inf, 0.0), Pose2D(0.0, 0.0), cfg) is None
    follower = Follower(cfg)
    state = follower.step(FollowerState(), track(3.0, 0.0, 1.0, 0.0), Pose2D(0.0, 0.0), 0.0).state
    step = follower.step(state, track(3.0, 0.0, 1.0, 0.0), Pose2D(math.nan, 0.0), 0.025)
    assert step.goal is None and step.state.direction_rad == state.direction_rad


@pytest.mark.parametrize(
    "field,value",
    [("distance_m", 0.0), ("hold_radius_m", -1.0), ("release_margin_m", -0.1), ("search_max_deg", 200.0)],
)
def test_config_rejects_bad_values(field: str, value: float) -> None:
    kwargs: dict[str, Any] = {field: value}
    with pytest.raises(ValueError, match=field):
        FollowConfig(**kwargs)
