"""The stop for a walking target gone unseen (attendant.system.unseen)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from attendant.system.unseen import UnseenConfig, UnseenWatch, look_rate
from attendant.types import LockState, Pose2D, Track


def _track(vx: float, x: float = 2.0, coasting: bool = False, stamp: float = 0.0) -> Track:
    return Track(3, stamp, "map", x, 1.0, vx, 0.0, 0.0, np.eye(5), coasting=coasting)


def test_a_walking_target_that_coasts_stops_the_robot_and_is_looked_for_ahead() -> None:
    watch = UnseenWatch(UnseenConfig(stop_after_s=0.0, look_ahead_s=1.0))
    assert watch.update(0.0, LockState.LOCKED, _track(1.2)) is None
    unseen = watch.update(0.1, LockState.COASTING, _track(1.1, x=2.12, coasting=True))
    assert unseen is not None and unseen.since_s == 0.1 and unseen.unseen_s == 0.0
    # looked for where the last measured state walks to in look_ahead_s
    assert math.isclose(unseen.look_x_m, 3.2) and math.isclose(unseen.look_y_m, 1.0)
    later = watch.update(0.6, LockState.COASTING, _track(0.4, x=2.5, coasting=True))
    assert later is not None and math.isclose(later.unseen_s, 0.5) and later.look_x_m == unseen.look_x_m
    assert "unseen for 0.5 s" in later.reason
    # measured again: the stop ends
    assert watch.update(0.7, LockState.LOCKED, _track(1.0, x=2.6)) is None


def test_a_standing_or_seated_target_that_coasts_does_not_stop_the_robot() -> None:
    watch = UnseenWatch()
    watch.update(0.0, LockState.LOCKED, _track(0.1))
    assert watch.update(0.1, LockState.COASTING, _track(0.1, coasting=True)) is None
    assert watch.update(5.0, LockState.COASTING, _track(0.0, coasting=True)) is None


def test_the_stop_waits_stop_after_s_and_a_lost_lock_or_no_target_ends_the_watch() -> None:
    watch = UnseenWatch(UnseenConfig(stop_after_s=0.2))
    watch.update(0.0, LockState.LOCKED, _track(1.0))
    assert watch.update(0.1, LockState.COASTING, _track(1.0, coasting=True)) is None
    assert watch.update(0.2, LockState.COASTING, _track(1.0, coasting=True)) is None
    assert watch.update(0.3, LockState.COASTING, _track(1.0, coasting=True)) is not None
    # LOST is the pipeline's own stop; coasting again later counts from then
    assert watch.update(0.4, LockState.LOST, _track(1.0, coasting=True)) is None
    assert watch.update(0.5, LockState.COASTING, _track(1.0, coasting=True)) is None
    # never measured: nothing to look for
    fresh = UnseenWatch(UnseenConfig(stop_after_s=0.0))
    assert fresh.update(0.0, LockState.COASTING, _track(1.0, coasting=True)) is None
    assert fresh.update(0.1, LockState.NONE, None) is None


def test_a_nan_velocity_does_not_stop_the_robot_by_itself_nor_raise() -> None:
    watch = UnseenWatch(UnseenConfig(stop_after_s=0.0))
    watch.update(0.0, LockState.LOCKED, replace(_track(1.0), vx_mps=math.nan))
    assert watch.update(0.1, LockState.COASTING, _track(1.0, coasting=True)) is None


@pytest.mark.parametrize(("x", "y", "sign"), [(3.0, 1.0, 1.0), (1.0, -1.0, -1.0), (2.0, 0.0, 0.0)])
def test_look_rate_turns_towards_the_point_within_the_limit(x: float, y: float, sign: float) -> None:
    cfg = UnseenConfig(look_gain_per_s=1.5, look_max_radps=0.8)
    rate = look_rate(Pose2D(0.0, 0.0, 0.0), x, y, cfg)
    assert abs(rate) <= cfg.look_max_radps
    assert (rate > 0.0) - (rate < 0.0) == sign
    assert look_rate(Pose2D(0.0, 0.0, 0.0), -1.0, 0.01, cfg) == cfg.look_max_radps  # behind: the limit
