"""Attending measures and the paired statistics, against hand-computed answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from attendant.experiments.attending_metrics import TrialLog, time_to_rest_s, trial_measures
from attendant.experiments.paired_stats import paired_table_row
from attendant.types import HumanState


def _log(robot_xy: np.ndarray, seated_from: int, others: np.ndarray | None = None) -> TrialLog:
    t = robot_xy.shape[0]
    target = np.zeros((t, 2))
    states = tuple(HumanState.SITTING if i >= seated_from else HumanState.WALKING for i in range(t))
    return TrialLog(
        stamps_s=np.arange(t) * 0.1,
        robot_xy_m=robot_xy,
        target_xy_m=target,
        target_yaw_rad=np.zeros(t),  # the target faces +x
        target_state=states,
        others_xy_m=np.zeros((t, 0, 2)) if others is None else others,
        clearance_m=np.full(t, 0.8),
        collided=np.zeros(t, dtype=bool),
    )


def test_robot_in_front_of_face_then_at_front_left() -> None:
    # 10 cycles 1.0 m straight in front of the face, then 10 at 0.5 m, 45 deg to the left
    fl = 0.5 * np.array([math.cos(math.pi / 4), math.sin(math.pi / 4)])
    robot = np.vstack([np.tile([1.0, 0.0], (10, 1)), np.tile(fl, (10, 1))])
    m = trial_measures(_log(robot, seated_from=0))
    assert m["face_time_s"] == pytest.approx(1.0)
    assert m["intimate_time_s"] == 0.0
    assert m["final_distance_error_m"] == pytest.approx(0.0, abs=1e-12)
    assert m["final_bearing_error_deg"] == pytest.approx(0.0, abs=1e-9)
    assert m["screen_in_reach"] == 1.0
    assert m["settle_time_s"] == pytest.approx(1.0)  # it arrived at its final place at t = 1.0 s
    assert m["path_length_m"] == pytest.approx(math.dist([1.0, 0.0], fl))
    assert math.isnan(m["min_distance_to_others_m"])


def test_time_to_rest_counts_from_the_seating_or_any_moment() -> None:
    # the robot moves 0.1 m per cycle (0.1 s each) to x = 0.9, then stands at x = 0.95
    robot = np.vstack([np.c_[np.arange(10) * 0.1, np.zeros(10)], np.tile([0.95, 0.0], (10, 1))])
    seated_late = trial_measures(_log(robot, seated_from=15))
    assert seated_late["settle_time_s"] == 0.0  # at rest before the target sat
    seated_early = trial_measures(_log(robot, seated_from=3))
    assert seated_early["settle_time_s"] == pytest.approx(0.6)  # last 0.15 m off at t = 0.8 s; at rest 0.9
    log = _log(robot, seated_from=15)
    assert time_to_rest_s(log, 0.0, 0.1) == pytest.approx(0.9)
    assert time_to_rest_s(log, 0.0, 0.3) == pytest.approx(0.7)  # last 0.35 m off at t = 0.6 s
    assert math.isnan(time_to_rest_s(log, 5.0, 0.1))  # after the log's end


def test_behind_the_person_is_not_in_reach_and_others_are_measured() -> None:
    robot = np.tile([-1.0, 0.0], (5, 1))
    others = np.tile([[-1.0, 1.0]], (5, 1, 1))
    m = trial_measures(_log(robot, seated_from=2, others=others))
    assert m["final_bearing_error_deg"] == pytest.approx(135.0)
    assert m["screen_in_reach"] == 0.0
    assert m["min_distance_to_others_m"] == pytest.approx(1.0)
    assert m["social_time_s"] == pytest.approx(0.5)


def test_collisions_count_contacts_not_cycles() -> None:
    log = _log(np.zeros((6, 2)) + 2.0, seated_from=6)
    hits = np.array([False, True, True, False, True, False])
    log = TrialLog(**{**log.__dict__, "collided": hits})
    m = trial_measures(log)
    assert m["collisions"] == 2.0
    assert math.isnan(m["final_distance_error_m"])  # never seated


def test_paired_row_matches_scipy_and_handles_degenerate_cases() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(1.0, 0.3, 15)
    b = rng.normal(2.0, 0.3, 15)
    row = paired_table_row(a, b)
    ref = stats.ttest_rel(a, b)
    assert row["t"] == pytest.approx(ref.statistic)
    assert row["p"] == pytest.approx(ref.pvalue)
    assert row["diff_var"] == pytest.approx(np.var(a - b, ddof=1))
    same = paired_table_row([1.0, 2.0, 3.0], [0.0, 1.0, 2.0])
    assert same["t"] is None and same["diff_mean"] == pytest.approx(1.0)
    with_nan = paired_table_row([1.0, math.nan, 3.0], [0.0, 1.0, 1.0])
    assert with_nan["n"] == 2
    with pytest.raises(ValueError, match="length"):
        paired_table_row([1.0], [1.0, 2.0])


def test_the_measures_flagged_by_construction_are_those_on_the_policys_own_constants() -> None:
    from attendant.behaviour.waiting_position import WaitingConfig
    from attendant.experiments.attending_metrics import BY_CONSTRUCTION, MEASURES, MetricsConfig

    metrics, policy = MetricsConfig(), WaitingConfig()
    assert set(BY_CONSTRUCTION) <= set(MEASURES)
    # each flag stands on a real equality: if the policy's constant changes, the flag must be revisited
    assert metrics.reach_m == policy.goal_distance_m and "final_distance_error_m" in BY_CONSTRUCTION
    assert metrics.approach_angle_deg == policy.front_left_deg and "final_bearing_error_deg" in BY_CONSTRUCTION
    assert metrics.social_m == policy.social_distance_m and "social_time_s" in BY_CONSTRUCTION
    assert "intimate_time_s" not in BY_CONSTRUCTION and "collisions" not in BY_CONSTRUCTION


def test_arm_reach_from_the_seated_persons_shoulder_and_body_scale() -> None:
    import dataclasses

    from attendant.experiments.attending_metrics import MetricsConfig

    # the torso centre at the origin facing +x: the left shoulder at (0, 0.2); the robot 1.0 m
    # to the left of the torso: 0.8 m from that shoulder, 0.5 m to its edge, within a 0.65 m arm
    robot = np.tile([0.0, 1.0], (5, 1))
    log = dataclasses.replace(_log(robot, seated_from=0), target_body_xy_m=np.zeros((5, 2)))
    m = trial_measures(log)
    assert m["arm_reach_margin_m"] == pytest.approx(0.65 - (0.8 - 0.3))
    small = dataclasses.replace(log, target_body_scale=0.5)  # shoulder at 0.1 m, arm 0.325 m
    assert trial_measures(small)["arm_reach_margin_m"] == pytest.approx(0.325 - (0.9 - 0.3))
    far = dataclasses.replace(log, robot_xy_m=np.tile([0.0, 2.0], (5, 1)))
    assert trial_measures(far)["arm_reach_margin_m"] < 0.0  # out of reach
    assert math.isnan(trial_measures(_log(robot, seated_from=0))["arm_reach_margin_m"])  # no torso logged
    assert MetricsConfig().arm_length_m == 0.65


def test_time_in_the_intimate_zone_of_other_people() -> None:
    robot = np.tile([2.0, 0.0], (10, 1))
    others = np.tile([2.3, 0.0], (10, 1, 1))  # 0.3 m away: intimate for the first 0.5 s
    others[5:] = [[3.0, 0.0]]  # then 1.0 m: personal, not intimate
    m = trial_measures(_log(robot, seated_from=20, others=others))
    assert m["others_intimate_time_s"] == pytest.approx(0.5)
    assert m["social_time_s"] == pytest.approx(1.0)
    assert trial_measures(_log(robot, seated_from=20))["others_intimate_time_s"] == 0.0
