"""Seeing a seated person rise from the torso at waist height."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.recognition.hcrf import HCRF
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.recognition.torso_rise import TorsoRiseMonitor
from attendant.system.rising import RiseConfig, waist_points
from attendant.types import HumanState, LaserScan, Pose2D

CFG = RiseConfig()
LEGS = np.array([0.0, 0.0])
SEAT_YAW = 0.0  # the seat faces +x: the torso sits behind the legs, at -x


def _torso(shift_m: float) -> np.ndarray:
    """Waist points on the front of a torso whose centre is 0.3 m behind the legs, moved forward by ``shift_m``."""
    a = np.linspace(-1.0, 1.0, 12)
    centre = np.array([-0.3 + shift_m, 0.0])
    return centre + 0.15 * np.stack([np.cos(a), np.sin(a)], axis=1)


def test_a_torso_moving_forward_is_rising_and_a_still_one_is_not() -> None:
    monitor = TorsoRiseMonitor(CFG.torso())
    robot = np.array([0.5, 0.5])
    shifts = []
    for k in range(20):  # still lowering: the torso moves back 1 cm a frame, no baseline yet
        shifts.append(monitor.update(k * 0.025, LEGS, SEAT_YAW, _torso(0.2 - 0.01 * k), robot))
    for k in range(20, 80):  # 1 s of baseline, then 0.5 s still
        shifts.append(monitor.update(k * 0.025, LEGS, SEAT_YAW, _torso(0.0), robot))
    assert all(s is None for s in shifts[:20])  # no baseline while the torso settles
    assert all(s is None or abs(s) < CFG.shift_m / 2 for s in shifts[20:])  # and no rising once still
    rising = [monitor.update(1.5 + k * 0.025, LEGS, SEAT_YAW, _torso(0.02 * k), robot) for k in range(10)]
    first = next(k for k, s in enumerate(rising) if s is not None and s >= CFG.shift_m)
    assert first in (3, 4)  # 0.05 m forward of the baseline (which may hold a trace of the settling)


def test_the_robot_moving_starts_a_new_baseline_and_too_few_points_say_nothing() -> None:
    monitor = TorsoRiseMonitor(CFG.torso())
    for k in range(50):
        monitor.update(k * 0.025, LEGS, SEAT_YAW, _torso(0.0), np.array([0.5, 0.5]))
    # the robot moved 0.1 m: what it sees of the torso changes; no verdict until a new baseline
    assert monitor.update(1.3, LEGS, SEAT_YAW, _torso(0.1), np.array([0.6, 0.5])) is None
    assert monitor.update(1.4, LEGS, SEAT_YAW, _torso(0.1)[:2], np.array([0.6, 0.5])) is None


def test_waist_points_come_from_high_mounted_scans_only() -> None:
    ranges = np.full(3, 1.0)
    low = LaserScan(0.0, "shin", -0.1, 0.1, 0.1, 30.0, ranges, mount=Pose2D(0.0, 0.0), height_m=0.3)
    high = LaserScan(0.0, "waist", -0.1, 0.1, 0.1, 30.0, ranges, mount=Pose2D(0.2, 0.0), height_m=0.95)
    pts = waist_points([low, high], Pose2D(1.0, 0.0, math.pi / 2), CFG.waist_min_height_m)
    assert pts.shape == (3, 2)
    assert pts[1] == pytest.approx([1.0, 1.2])  # 0.2 m mount + 1 m range, turned to +y


def test_rise_takes_sitting_to_standing_with_its_evidence_and_blocks_resitting() -> None:
    x = np.zeros((4, 5, 3))
    model = HCRF(num_hidden=2, n_restarts=1, max_iter=2).fit(
        x + np.arange(4)[:, None, None], np.array(["sit", "pass_by"] * 2)
    )
    machine = StateMachine(model, StateMachineConfig())
    assert machine.rise(1.0, 0.1) is HumanState.INITIAL  # only from SITTING
    machine.state = HumanState.SITTING
    assert machine.rise(2.0, 0.11) is HumanState.STANDING
    last = machine.transitions[-1]
    assert last.reason == "rising" and last.evidence == {"torso_shift_m": 0.11}


def _waist_scan_of_torso(centre_x: float) -> LaserScan:
    """A waist-height scan, from a robot at (1.2, 0) facing -x, of a torso (radius 0.15 m) centred at ``(centre_x, 0)``."""
    angles = np.linspace(-0.2, 0.2, 21)
    robot_x = 1.2
    # ray from (robot_x, 0) along (-cos a, -sin a) meets the circle |p - c| = 0.15
    d = np.stack([-np.cos(angles), -np.sin(angles)], axis=1)
    o = np.array([robot_x - centre_x, 0.0])
    b = d @ o
    disc = b**2 - (o @ o - 0.15**2)
    ranges = np.where(disc >= 0.0, -b - np.sqrt(np.maximum(disc, 0.0)), np.inf)
    return LaserScan(0.0, "waist", -0.2, 0.02, 0.02, 30.0, ranges, mount=Pose2D(0.0, 0.0), height_m=0.95)


@pytest.mark.parametrize(("torso_x", "verdict"), [(-0.42, True), (-0.05, False), (0.0, False)])
def test_the_torso_says_whether_a_person_recognised_as_sitting_is_seated(torso_x: float, verdict: bool) -> None:
    from attendant.system.rising import RiseWatch
    from attendant.types import Track
    from attendant.world.furniture import Seat, SeatKind

    model = HCRF(num_hidden=2, n_restarts=1, max_iter=2).fit(
        np.zeros((2, 5, 3)) + np.arange(2)[:, None, None], np.array(["sit", "pass_by"])
    )
    machine = StateMachine(model, StateMachineConfig())
    seat = Seat("chair", SeatKind.CHAIR, Pose2D(-0.45, 0.0, 0.0))  # faces +x; its sitter's shins are near x = 0
    watch = RiseWatch(machine, [seat], CFG)
    legs = Track(1, 0.0, "map", 0.0, 0.0, 0.0, 0.0, 0.0, np.eye(5))
    robot = Pose2D(1.2, 0.0, math.pi)
    scan = _waist_scan_of_torso(torso_x)
    assert watch.torso_seated(robot, [scan], legs) is None  # not recognised as sitting: no verdict
    machine.state, machine.seat_id = HumanState.SITTING, "chair"
    # seated, the torso is over the seat, 0.42 m behind the shins; standing, over the feet
    assert watch.torso_seated(robot, [scan], legs) is verdict
    hidden = LaserScan(0.0, "waist", -0.2, 0.02, 0.02, 30.0, np.full(21, np.inf), mount=Pose2D(0.0, 0.0), height_m=0.95)
    assert watch.torso_seated(robot, [hidden], legs) is None  # the torso not seen: no verdict
