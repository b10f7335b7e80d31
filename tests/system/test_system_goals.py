"""Where the robot waits for a person recognised as sitting to be seated (attendant.system.goals)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.system.goals import staging_goal, within
from attendant.types import Pose2D, Track


def _person(x: float, y: float) -> Track:
    return Track(1, 0.0, "map", x, y, 0.0, 0.0, 0.0, np.eye(5))


def test_the_staging_point_lies_on_the_line_to_the_waiting_position_at_the_hold_distance() -> None:
    person = _person(2.0, 1.0)
    waiting = Pose2D(2.3, 1.4, 0.7)  # 0.5 m front-left of them
    staging = staging_goal(person, waiting, 1.1)
    assert math.hypot(staging.x_m - 2.0, staging.y_m - 1.0) == pytest.approx(1.1)
    # the same bearing as the waiting position, and its facing
    assert math.atan2(staging.y_m - 1.0, staging.x_m - 2.0) == pytest.approx(math.atan2(0.4, 0.3))
    assert staging.yaw_rad == 0.7
    assert within(Pose2D(staging.x_m + 0.1, staging.y_m, 0.0), staging, 0.15)


def test_a_waiting_position_already_that_far_out_or_on_the_person_is_kept() -> None:
    person = _person(0.0, 0.0)
    far = Pose2D(1.5, 0.0, 0.0)
    assert staging_goal(person, far, 1.1) == far
    on = Pose2D(0.0, 0.0, 0.0)
    assert staging_goal(person, on, 1.1) == on
    nan = Pose2D(math.nan, 0.0, 0.0)
    assert staging_goal(person, nan, 1.1) is nan  # no bearing: nothing to move along
