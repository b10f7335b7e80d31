"""Which tracks the scanner could see: field of view, range and occlusion."""

from __future__ import annotations

import math

import numpy as np

from attendant.tracking.visibility import in_view
from attendant.types import LaserScan, Pose2D


def _scan() -> LaserScan:
    """A half-circle scan (1 deg beams) of a wall 5 m away, a post 1 m ahead, and a gap of nan readings at 60 deg."""
    angles = np.radians(np.arange(-90.0, 90.5, 1.0))
    ranges = np.full(angles.shape, 5.0)
    ranges[np.abs(np.degrees(angles)) <= 10.0] = 1.0
    ranges[np.abs(np.degrees(angles) - 60.0) <= 15.0] = np.nan
    return LaserScan(0.0, "laser", float(angles[0]), math.radians(1.0), 0.05, 8.0, ranges)


def test_points_behind_an_obstacle_out_of_view_or_range_are_not_visible() -> None:
    scan = _scan()
    pts = np.array(
        [
            [3.0, 0.0],  # behind the post
            [0.5, 0.0],  # in front of it
            [3.0, 3.0],  # clear line of sight, before the wall
            [4.0, -4.0],  # behind the wall (5.7 m)
            [0.0, -8.5],  # beyond the maximum range
            [-1.0, 0.0],  # behind the scanner
            [2.0, 2.0 * math.tan(math.radians(60.0))],  # where the beams returned nothing valid
        ]
    )
    assert in_view(scan, None, pts, 0.3).tolist() == [False, True, True, False, False, False, True]
    # A margin as long as the gap to the post lets a person stand just behind it.
    assert in_view(scan, None, np.array([[1.2, 0.0]]), 0.3).tolist() == [True]


def test_points_are_taken_into_the_scanner_frame() -> None:
    scan = _scan()
    pose = Pose2D(10.0, 5.0, math.pi / 2)  # scanner looks along +y of the fixed frame
    behind_post = pose.transform_points(np.array([[3.0, 0.0]]))
    clear = pose.transform_points(np.array([[3.0, 3.0]]))
    assert in_view(scan, pose, np.concatenate([behind_post, clear]), 0.3).tolist() == [False, True]
    assert in_view(scan, pose, np.zeros((0, 2)), 0.3).shape == (0,)


def test_malformed_scans_do_not_raise() -> None:
    pts = np.array([[1.0, 0.0], [0.0, 1.0]])
    flat = LaserScan(0.0, "laser", 0.0, 0.0, 0.05, 8.0, np.full(10, 2.0))
    assert in_view(flat, None, pts, 0.3).tolist() == [True, True]
    empty = LaserScan(0.0, "laser", 0.0, 0.01, 0.05, 8.0, np.zeros(0))
    assert in_view(empty, None, pts, 0.3).tolist() == [False, False]
