"""The torso rule of the stand-up: a rise whose torso points grow is seen, a hidden torso says nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.recognition.torso_rise import TorsoRiseConfig, TorsoRiseMonitor
from attendant.system.rising import RiseConfig
from attendant.types import FloatArray

DT_S = 0.1
YAW = math.pi / 2  # the seat faces +y
LEGS = np.array([0.0, 0.45])
ROBOT = np.array([1.0, 1.5])


def _torso(centre_y_m: float, count: int) -> FloatArray:
    """``count`` waist points spread 0.1 m around (0, centre_y_m), centroid exactly there."""
    angles = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
    return np.stack([0.1 * np.cos(angles), centre_y_m + 0.1 * np.sin(angles)], axis=1)


def _seated_then_rising(growth: float) -> list[tuple[float, FloatArray]]:
    """3 s seated (40 points at y 0.15), then a 1.6 s rise: 0.45 m forward (slow at first), the points growing by ``growth``."""
    out = [(i * DT_S, _torso(0.15, 40)) for i in range(30)]
    for k in range(1, 17):
        share = k / 16
        out.append(((29 + k) * DT_S, _torso(0.15 + 0.45 * share**2, round(40 * (1 + growth * share)))))
    return out


def _first_rise(monitor: TorsoRiseMonitor, frames: list[tuple[float, FloatArray]]) -> float | None:
    for stamp, points in frames:
        shift = monitor.update(stamp, LEGS, YAW, points, ROBOT)
        if shift is not None and shift >= 0.08:
            return stamp
    return None


def test_a_rise_whose_torso_comes_into_view_is_seen_early() -> None:
    frames = _seated_then_rising(growth=0.8)
    rise_start = 3.0
    found = _first_rise(TorsoRiseMonitor(TorsoRiseConfig()), frames)
    assert found is not None and found - rise_start <= 0.8
    # the symmetric 20 % rule rejects the frames once the points grew by a fifth
    late = _first_rise(TorsoRiseMonitor(TorsoRiseConfig(count_growth=0.2)), frames)
    assert late is None or late > found


def test_the_closed_loops_rise_watch_runs_this_monitor_with_its_own_parameters() -> None:
    frames = _seated_then_rising(growth=0.4)
    ours = TorsoRiseMonitor(TorsoRiseConfig())
    theirs = TorsoRiseMonitor(RiseConfig().torso())
    assert RiseConfig().torso() == TorsoRiseConfig()  # the defaults agree
    for stamp, points in frames:
        a = ours.update(stamp, LEGS, YAW, points, ROBOT)
        b = theirs.update(stamp, LEGS, YAW, points, ROBOT)
        assert (a is None) == (b is None)
        if a is not None and b is not None:
            assert a == pytest.approx(b)


def test_a_hidden_torso_says_nothing() -> None:
    monitor = TorsoRiseMonitor(TorsoRiseConfig())
    for i in range(30):
        monitor.update(i * DT_S, LEGS, YAW, _torso(0.15, 40), ROBOT)
    # half the torso hidden and the rest far forward: no verdict rather than a rise
    assert monitor.update(3.0, LEGS, YAW, _torso(0.4, 20), ROBOT) is None
    assert monitor.update(3.1, LEGS, YAW, _torso(0.15, 40), ROBOT) == pytest.approx(0.0, abs=1e-9)


def test_bad_input_gives_no_verdict_and_raises_nothing() -> None:
    monitor = TorsoRiseMonitor(TorsoRiseConfig())
    nan = np.array([math.nan, math.nan])
    assert monitor.update(0.0, nan, YAW, _torso(0.15, 40), ROBOT) is None
    assert monitor.update(0.1, LEGS, math.nan, _torso(0.15, 40), ROBOT) is None
    assert monitor.update(0.2, LEGS, YAW, np.zeros((0, 2)), ROBOT) is None
    assert monitor.update(0.3, LEGS, YAW, _torso(0.15, 40), nan) is None


def test_the_robot_moving_starts_a_new_baseline() -> None:
    monitor = TorsoRiseMonitor(TorsoRiseConfig())
    for i in range(15):
        monitor.update(i * DT_S, LEGS, YAW, _torso(0.15, 40), ROBOT)
    assert monitor.update(1.5, LEGS, YAW, _torso(0.15, 40), ROBOT) is not None
    # the robot moved 0.2 m: its view of the torso changed, so the baseline is formed again
    assert monitor.update(1.6, LEGS, YAW, _torso(0.3, 40), ROBOT + 0.2) is None


def test_the_configuration_is_checked() -> None:
    with pytest.raises(ValueError, match="count_drop"):
        TorsoRiseConfig(count_drop=1.5)
    with pytest.raises(ValueError):
        TorsoRiseConfig(shift_m=0.0)
