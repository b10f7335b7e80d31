"""Arrival-time field: closed form in free space, obstacles, typed errors."""

from __future__ import annotations

import numpy as np
import pytest
from nav_test_maps import room

from attendant.navigation.arrival_field import ArrivalFieldConfig, arrival_time_field, clearance_speed
from attendant.navigation.errors import EmptyMapError, GoalEnclosed, GoalInCollision, GoalOffMap, PlanningError
from attendant.world.grid import OccupancyGrid


def test_free_space_time_is_distance_over_speed() -> None:
    grid = OccupancyGrid(np.zeros((60, 80), dtype=np.int8), 0.05)
    cfg = ArrivalFieldConfig(max_speed_mps=0.8)
    goal = np.array([2.03, 1.48])
    field = arrival_time_field(grid, goal, cfg)
    xs = (np.arange(80) + 0.5) * 0.05
    ys = (np.arange(60) + 0.5) * 0.05
    expected = np.hypot(xs[None, :] - goal[0], ys[:, None] - goal[1]) / 0.8
    assert np.all(np.isfinite(field.time_s))
    assert np.max(np.abs(field.time_s - expected)) < 0.03
    pts = np.array([[0.4, 0.3], [3.7, 2.6], [2.5, 1.5]])
    assert np.allclose(field.time_at(pts), np.hypot(*(pts - goal).T) / 0.8, atol=0.03)


def test_coarse_field_matches_fine_field_in_free_space() -> None:
    grid = OccupancyGrid(np.zeros((60, 80), dtype=np.int8), 0.05)
    goal = np.array([1.0, 1.0])
    fine = arrival_time_field(grid, goal, ArrivalFieldConfig())
    coarse = arrival_time_field(grid, goal, ArrivalFieldConfig(cell_factor=2))
    pts = np.array([[3.5, 2.5], [0.3, 2.7], [2.0, 0.4]])
    assert np.allclose(coarse.time_at(pts), fine.time_at(pts), atol=0.05)


def test_walls_are_inf_and_clearance_slows_the_front() -> None:
    grid = room(boxes=False)
    cfg = ArrivalFieldConfig(robot_radius_m=0.3, safe_clearance_m=1.0)
    field = arrival_time_field(grid, np.array([1.0, 2.5]), cfg)
    assert np.isinf(field.time_at(np.array([[0.02, 2.5], [4.0, 0.1]]))).all()
    # Same distance from the goal: along the middle of the room is faster than along the wall.
    middle, near_wall = field.time_at(np.array([[6.0, 2.5], [6.0, 0.45]]))
    assert near_wall > middle * 1.1
    assert clearance_speed(np.array([0.2, 0.3, 0.65, 1.0, 3.0]), cfg).tolist() == pytest.approx(
        [0.0, 0.15, 0.575, 1.0, 1.0]
    )


def test_enclosed_region_is_unreachable() -> None:
    data = np.zeros((60, 100), dtype=np.int8)
    data[:, 48:52] = 100
    field = arrival_time_field(OccupancyGrid(data, 0.05), np.array([1.0, 1.5]), ArrivalFieldConfig())
    assert np.isinf(field.time_at(np.array([[4.0, 1.5]]))[0])
    assert np.isfinite(field.time_at(np.array([[1.8, 1.5]]))[0])


def test_descent_path_reaches_goal_around_a_box() -> None:
    grid = room()
    goal = np.array([7.0, 1.3])
    field = arrival_time_field(grid, goal, ArrivalFieldConfig())
    path = field.descent_path(np.array([1.0, 1.3]), 0.025, 0.05)
    assert np.hypot(*(path[-1] - goal)) < 1e-9
    assert grid.clearance_m(path).min() >= 0.3


def test_typed_errors() -> None:
    grid = room()
    cfg = ArrivalFieldConfig()
    with pytest.raises(GoalOffMap):
        arrival_time_field(grid, np.array([20.0, 1.0]), cfg)
    with pytest.raises(GoalOffMap):
        arrival_time_field(grid, np.array([np.nan, 1.0]), cfg)
    with pytest.raises(GoalInCollision):
        arrival_time_field(grid, np.array([2.2, 1.3]), cfg)
    with pytest.raises(GoalInCollision):
        arrival_time_field(grid, np.array([0.2, 2.5]), cfg)
    unknown = OccupancyGrid(np.full((20, 20), -1, dtype=np.int8), 0.05)
    with pytest.raises(EmptyMapError):
        arrival_time_field(unknown, np.array([0.5, 0.5]), cfg)


def test_a_goal_walled_in_at_the_fields_cells_is_a_planning_error_not_a_crash(monkeypatch: pytest.MonkeyPatch) -> None:
    """scikit-fmm refuses a level set with no zero contour (every cell next to the goal masked): a PlanningError."""
    import attendant.navigation.arrival_field as field

    def no_contour(*_: object, **__: object) -> None:
        raise ValueError("the array phi contains no zero contour (no zero level set)")

    monkeypatch.setattr(field.skfmm, "travel_time", no_contour)
    with pytest.raises(GoalEnclosed, match=r"walled in .*no zero contour") as caught:
        arrival_time_field(room(), np.array([2.0, 2.0]), ArrivalFieldConfig())
    assert isinstance(caught.value, PlanningError)  # the loop holds the robot still on any PlanningError
