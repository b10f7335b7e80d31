"""The sensor-health monitor: each fault's reaction, and one log line per change."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from attendant.safety.watchdog import HealthVerdict, Reaction, SensorHealth, WatchdogConfig, expected_beams
from attendant.types import LaserScan, Odometry, Pose2D

N = 201


def _scan(frame: str, stamp: float, ranges: np.ndarray | None = None, angle_max: float | None = None) -> LaserScan:
    r = np.ones(N) if ranges is None else ranges
    return LaserScan(stamp, frame, -1.0, 0.01, 0.1, 30.0, r, angle_max_rad=angle_max)


def _odom(stamp: float, x: float = 0.0, yaw: float = 0.0) -> Odometry:
    return Odometry(stamp, Pose2D(x, 0.0, yaw))


def _healthy_until(health: SensorHealth, t_end: float, frames: tuple[str, ...] = ("front", "rear")) -> float:
    t = 0.0
    while t <= t_end + 1e-9:
        v = health.check([_scan(f, t) for f in frames], _odom(t), t)
        assert v == HealthVerdict(), v
        t = round(t + 0.025, 6)
    return t


def test_a_fresh_frame_carries_on() -> None:
    v = SensorHealth(WatchdogConfig()).check([_scan("front", 10.0), _scan("rear", 9.99)], _odom(10.0), 10.0)
    assert v.reaction is Reaction.CARRY_ON and v.ok and v.reason == ""


@pytest.mark.parametrize(
    ("scans", "odom", "stamp", "reason"),
    [
        ([], _odom(1.0), 1.0, "no scan"),
        ([_scan("front", math.nan)], _odom(1.0), 1.0, "scan from front has no valid stamp"),
        ([_scan("front", 1.0)], None, 1.0, "no odometry"),
        ([_scan("front", 1.0)], _odom(1.0, x=math.nan), 1.0, "odometry is not finite"),
        ([_scan("front", 1.0)], _odom(0.9), 1.0, "odometry is 100 ms old"),
        ([_scan("front", 1.0)], _odom(1001.0), 1.0, "odometry is 1000.000 s ahead of the scans"),
        ([_scan("front", 1.0, np.full(N, np.nan))], _odom(1.0), 1.0, "scan from front is blind: 0% valid beams"),
        ([_scan("front", 1.0, np.full(N, np.inf))], _odom(1.0), 1.0, "scan from front is blind: 0% valid beams"),
        ([_scan("front", 1.0, np.zeros(0))], _odom(1.0), 1.0, "scan from front is empty"),
        (
            [_scan("front", 1.0, np.ones(10), angle_max=1.0)],
            _odom(1.0),
            1.0,
            "scan from front has 10 beams, its angle range gives 201",
        ),
        ([_scan("front", math.inf)], _odom(1.0), math.inf, "frame stamp is not finite"),
    ],
)
def test_each_fault_of_a_first_frame_stops_the_robot(
    scans: list[LaserScan], odom: Odometry | None, stamp: float, reason: str
) -> None:
    v = SensorHealth(WatchdogConfig()).check(scans, odom, stamp)
    assert v.reaction is Reaction.STOP and not v.ok
    assert v.reason == reason


def test_a_scanner_that_goes_silent_stops_the_robot_within_100_ms_of_its_last_scan() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 1.0)
    last_rear = t - 0.025
    while True:
        v = health.check([_scan("front", t)], _odom(t), t)
        if not v.ok:
            break
        t = round(t + 0.025, 6)
    assert t - last_rear <= 0.1 + 1e-9
    assert v.reason.startswith("scan from rear is") and v.reason.endswith("ms old")


def test_odometry_that_stops_while_the_scans_go_on_stops_the_robot_within_100_ms() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 1.0)
    last_odom = _odom(t - 0.025)
    while health.check([_scan("front", t), _scan("rear", t)], last_odom, t).ok:
        t = round(t + 0.025, 6)
    assert t - last_odom.stamp_s <= 0.1 + 1e-9


def test_a_wrong_beam_count_against_the_scanners_usual_one_stops_the_robot() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 0.1)
    v = health.check([_scan("front", t, np.ones(10)), _scan("rear", t)], _odom(t), t)
    assert v.reason == "scan from front has 10 beams, the scanner gave 201 before"


def test_a_degraded_scan_slows_and_a_few_invalid_beams_carry_on() -> None:
    health = SensorHealth(WatchdogConfig())
    degraded = np.full(N, np.nan)
    degraded[:30] = 2.0  # 15 % valid
    v = health.check([_scan("front", 1.0, degraded)], _odom(1.0), 1.0)
    assert v.reaction is Reaction.SLOW and v.ok and "degraded: 15% valid" in v.reason
    speckled = np.ones(N)
    speckled[::10] = np.nan
    assert health.check([_scan("front", 1.025, speckled)], _odom(1.025), 1.025).reaction is Reaction.CARRY_ON


def test_time_going_back_stops_until_it_is_past_the_last_frame_again() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 1.0)
    v = health.check([_scan("front", t - 5.0), _scan("rear", t - 5.0)], _odom(t - 5.0), t - 5.0)
    assert v.reason == "time went back by 4.975 s"
    v = health.check([_scan("front", t - 4.975), _scan("rear", t - 4.975)], _odom(t - 4.975), t - 4.975)
    assert not v.ok
    assert health.check([_scan("front", t), _scan("rear", t)], _odom(t), t).ok


def test_scans_that_jumped_ahead_are_refused_and_time_is_not_taken_from_them() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 1.0)
    ahead = t + 5.0
    for k in range(10):  # 0.25 s of scans 5 s ahead of the odometry
        v = health.check([_scan("front", ahead + 0.025 * k), _scan("rear", ahead + 0.025 * k)], _odom(t), ahead)
        assert v.reason.endswith("ms old") and v.fault == "odometry stale"
        t = round(t + 0.025, 6)
    # back on time: no "time went back", no "time jumped ahead"
    assert health.check([_scan("front", t), _scan("rear", t)], _odom(t), t).ok


def test_scans_behind_odometry_stop_the_robot() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 1.0)
    # scans 5 s behind the odometry: time goes back on the scans, and the odometry is ahead
    assert not health.check([_scan("front", t + 0.025), _scan("rear", t + 0.025)], _odom(t + 5.0), t + 0.025).ok


def test_an_odometry_jump_stops_the_robot_for_that_frame() -> None:
    health = SensorHealth(WatchdogConfig())
    t = _healthy_until(health, 0.5)
    v = health.check([_scan("front", t), _scan("rear", t)], _odom(t, x=1.0), t)
    assert v.reason.startswith("odometry jumped 1.00 m")
    t = round(t + 0.025, 6)
    assert health.check([_scan("front", t), _scan("rear", t)], _odom(t, x=1.0), t).ok
    t = round(t + 0.025, 6)
    assert health.check([_scan("front", t), _scan("rear", t)], _odom(t, x=1.0, yaw=1.0), t).reason.startswith(
        "odometry jumped 0.00 m and 1.00 rad"
    )


def test_a_jump_ahead_in_time_stops_one_frame() -> None:
    health = SensorHealth(WatchdogConfig())
    _healthy_until(health, 0.5)
    assert health.check([_scan("front", 10.0), _scan("rear", 10.0)], _odom(10.0), 10.0).reason.startswith(
        "time jumped ahead by 9.500 s"
    )
    assert health.check([_scan("front", 10.025), _scan("rear", 10.025)], _odom(10.025), 10.025).ok


def test_a_required_scanner_never_seen_stops_the_robot() -> None:
    health = SensorHealth(WatchdogConfig(required_frames=("front", "rear")))
    assert health.check([_scan("front", 1.0)], _odom(1.0), 1.0).reason == "no scan from rear"


def test_one_log_line_per_fault_change(caplog: pytest.LogCaptureFixture) -> None:
    health = SensorHealth(WatchdogConfig())
    with caplog.at_level(logging.INFO, logger="attendant.health"):
        t = _healthy_until(health, 0.2)
        for _ in range(20):  # 20 frames with the odometry frozen at t - 0.025
            health.check([_scan("front", t), _scan("rear", t)], _odom(0.2), t)
            t = round(t + 0.025, 6)
        health.check([_scan("front", 0.0), _scan("rear", 0.0)], _odom(0.0), 0.0)  # time went back
        health.check([_scan("front", t), _scan("rear", t)], _odom(t), t)
    lines = [r.getMessage() for r in caplog.records]
    # frozen odometry (one line, though its age grows every frame), then time went back
    # (one line), then healthy again (one line)
    assert len(lines) == 3, lines
    assert lines[0] == "stopping the robot: odometry is 75 ms old (t=0.275 s)"
    assert "time went back" in lines[1]
    assert lines[2].startswith("inputs healthy again") and "time went back cleared" in lines[2]


def test_expected_beams_from_the_angle_range() -> None:
    assert expected_beams(_scan("front", 0.0, angle_max=1.0)) == 201
    assert expected_beams(_scan("front", 0.0)) is None


def test_config_is_validated() -> None:
    with pytest.raises(ValueError, match="min_valid_share"):
        WatchdogConfig(min_valid_share=0.5, slow_valid_share=0.2)
    with pytest.raises(ValueError):
        WatchdogConfig(max_scan_age_s=0.0)
