"""Trajectory controller: tracking, limits, heading, safety stop; the navigator holds still on errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_test_maps import room

from attendant.navigation.collision import PredictedPerson
from attendant.navigation.controller import ControllerConfig, TrajectoryController
from attendant.navigation.navigator import Navigator
from attendant.navigation.planner import KinodynamicPlanner, PlannerConfig
from attendant.navigation.trajectory import Trajectory
from attendant.types import Pose2D, Twist2D

CFG = ControllerConfig()


def straight(speed: float = 0.8, duration_s: float = 5.0) -> Trajectory:
    """Constant-velocity trajectory along +x from (1, 2.5)."""
    t = np.arange(0.0, duration_s + 1e-9, 0.1)
    return Trajectory(t, 1.0 + speed * t, np.full_like(t, 2.5), np.full_like(t, speed), np.zeros_like(t))


def test_on_track_command_is_the_feed_forward_velocity_in_the_base_frame() -> None:
    traj = straight()
    ctl = TrajectoryController(CFG)
    # Robot on the reference at t = 1 s, facing +y (so map +x is base -y), already moving.
    pose = Pose2D(1.8, 2.5, math.pi / 2)
    out = ctl.command(traj, 1.0, pose, Twist2D(0.0, -0.8, 0.0), 0.025, np.zeros((0, 2)), [], math.pi / 2)
    assert not out.blocked
    assert out.twist.vx_mps == pytest.approx(0.0, abs=1e-9)
    assert out.twist.vy_mps == pytest.approx(-0.8)
    assert out.twist.wz_radps == pytest.approx(0.0, abs=1e-9)


def test_after_the_plan_ends_the_robot_is_held_at_its_last_point() -> None:
    # a plan that ends still creeping at 0.1 m/s (a planner's goal speed tolerance)
    traj = straight(speed=0.1, duration_s=1.0)
    p_end, v_end = traj.sample(1.0)
    assert v_end == pytest.approx([0.1, 0.0])  # at its last sample, its last velocity
    p_after, v_after = traj.sample(3.0)
    assert p_after == pytest.approx(p_end) and v_after == pytest.approx([0.0, 0.0])
    # on the end point, after the end: no command (holding 0.1 m/s against a fixed point would
    # settle the robot 0.1 / k_p m beyond it)
    ctl = TrajectoryController(CFG)
    pose = Pose2D(float(p_end[0]), float(p_end[1]), 0.0)
    out = ctl.command(traj, 3.0, pose, Twist2D(0.0, 0.0, 0.0), 0.025, np.zeros((0, 2)), [], 0.0)
    assert math.hypot(out.twist.vx_mps, out.twist.vy_mps) == pytest.approx(0.0, abs=1e-12)


def test_position_error_is_corrected_within_the_limits() -> None:
    traj = straight()
    ctl = TrajectoryController(CFG)
    # 0.2 m to the right of the reference, at rest: the command accelerates by at most a_max * dt.
    out = ctl.command(traj, 1.0, Pose2D(1.8, 2.3, 0.0), Twist2D(), 0.1, np.zeros((0, 2)), [])
    assert math.hypot(out.twist.vx_mps, out.twist.vy_mps) == pytest.approx(CFG.max_accel_mps2 * 0.1)
    assert out.twist.vy_mps > 0  # towards the reference
    fast = ctl.command(traj, 1.0, Pose2D(1.8, 0.5, 0.0), Twist2D(0.8, 0.0, 0.0), 10.0, np.zeros((0, 2)), [])
    assert math.hypot(fast.twist.vx_mps, fast.twist.vy_mps) == pytest.approx(CFG.max_speed_mps)


def test_turns_towards_a_requested_heading_within_the_rate_limit() -> None:
    out = TrajectoryController(CFG).command(
        straight(), 0.0, Pose2D(1.0, 2.5, 0.0), Twist2D(), 0.025, np.zeros((0, 2)), [], math.pi
    )
    assert out.twist.wz_radps == pytest.approx(-CFG.max_yaw_rate_radps) or out.twist.wz_radps == pytest.approx(
        CFG.max_yaw_rate_radps
    )


def test_stops_at_once_for_an_unexpected_obstacle_ahead() -> None:
    traj = straight()
    ctl = TrajectoryController(CFG)
    moving = Twist2D(0.8, 0.0, 0.0)
    ahead = np.array([[2.4, 2.55]])  # 0.6 m ahead of the robot at t = 1.0 (within the next second)
    out = ctl.command(traj, 0.5, Pose2D(1.4, 2.5, 0.0), moving, 0.025, ahead, [])
    assert out.blocked and out.reason == "blocked by obstacle"
    assert (out.twist.vx_mps, out.twist.vy_mps, out.twist.wz_radps) == (0.0, 0.0, 0.0)
    far = np.array([[4.5, 2.5], [2.4, 3.2]])  # beyond 1 s, or off to the side
    assert not ctl.command(traj, 0.5, Pose2D(1.4, 2.5, 0.0), moving, 0.025, far, []).blocked


def test_stops_for_a_person_crossing_the_path() -> None:
    traj = straight()
    crossing = PredictedPerson(2.2, 3.5, 0.0, -1.2, 0.25)  # reaches y = 2.5 in about 0.8 s
    out = TrajectoryController(CFG).command(
        traj, 0.5, Pose2D(1.4, 2.5, 0.0), Twist2D(0.8, 0.0, 0.0), 0.025, np.zeros((0, 2)), [crossing]
    )
    assert out.blocked and out.reason == "blocked by person"


def test_navigator_holds_still_on_bad_goals_and_moves_on_good_ones() -> None:
    grid = room()
    nav = Navigator(grid, KinodynamicPlanner(PlannerConfig()), TrajectoryController(CFG))
    rng = np.random.default_rng(0)
    here = Pose2D(1.0, 2.5, 0.0)
    none = np.zeros((0, 2))
    for goal in (Pose2D(2.2, 1.3), Pose2D(50.0, 1.0)):
        out = nav.step(here, Twist2D(), goal, [], none, 0.025, rng)
        assert out.error is not None and out.trajectory is None
        assert (out.twist.vx_mps, out.twist.vy_mps, out.twist.wz_radps) == (0.0, 0.0, 0.0)
    held = nav.step(here, Twist2D(), None, [], none, 0.025, rng)
    assert held.error is None and held.twist == Twist2D(0.0, 0.0, 0.0)
    out = nav.step(here, Twist2D(), Pose2D(6.0, 2.5), [], none, 0.025, rng)
    assert out.error is None and out.trajectory is not None
    assert out.twist.vx_mps > 0
