"""Benchmark helpers: the exact stop-and-go timing used for the RRT* baseline."""

from __future__ import annotations

import numpy as np

from attendant.navigation.benchmark import ColdResult, paired_comparison, stop_and_go_timing
from attendant.navigation.planner import PlannerConfig


def test_stop_and_go_stays_on_the_polyline_within_the_limits() -> None:
    cfg = PlannerConfig()
    poly = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 0.4]])
    traj = stop_and_go_timing(poly, cfg)
    on_first = np.isclose(traj.y_m, 0.0) & (traj.x_m <= 3.0 + 1e-12)
    on_second = np.isclose(traj.x_m, 3.0) & (traj.y_m >= -1e-12) & (traj.y_m <= 0.4 + 1e-12)
    assert np.all(on_first | on_second)
    assert np.hypot(traj.vx_mps, traj.vy_mps).max() <= cfg.max_speed_mps + 1e-12
    assert np.hypot(*traj.accelerations().T).max() <= cfg.max_accel_mps2 + 1e-9
    assert np.allclose([traj.x_m[-1], traj.y_m[-1], traj.vx_mps[-1], traj.vy_mps[-1]], [3.0, 0.4, 0.0, 0.0])
    # 3 m: 1 s up to 1 m/s, 2 s cruise, 1 s down; 0.4 m: triangular, 2 * sqrt(0.4) s.
    assert abs(traj.duration_s - (4.0 + 2 * np.sqrt(0.4))) < 1e-9


def test_paired_comparison_counts_only_problems_both_solved() -> None:
    ours = [ColdResult(1.0, 5.0, 0.01), ColdResult(1.1, 6.0, 0.02), ColdResult(None, None, 0.03)]
    theirs = [ColdResult(1.05, 6.0, 0.01), ColdResult(None, None, 0.02), ColdResult(1.2, 7.0, 0.03)]
    out = paired_comparison(ours, theirs)
    assert out["problems"] == 3 and out["both_succeeded"] == 1
    assert out["ours_success_rate"] == out["rrtstar_success_rate"] == 2 / 3
    assert out["ours_length_ratio_median"] == 1.0 and out["rrtstar_length_ratio_median"] == 1.05
    assert out["ours_shorter_fraction"] == 1.0 and out["ours_faster_fraction"] == 1.0
    assert out["rrtstar_faster_fraction"] == 0.0
    assert out["duration_ratio_median"] == 5.0 / 6.0
