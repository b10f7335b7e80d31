"""Pursuit of a moving goal: the closed-form reference and the straight-way check."""

from __future__ import annotations

import numpy as np
import pytest

from attendant.navigation.pursuit import PursuitConfig, pursuit_trajectory, segment_clear
from attendant.world.grid import OccupancyGrid


def test_reference_starts_at_the_robot_with_the_following_law_and_converges() -> None:
    cfg = PursuitConfig(gain_per_s=1.5, horizon_s=4.0, step_s=0.05)
    robot = np.array([0.0, 0.0])
    goal = np.array([1.0, 0.5])
    vg = np.array([1.2, 0.0])
    ref = pursuit_trajectory(robot, goal, vg, cfg)
    p0, v0 = ref.sample(0.0)
    np.testing.assert_allclose(p0, robot)
    np.testing.assert_allclose(v0, vg + 1.5 * (goal - robot))
    # the velocity is the derivative of the position (finite differences, to the step's order)
    fd = np.diff(ref.positions, axis=0) / cfg.step_s
    mid = 0.5 * (ref.velocities[1:] + ref.velocities[:-1])
    np.testing.assert_allclose(fd, mid, atol=2e-3)
    # after 4 s the error has decayed by e^-6 and the reference moves with the goal
    end_goal = goal + vg * ref.t_s[-1]
    assert np.hypot(*(ref.positions[-1] - end_goal)) == pytest.approx(np.hypot(*(robot - goal)) * np.exp(-6.0))
    np.testing.assert_allclose(ref.velocities[-1], vg, atol=0.01)


def test_segment_clear_sees_a_wall_between() -> None:
    data = np.zeros((40, 40), dtype=np.int8)
    data[:, 20] = 100  # a wall at x = 2.0 .. 2.1 m
    grid = OccupancyGrid(data, 0.1)
    assert segment_clear(grid, np.array([0.5, 2.0]), np.array([1.5, 2.0]), 0.3)
    assert not segment_clear(grid, np.array([0.5, 2.0]), np.array([3.0, 2.0]), 0.3)
    assert not segment_clear(grid, np.array([0.5, 2.0]), np.array([1.8, 2.0]), 0.3)  # too close to it
    assert not segment_clear(grid, np.array([0.5, 2.0]), np.array([-1.0, 2.0]), 0.0)  # off the map


def test_config_rejects_nonsense() -> None:
    with pytest.raises(ValueError, match="gain_per_s"):
        PursuitConfig(gain_per_s=0.0)
    with pytest.raises(ValueError, match="range_m"):
        PursuitConfig(range_m=-1.0)
