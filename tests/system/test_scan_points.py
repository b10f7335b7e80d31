"""Safety scan points: a fixed angular subset of each scan, placed in the map frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.navigation.localization import scan_endpoints_base
from attendant.safety.scan_points import scan_points_map
from attendant.system.config import AttendantConfig
from attendant.types import LaserScan, Pose2D


def _scan(ranges: np.ndarray, mount: Pose2D | None) -> LaserScan:
    n = ranges.size
    return LaserScan(
        stamp_s=0.0,
        frame_id="laser",
        angle_min_rad=-0.75 * math.pi,
        angle_increment_rad=1.5 * math.pi / (n - 1),
        range_min_m=0.1,
        range_max_m=30.0,
        ranges_m=ranges,
        mount=mount,
    )


def test_matches_the_base_frame_points_moved_into_the_map() -> None:
    rng = np.random.default_rng(0)
    scans = [
        _scan(rng.uniform(0.5, 8.0, 1081), Pose2D(0.2, 0.1, 0.3)),
        _scan(rng.uniform(0.5, 8.0, 1081), Pose2D(-0.2, 0.0, math.pi)),
    ]
    pose = Pose2D(3.0, -1.0, 1.2)
    expected = pose.transform_points(scan_endpoints_base(scans, 360, {}))
    np.testing.assert_allclose(scan_points_map(scans, pose, 360), expected, atol=1e-12)


def test_invalid_beams_are_dropped_and_the_spacing_stays_fixed() -> None:
    ranges = np.full(1081, 2.0)
    ranges[::2] = np.nan
    ranges[1::4] = np.inf
    ranges[3::8] = 0.0
    pts = scan_points_map([_scan(ranges, Pose2D(0.0, 0.0, 0.0))], Pose2D(0.0, 0.0, 0.0), 360)
    assert pts.shape[0] > 0 and np.all(np.isfinite(pts))
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), 2.0)
    # only beams of the fixed subset: every point's angle is one of the subset's angles
    subset = scan_points_map([_scan(np.full(1081, 2.0), Pose2D(0.0, 0.0, 0.0))], Pose2D(0.0, 0.0, 0.0), 360)
    d = np.hypot(pts[:, None, 0] - subset[None, :, 0], pts[:, None, 1] - subset[None, :, 1]).min(axis=1)
    assert d.max() < 1e-9


def test_a_scan_without_a_mount_is_skipped_and_the_others_count() -> None:
    good = _scan(np.full(1081, 3.0), Pose2D(0.0, 0.0, 0.0))
    pts = scan_points_map([_scan(np.full(1081, 3.0), None), good], Pose2D(0.0, 0.0, 0.0), 360)
    assert pts.shape == (360, 2)
    assert scan_points_map([], Pose2D(0.0, 0.0, 0.0), 360).shape == (0, 2)


def test_beams_beyond_the_safety_range_are_left_out() -> None:
    ranges = np.where(np.arange(1081) % 2 == 0, 1.5, 4.0)
    scan = _scan(ranges, Pose2D(0.3, 0.0, 0.0))
    pts = scan_points_map([scan], Pose2D(1.0, 2.0, 0.5), 1081, max_range_m=2.5)
    sensor = Pose2D(1.0, 2.0, 0.5).compose(Pose2D(0.3, 0.0, 0.0))
    np.testing.assert_allclose(np.hypot(pts[:, 0] - sensor.x_m, pts[:, 1] - sensor.y_m), 1.5)
    assert pts.shape == (541, 2)
    assert scan_points_map([scan], Pose2D(1.0, 2.0, 0.5), 1081).shape == (1081, 2)


def test_a_safety_range_shorter_than_the_stop_checks_reach_is_refused() -> None:
    with pytest.raises(ValueError, match="safety_range_m"):
        AttendantConfig(safety_range_m=1.0)
    AttendantConfig(safety_range_m=2.5)
