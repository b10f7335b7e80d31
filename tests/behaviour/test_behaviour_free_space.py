"""The free space of the waiting-position search: cell windows, line of sight, seeds and path lengths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.behaviour import free_space, waiting_position, waiting_scores, waiting_types
from attendant.behaviour.free_space import (
    cell_window,
    nearest_by_path,
    seed_cell,
    segment_free,
    travel_distance_m,
    view_limit_m,
)
from attendant.behaviour.waiting_scores import score_terms
from attendant.behaviour.waiting_types import WaitingConfig
from attendant.types import Pose2D
from attendant.world.grid import OCCUPIED, OccupancyGrid

RES = 0.1


def grid_with_wall(n: int = 60, wall_col: int | None = None, gap_rows: slice | None = None) -> OccupancyGrid:
    """An ``n`` x ``n`` grid of 0.1 m cells, walls at the border, optionally a wall down column ``wall_col``."""
    data = np.zeros((n, n), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = OCCUPIED
    if wall_col is not None:
        data[:, wall_col] = OCCUPIED
        if gap_rows is not None:
            data[gap_rows, wall_col] = 0
    return OccupancyGrid(data, RES)


def test_cell_window_is_clipped_to_the_grid_and_knows_its_extent() -> None:
    grid = grid_with_wall()
    win = cell_window(grid, -1.0, 1.05, 2.0, 9.0)
    assert (win.ix0, win.ix1, win.iy0, win.iy1) == (0, 11, 20, 60)
    assert win.xs_m.shape == (1, 11) and win.ys_m.shape == (40, 1)
    assert win.xs_m[0, 0] == pytest.approx(0.05) and win.ys_m[-1, 0] == pytest.approx(5.95)
    assert win.extent_m(RES) == pytest.approx((0.0, 1.1, 2.0, 6.0))
    assert (win.rows, win.cols) == (slice(20, 60), slice(0, 11))
    rows, cols = win.around(0.55, 2.55, 0.2, RES)  # the centre of the window's cell (5, 5)
    assert (rows, cols) == (slice(3, 8), slice(3, 8))
    assert win.around(-5.0, -5.0, 0.2, RES) == (slice(0, 0), slice(0, 0))


def test_segments_and_view_rays_stop_at_walls() -> None:
    grid = grid_with_wall(wall_col=30)
    win = cell_window(grid, 0.0, 6.0, 0.0, 6.0)
    free = grid.data[win.rows, win.cols] == 0
    assert segment_free(free, win, RES, np.array([1.0, 1.0]), np.array([2.5, 5.0]))
    assert not segment_free(free, win, RES, np.array([1.0, 1.0]), np.array([4.0, 1.0]))
    assert not segment_free(free, win, RES, np.array([1.0, 1.0]), np.array([-1.0, 1.0]))  # leaves the window
    bearings = np.array([0.0, math.pi / 2.0, math.pi])
    limits = view_limit_m(grid, Pose2D(2.0, 3.0, 0.0), bearings, 5.0)
    assert limits.shape == (3,)
    assert limits[0] == pytest.approx(1.0, abs=RES)  # the wall at x = 3.0 m
    assert limits[1] == pytest.approx(2.9, abs=RES)  # the border at y = 5.9 m
    assert limits[2] == pytest.approx(1.9, abs=RES)
    assert math.isinf(view_limit_m(grid, Pose2D(2.0, 3.0, 0.0), np.array([0.0]), 0.5)[0])


def test_seed_is_the_robots_cell_else_the_nearest_free_one_within_reach() -> None:
    grid = grid_with_wall()
    win = cell_window(grid, 0.0, 6.0, 0.0, 6.0)
    free = grid.data[win.rows, win.cols] == 0
    assert seed_cell(free, win, RES, Pose2D(2.05, 3.05, 0.0), 0.5) == (30, 20)
    free[27:34, 18:24] = False  # the nearest free cell is 0.3 m left, the others 0.4 m or more
    assert seed_cell(free, win, RES, Pose2D(2.05, 3.05, 0.0), 0.5) == (30, 17)
    assert seed_cell(free, win, RES, Pose2D(2.05, 3.05, 0.0), 0.2) is None


def test_ties_go_to_the_nearest_by_path_not_by_straight_line() -> None:
    grid = grid_with_wall(wall_col=30, gap_rows=slice(50, 55))
    win = cell_window(grid, 0.0, 6.0, 0.0, 6.0)
    free = grid.data[win.rows, win.cols] == 0
    seed = (10, 25)  # left of the wall, low; its gap is high up
    behind = np.ravel_multi_index((10, 35), free.shape)  # 1.0 m in straight line, through the wall
    around = np.ravel_multi_index((25, 10), free.shape)  # 2.1 m, on the seed's side
    ties = np.array([behind, around], dtype=np.intp)
    assert nearest_by_path(ties, free, win, RES, seed, 1) == around
    travel = travel_distance_m(free, seed, RES, 1)
    assert travel[25, 10] < travel[10, 35]
    assert math.isfinite(float(travel[10, 35]))
    open_ties = np.array([around, np.ravel_multi_index((12, 25), free.shape)], dtype=np.intp)
    assert nearest_by_path(open_ties, free, win, RES, seed, 1) == open_ties[1]


def test_score_terms_are_the_planners_maps() -> None:
    grid = grid_with_wall()
    target, robot, other = Pose2D(3.0, 3.0, 0.5), Pose2D(2.0, 2.0, 0.0), Pose2D(4.0, 4.0, 0.0)
    cfg = WaitingConfig(area_size_m=4.0)
    result = waiting_position.WaitingPositionPlanner(cfg).solve(grid, [], target, [other], robot)
    assert result.found and result.maps is not None
    win = cell_window(grid, 1.0, 5.0, 1.0, 5.0)
    terms = score_terms(grid, [], target, [other], win, cfg)
    np.testing.assert_array_equal(terms.f_ob, result.maps.f_ob)
    np.testing.assert_array_equal(terms.f_pos, result.maps.f_pos)
    np.testing.assert_array_equal(terms.f_sd, result.maps.f_sd)
    assert terms.th_rad.shape == terms.d_h_m[terms.box].shape
    assert not terms.outside_sd[win.around(other.x_m, other.y_m, 0.5, RES)].any()


def test_the_planners_module_still_exports_every_part() -> None:
    for name in waiting_position.__all__:
        assert hasattr(waiting_position, name)
    assert waiting_position.WaitingConfig is waiting_types.WaitingConfig
    assert waiting_position.ScoreMaps is waiting_types.ScoreMaps
    assert waiting_position.WaitingPosition is waiting_types.WaitingPosition
    assert waiting_position.bearing_from_front_rad is waiting_scores.bearing_from_front_rad
    assert waiting_position.distance_to_seats_m is waiting_scores.distance_to_seats_m
    assert waiting_position.travel_distance_m is free_space.travel_distance_m
