"""Contacts are classified: the robot moved towards the person just before, or the person walked into it."""

from __future__ import annotations

import numpy as np

from attendant.experiments.trial import contact_event
from attendant.sim.env import GroundTruth, PersonTruth
from attendant.types import HumanState, Pose2D, Twist2D


def _truth(t: float, robot_x: float, robot_vx: float, person_x: float, person_vx: float, touching: bool) -> GroundTruth:
    person = PersonTruth(
        "target", True, Pose2D(person_x, 0.0, 0.0), (person_vx, 0.0), HumanState.WALKING, np.zeros((2, 2)), None
    )
    clearance = -0.01 if touching else 0.2
    return GroundTruth(t, Pose2D(robot_x, 0.0, 0.0), (person,), Twist2D(robot_vx, 0.0, 0.0), False, 5.0, 5.0, clearance)


def test_a_robot_driving_into_a_person_is_at_fault() -> None:
    recent = [_truth(0.1 * k, 0.05 * k, 0.5, 0.6, 0.0, False) for k in range(5)]
    event = contact_event(_truth(0.5, 0.25, 0.5, 0.6, 0.0, True), recent)
    assert event["with"] == "target" and event["fault"] == "robot" and event["robot_towards_mps"] == 0.5


def test_a_person_walking_into_a_robot_at_rest_or_backing_off_is_not_the_robots_fault() -> None:
    still = [_truth(0.1 * k, 0.0, 0.0, 1.0 - 0.1 * k, -1.0, False) for k in range(5)]
    assert contact_event(_truth(0.5, 0.0, 0.0, 0.55, -1.0, True), still)["fault"] == "person"
    backing = [_truth(0.1 * k, -0.03 * k, -0.3, 1.0 - 0.1 * k, -1.0, False) for k in range(5)]
    event = contact_event(_truth(0.5, -0.15, -0.3, 0.4, -1.0, True), backing)
    assert event["fault"] == "person" and event["robot_towards_mps"] < 0.0


def test_touching_an_obstacle_is_always_the_robots() -> None:
    wall = GroundTruth(1.0, Pose2D(0.0, 0.0, 0.0), (), Twist2D(0.0, 0.0, 0.0), True, -0.01, 5.0, 5.0)
    assert contact_event(wall)["fault"] == "robot" and contact_event(wall)["with"] == "obstacle"
