"""Getting out of a person's way: closed-form cases of the yield kernels and the hold rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.safety.separation import SeparationConfig, limit_closing_speed
from attendant.safety.yielding import YieldConfig, anticipated_velocity, stand_aside, yield_velocity
from attendant.types import FloatArray, Pose2D, Track, Twist2D

CFG = YieldConfig()


def _open(points: FloatArray) -> FloatArray:
    return np.full(len(points), 10.0)


def _wall_above(y_m: float):  # type: ignore[no-untyped-def]
    return lambda pts: y_m - np.asarray(pts)[:, 1]


def test_nobody_walking_at_the_robot_leaves_it_alone() -> None:
    robot = np.array([0.0, 0.0])
    # walking away, walking past 1.5 m to the side, standing, NaN velocity
    people = np.array([[1.0, 0.0], [-3.0, 1.5], [0.8, 0.0], [1.0, 1.0]])
    v = np.array([[1.2, 0.0], [1.2, 0.0], [0.0, 0.0], [math.nan, 0.0]])
    assert not yield_velocity(robot, people, v, _open, CFG).active


def test_a_person_walking_straight_at_the_robot_makes_it_step_sideways_at_full_speed() -> None:
    robot = np.array([0.0, 0.1])  # a little to the left of their path
    escape = yield_velocity(robot, np.array([[2.0, 0.0]]), np.array([[-1.2, 0.0]]), _open, CFG)
    assert escape.active and escape.person == 0 and escape.reason == "stepping aside for a person"
    # sideways (perpendicular to their walking direction), to the side it is already on:
    # walking in -x, their right is +y
    assert escape.vx_mps == pytest.approx(0.0, abs=1e-9)
    assert escape.vy_mps == pytest.approx(CFG.max_speed_mps)


def test_the_blocked_side_is_not_taken_and_a_kept_direction_wins_over_the_wobble() -> None:
    robot = np.array([0.0, 0.1])
    person, v = np.array([[2.0, 0.0]]), np.array([[-1.2, 0.0]])
    blocked = yield_velocity(robot, person, v, _wall_above(0.3), CFG)  # a wall 0.2 m above the robot
    assert blocked.active and blocked.vy_mps < 0.0
    on_path = np.array([0.0, 0.05])
    kept = yield_velocity(on_path, person, v, _open, CFG, np.array([[0.0, -1.0]]))
    assert kept.vy_mps < 0.0  # stays on the side it chose before, though it is now 0.05 m on the other
    off_path = yield_velocity(np.array([0.0, 0.2]), person, v, _open, CFG, np.array([[0.0, -1.0]]))
    assert off_path.vy_mps > 0.0  # 0.2 m off their path it keeps to its own side: the other is across it


def test_a_wall_on_its_own_side_makes_it_step_as_far_as_it_can_rather_than_cross_their_path() -> None:
    """0.2 m to the left of their path, a wall 0.9 m above: not the full 0.8 m from the path, but 0.62 m, is free."""
    robot = np.array([0.0, 0.2])
    escape = yield_velocity(robot, np.array([[2.0, 0.0]]), np.array([[-1.2, 0.0]]), _wall_above(1.1), CFG)
    assert escape.active and escape.vy_mps > 0.0  # towards the wall, not across their path


def test_no_way_out_stops_and_says_so() -> None:
    robot = np.array([0.0, 0.0])
    walls = lambda pts: np.full(len(pts), 0.1)  # noqa: E731 (boxed in everywhere)
    escape = yield_velocity(robot, np.array([[1.5, 0.0]]), np.array([[-1.0, 0.0]]), walls, CFG)
    assert escape.active and (escape.vx_mps, escape.vy_mps) == (0.0, 0.0) and "no way out" in escape.reason


def test_a_slow_looking_person_close_by_counts_a_tracker_lags_behind_one_setting_off() -> None:
    robot = np.array([0.0, 0.0])
    # 1.0 m away at 0.35 m/s: 2.9 s to contact, beyond the horizon, but nearer than near_m
    assert yield_velocity(robot, np.array([[1.0, 0.0]]), np.array([[-0.35, 0.0]]), _open, CFG).active
    assert not yield_velocity(robot, np.array([[3.0, 0.0]]), np.array([[-0.35, 0.0]]), _open, CFG).active
    # a standing person's jitter (0.2 m/s) is no walking
    assert not yield_velocity(robot, np.array([[1.0, 0.0]]), np.array([[-0.2, 0.0]]), _open, CFG).active


def test_stand_aside_behind_a_stopped_target_on_their_line_only() -> None:
    walked = np.array([1.0, 0.0])  # they walked along +x and stopped at the origin
    on_line = stand_aside(np.array([-1.0, 0.1]), np.zeros(2), walked, _open, CFG)
    assert (
        on_line.active and on_line.vx_mps == pytest.approx(0.0) and on_line.vy_mps == pytest.approx(CFG.aside_speed_mps)
    )
    assert not stand_aside(np.array([-1.0, 0.7]), np.zeros(2), walked, _open, CFG).active  # already aside
    assert not stand_aside(np.array([1.0, 0.0]), np.zeros(2), walked, _open, CFG).active  # ahead of them
    assert not stand_aside(np.array([-2.5, 0.0]), np.zeros(2), walked, _open, CFG).active  # far


def test_the_target_is_not_approached_below_the_hold_distance_unless_walking_away() -> None:
    cfg = SeparationConfig()
    robot = Pose2D(0.0, 0.0, 0.0)
    standing = Track(7, 0.0, "map", 1.0, 0.0, 0.0, 0.0, 0.0, np.eye(5))
    cmd = Twist2D(0.5, 0.0, 0.0)
    held, cut = limit_closing_speed(cmd, robot, [standing], cfg, hold_ids=frozenset({7}))
    assert cut and held.vx_mps == pytest.approx(0.0, abs=1e-9)  # at 1.0 m: no closer
    free, cut = limit_closing_speed(cmd, robot, [standing], cfg)  # a bystander: 0.75 m applies
    assert not cut and free == cmd
    walking_away = Track(7, 0.0, "map", 1.0, 0.0, 1.2, 0.0, 0.0, np.eye(5))
    _, cut = limit_closing_speed(cmd, robot, [walking_away], cfg, hold_ids=frozenset({7}))
    assert not cut


def test_from_well_off_a_persons_path_the_robot_never_crosses_in_front_of_them() -> None:
    robot = np.array([0.0, 0.5])  # 0.5 m to their right as they walk in -x; a wall 0.2 m beyond
    person, v = np.array([[2.0, 0.0]]), np.array([[-1.2, 0.0]])
    escape = yield_velocity(robot, person, v, _wall_above(0.7), CFG)
    assert escape.active and escape.vy_mps >= 0.0  # never towards their path (-y)
    assert escape.reason in ("moving ahead of a person", "a person is coming and there is no way out: stopped")


def test_a_turning_walker_is_expected_where_their_body_points() -> None:
    """Body yaw 60 deg off a velocity along +x: they go along 60 deg, at their speed."""
    vx, vy = anticipated_velocity(1.0, 0.0, math.radians(60.0), math.radians(20.0), 0.3)
    assert math.atan2(vy, vx) == pytest.approx(math.radians(60.0))
    assert math.hypot(vx, vy) == pytest.approx(1.0)


def test_walkers_going_straight_standing_people_and_unknown_yaw_keep_their_velocity() -> None:
    assert anticipated_velocity(1.0, 0.2, math.atan2(0.2, 1.0) + 0.1, math.radians(20.0), 0.3) == (1.0, 0.2)
    assert anticipated_velocity(0.1, 0.0, math.pi / 2, math.radians(20.0), 0.3) == (0.1, 0.0)
    assert anticipated_velocity(1.0, 0.0, math.nan, math.radians(20.0), 0.3) == (1.0, 0.0)
