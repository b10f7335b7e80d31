"""Monte Carlo localisation on a synthetic room with ray-cast scans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_test_maps import FRONT, ray_cast_scan, rig_scans, room

from attendant.navigation.errors import LocalizationError, UnknownMountError
from attendant.navigation.localization import (
    MclConfig,
    MonteCarloLocalizer,
    kld_sample_count,
    low_variance_indices,
)
from attendant.types import Odometry, Pose2D, wrap_angle
from attendant.world.grid import OccupancyGrid


def drive(
    mcl: MonteCarloLocalizer, grid: OccupancyGrid, steps: int, rng: np.random.Generator
) -> tuple[list[float], list[float]]:
    """Move the robot on a loop with slightly wrong odometry; position and yaw errors per step."""
    truth = Pose2D(1.2, 2.4, 0.0)
    odom = Pose2D(0.0, 0.0, 0.0)
    errors, yaw_errors = [], []
    for k in range(steps):
        step = Pose2D(0.05, 0.01 * math.sin(k / 7.0), 0.03)
        truth = truth.compose(step)
        noisy = Pose2D(step.x_m * 1.03 + rng.normal(0, 0.003), step.y_m + rng.normal(0, 0.003), step.yaw_rad * 1.02)
        odom = odom.compose(noisy)
        est = mcl.update(Odometry(0.1 * k, odom), rig_scans(grid, truth, rng))
        errors.append(math.hypot(est.pose.x_m - truth.x_m, est.pose.y_m - truth.y_m))
        yaw_errors.append(abs(wrap_angle(est.pose.yaw_rad - truth.yaw_rad)))
    return errors, yaw_errors


def test_tracks_from_a_known_pose_better_than_odometry() -> None:
    grid = room()
    rng = np.random.default_rng(0)
    mcl = MonteCarloLocalizer(grid, MclConfig(), np.random.default_rng(1))
    mcl.initialize(Pose2D(1.2, 2.4, 0.0), 0.05, 0.02)
    errors, yaw_errors = drive(mcl, grid, 60, rng)
    assert max(errors) < 0.08
    assert max(yaw_errors) < math.radians(2.0)
    assert float(np.sqrt(np.mean(np.square(errors)))) < 0.04
    _, cov = mcl.estimate()
    assert cov.shape == (3, 3)
    assert np.all(np.linalg.eigvalsh(cov) >= -1e-12)
    assert mcl.num_particles == MclConfig().min_particles


def test_recovers_after_a_kidnap() -> None:
    grid = room()
    rng = np.random.default_rng(2)
    mcl = MonteCarloLocalizer(grid, MclConfig(), np.random.default_rng(3))
    # Confidently wrong: 1 m and 30 deg off with a tight cloud; only injection can fix this.
    mcl.initialize(Pose2D(1.2 + 0.7, 2.4 - 0.7, math.radians(30.0)), 0.03, 0.01)
    errors, yaw_errors = drive(mcl, grid, 80, rng)
    assert errors[0] > 0.5
    assert max(errors[-20:]) < 0.1
    assert max(yaw_errors[-20:]) < math.radians(3.0)


def test_unknown_mount_is_a_typed_error_and_changes_nothing() -> None:
    grid = room()
    mcl = MonteCarloLocalizer(grid, MclConfig(), np.random.default_rng(4))
    mcl.initialize(Pose2D(1.2, 2.4, 0.0), 0.05, 0.02)
    before = mcl.particles.copy()
    scan = ray_cast_scan(grid, Pose2D(1.2, 2.4, 0.0), FRONT, "mystery", attach_mount=False)
    with pytest.raises(UnknownMountError, match="mystery"):
        mcl.update(Odometry(0.0, Pose2D(0.0, 0.0, 0.0)), [scan])
    assert np.array_equal(before, mcl.particles)
    # A configured mount makes the same scan usable.
    known = MonteCarloLocalizer(grid, MclConfig(mounts={"mystery": FRONT}), np.random.default_rng(4))
    known.initialize(Pose2D(1.2, 2.4, 0.0), 0.05, 0.02)
    est = known.update(Odometry(0.0, Pose2D(0.0, 0.0, 0.0)), [scan])
    assert math.hypot(est.pose.x_m - 1.2, est.pose.y_m - 2.4) < 0.05


def test_nan_and_inf_ranges_are_ignored() -> None:
    grid = room()
    truth = Pose2D(1.2, 2.4, 0.0)
    scan = ray_cast_scan(grid, truth, FRONT, "front")
    ranges = scan.ranges_m.copy()
    ranges[::3] = np.nan
    ranges[1::3] = -np.inf
    bad = type(scan)(**{**scan.__dict__, "ranges_m": ranges})
    mcl = MonteCarloLocalizer(grid, MclConfig(), np.random.default_rng(5))
    mcl.initialize(truth, 0.05, 0.02)
    est = mcl.update(Odometry(0.0, Pose2D(0.0, 0.0, 0.0)), [bad])
    assert math.hypot(est.pose.x_m - truth.x_m, est.pose.y_m - truth.y_m) < 0.05


def test_map_without_walls_is_refused() -> None:
    with pytest.raises(LocalizationError):
        MonteCarloLocalizer(OccupancyGrid(np.zeros((10, 10), np.int8), 0.05), MclConfig(), np.random.default_rng(0))


def test_kld_bound_and_low_variance_resampling() -> None:
    # Fox 2003: k = 2 bins, err 0.05, z 2.326 -> about 78 particles; grows about linearly in k.
    n2, n100 = kld_sample_count(np.array([2, 100]), 0.05, 2.326)
    assert n2 == pytest.approx((1 / 0.1) * (1 - 2 / 9 + math.sqrt(2 / 9) * 2.326) ** 3)
    assert 1000 < n100 < 1400
    w = np.array([0.1, 0.2, 0.3, 0.4])
    idx = low_variance_indices(w, 1000, np.random.default_rng(0))
    assert np.allclose(np.bincount(idx, minlength=4) / 1000, w, atol=0.002)


def test_scan_end_points_in_the_base_frame_skip_invalid_beams_and_subsample_evenly() -> None:
    from attendant.navigation.localization import even_subset, scan_endpoints_base
    from attendant.types import LaserScan

    ranges = np.linspace(1.0, 3.0, 181)
    ranges[::7] = np.nan
    ranges[3] = np.inf
    ranges[5] = 0.0
    mount = Pose2D(0.2, -0.1, math.pi / 2)
    scan = LaserScan(0.0, "front", -math.pi / 2, math.pi / 180, 0.1, 10.0, ranges, mount)
    every = scan_endpoints_base([scan], 1000, {})
    np.testing.assert_allclose(every, mount.transform_points(scan.points_xy()))
    few = scan_endpoints_base([scan], 20, {})
    assert few.shape == (20, 2)
    np.testing.assert_allclose(few[[0, -1]], every[[0, -1]])  # both ends kept
    assert list(even_subset(10, 4)) == [0, 3, 6, 9] and list(even_subset(5, 1)) == [0]
    # a scan with no mount and none configured is a typed error
    with pytest.raises(UnknownMountError):
        scan_endpoints_base([LaserScan(0.0, "rear", 0.0, 0.01, 0.1, 10.0, ranges)], 10, {})
