"""The target lock, rule by rule (the rules are listed in :mod:`attendant.tracking.lock`)."""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np
import pytest

from attendant.evaluation.tracking.bench import StraightWalker
from attendant.tracking.lock import LockConfig, TargetLock
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.types import Detection, LockState, Pose2D, Track

DT = 0.05


def _dets(people: list[StraightWalker], t: float, rng: np.random.Generator, hidden: set[int]) -> list[Detection]:
    out = []
    for i, p in enumerate(people):
        if i in hidden:
            continue
        x, y = p.position(t)
        out.append(Detection(t, "base", x + rng.normal(0, 0.03), y + rng.normal(0, 0.03), 0.9))
    return out


def _track(
    track_id: int, t: float, x: float, y: float, vx: float = 0.0, vy: float = 0.0, *, coasting: bool = False
) -> Track:
    """A track at ``(x, y)`` m moving at ``(vx, vy)`` m/s, with a covariance of 0.01 on the diagonal."""
    return Track(track_id, t, "map", x, y, vx, vy, 0.0, np.eye(5) * 0.01, 1.0, coasting)


def _predicted_x(x_m: float, vx_mps: float, unseen_s: float) -> float:
    """The lock's extrapolation of a target last measured at ``x_m`` (default ``coast_velocity_time_s`` 1 s)."""
    return x_m + vx_mps * (1.0 - math.exp(-unseen_s))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("lost_after_s", 0.0),
        ("identity_watch_radius_m", math.nan),
        ("still_lost_after_s", math.inf),
        ("reacquire_speed_mps", -0.1),
        ("identity_updates", 0),
        ("identity_check_s", (2.0, 0.5)),
        ("reacquire_ambiguity_ratio", 0.9),
    ],
)
def test_config_rejects_a_bad_value_naming_the_field(field: str, value: Any) -> None:
    with pytest.raises(ValueError, match=field):
        LockConfig(**{field: value})


# Rule 1: acquire


def test_acquires_the_person_in_front_or_the_requested_id() -> None:
    rng = np.random.default_rng(9)
    people = [
        StraightWalker((-2.0, 0.0), (0, 0)),
        StraightWalker((2.5, 0.3), (0, 0)),
        StraightWalker((1.0, 2.0), (0, 0)),
    ]
    robot = Pose2D(10.0, 5.0, math.pi / 2)  # the tracks are in a fixed frame; the robot faces +y
    world = [StraightWalker(tuple(robot.transform_points(np.array([p.start_xy_m]))[0]), (0, 0)) for p in people]
    tracker = PeopleTracker(TrackerConfig())
    lock = TargetLock(LockConfig())
    for k in range(6):
        t = k * DT
        tracks = tracker.update(_dets(world, t, rng, set()), t, None)
        lock.update(tracks, t, robot)
    target = lock.target()
    assert target is not None and lock.state is LockState.LOCKED
    assert (target.x_m, target.y_m) == pytest.approx(world[1].start_xy_m, abs=0.1)
    by_id = TargetLock(LockConfig(), target_id=tracks[0].track_id)
    by_id.update(tracks, t, robot)
    assert by_id.target_id == tracks[0].track_id


def test_acquires_no_one_behind_aside_beyond_reach_or_unmeasured() -> None:
    lock = TargetLock(LockConfig())
    elsewhere = [
        _track(1, 0.0, -1.0, 0.0),  # behind
        _track(2, 0.0, 2.0, 2.0),  # 45 degrees aside
        _track(3, 0.0, 3.5, 0.0),  # beyond 3 m
        _track(4, 0.0, 1.5, 0.0, coasting=True),  # in front, not measured
    ]
    assert lock.update(elsewhere, 0.0, None) is LockState.NONE
    assert lock.target_id is None and lock.target() is None
    in_front = [_track(5, 0.1, 2.5, 0.5), _track(6, 0.1, 1.2, -0.3)]
    assert lock.update([*elsewhere, *in_front], 0.1, None) is LockState.LOCKED
    assert lock.target_id == 6  # the nearer of the two in front


# Rule 2: keep


def test_keeps_the_target_track_while_it_is_measured() -> None:
    lock = TargetLock(LockConfig())
    lock.update([_track(1, 0.0, 2.0, 0.0)], 0.0, None)
    for k in range(1, 20):  # someone nearer steps in front; the target's track is still measured
        own = _track(1, 0.1 * k, 2.0 + 0.05 * k, 0.0, 0.5)
        state = lock.update([_track(2, 0.1 * k, 1.0, 0.0), own], 0.1 * k, None)
        assert state is LockState.LOCKED and lock.target() is own
    assert lock.target_id == 1 and lock.reacquisitions == 0


# Rule 3: re-acquire


def _lose_a_walker(lock: TargetLock) -> None:
    """The target walks at 1 m/s along x to (2, 0), measured until t = 1 s; then its track is gone."""
    for k in range(11):
        lock.update([_track(1, 0.1 * k, 1.0 + 0.1 * k, 0.0, 1.0)], 0.1 * k, None)
    assert lock.target_id == 1 and lock.state is LockState.LOCKED


@pytest.mark.parametrize("max_coast_s", [2.5, 1.0])  # the tracker bridges the gap, or the lock re-acquires
def test_lock_survives_a_two_second_occlusion_by_a_crossing_bystander(max_coast_s: float) -> None:
    rng = np.random.default_rng(7)
    target = StraightWalker((2.0, 0.0), (0.6, 0.0))
    # The bystander walks across the line of sight at the target's range and stays near it.
    bystander = StraightWalker((2.8, -2.4), (0.6, 1.2))
    tracker = PeopleTracker(TrackerConfig(max_coast_s=max_coast_s))
    lock = TargetLock(LockConfig())
    states = []
    for k in range(120):
        t = k * DT
        hidden = {0} if 1.5 <= t < 3.5 else set()
        state = lock.update(tracker.update(_dets([target, bystander], t, rng, hidden), t, None), t, None)
        states.append(state)
        est = lock.target()
        if t < 0.3:
            continue
        assert est is not None
        tx, ty = target.position(t)
        err = math.hypot(est.x_m - tx, est.y_m - ty)
        if state is LockState.LOCKED:
            assert err < 0.3, (t, err)  # locked means on the target, never on the bystander
        else:
            assert err < 1.5, (t, err)
    assert LockState.COASTING in states[30:70]
    assert states[-1] is LockState.LOCKED
    assert (lock.reacquisitions > 0) == (max_coast_s < 2.0)


def test_a_new_track_near_the_prediction_takes_over() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    for k in range(11, 15):
        assert lock.update([], 0.1 * k, None) is LockState.COASTING
    x = _predicted_x(2.0, 1.0, 0.5)
    state = lock.update([_track(5, 1.5, x + 0.05, 0.05, 0.6)], 1.5, None)
    assert state is LockState.LOCKED and lock.target_id == 5 and lock.reacquisitions == 1


def test_a_bystander_known_before_the_loss_does_not_take_over() -> None:
    rng = np.random.default_rng(8)
    target = StraightWalker((2.0, 0.0), (0.0, 0.0))
    bystander = StraightWalker((2.0, 0.8), (0.0, 0.0))
    tracker = PeopleTracker(TrackerConfig(max_coast_s=1.0))
    lock = TargetLock(LockConfig(lost_after_s=2.0, still_lost_after_s=2.0))
    states = []
    for k in range(140):
        t = k * DT
        hidden = {0} if t >= 2.0 else set()
        tracks = tracker.update(_dets([target, bystander], t, rng, hidden), t, None)
        states.append(lock.update(tracks, t, None))
        if k == 30:
            target_id = lock.target_id
            bystander_id = next(tr.track_id for tr in tracks if tr.track_id != target_id)
    assert lock.target_id == target_id != bystander_id
    assert states[50] is LockState.COASTING and states[-1] is LockState.LOST
    assert lock.reacquisitions == 0
    # the same with a walker: known before the loss, it may even step onto the prediction
    lock = TargetLock(LockConfig())
    for k in range(11):
        walker = _track(2, 0.1 * k, 0.1 * k, 1.0, 1.0)
        lock.update([_track(1, 0.1 * k, 1.0 + 0.1 * k, 0.0, 1.0), walker], 0.1 * k, None)
    x = _predicted_x(2.0, 1.0, 0.2)
    assert lock.update([_track(2, 1.2, x, 0.0, 0.8)], 1.2, None) is LockState.COASTING
    # a new track where the target would be takes over, the walker measured on its way elsewhere
    walker = _track(2, 1.3, x + 0.05, 0.6, 0.3, 0.6)
    target = _track(3, 1.3, _predicted_x(2.0, 1.0, 0.3), 0.0, 0.7)
    assert lock.update([walker, target], 1.3, None) is LockState.LOCKED
    assert lock.target_id == 3


def test_a_new_track_must_be_measured_to_take_over() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    x = _predicted_x(2.0, 1.0, 0.2)
    assert lock.update([_track(5, 1.2, x, 0.0, 0.8, coasting=True)], 1.2, None) is LockState.COASTING
    assert lock.update([_track(5, 1.3, x + 0.08, 0.0, 0.8)], 1.3, None) is LockState.LOCKED
    assert lock.target_id == 5


def test_the_reacquisition_radius_grows_with_the_time_unseen() -> None:
    lock = TargetLock(LockConfig())  # radius 0.6 m + 0.8 m/s * t, the new track 1.5 m away
    for k in range(11):
        lock.update([_track(1, 0.1 * k, 2.0, 0.0)], 0.1 * k, None)
    for k in range(11, 22):  # unseen for up to 1.1 s: radius 1.48 m
        assert lock.update([_track(7, 0.1 * k, 2.0, 1.5)], 0.1 * k, None) is LockState.COASTING
    assert lock.update([_track(7, 2.2, 2.0, 1.5)], 2.2, None) is LockState.LOCKED  # 1.2 s: 1.56 m
    assert lock.target_id == 7


def test_a_new_track_moving_unlike_the_prediction_does_not_take_over() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    backwards = _track(6, 1.2, _predicted_x(2.0, 1.0, 0.2), 0.0, -1.0)
    assert lock.update([backwards], 1.2, None) is LockState.COASTING
    onwards = _track(7, 1.3, _predicted_x(2.0, 1.0, 0.3), 0.1, 0.75)
    assert lock.update([_track(6, 1.3, 2.1, 0.0, -1.0), onwards], 1.3, None) is LockState.LOCKED
    assert lock.target_id == 7


def test_a_bystander_born_again_where_they_stood_does_not_take_the_lock() -> None:
    lock = TargetLock(LockConfig(lost_after_s=2.5))
    for k in range(10):  # both tracked for a second, the bystander standing 0.7 m beyond the target
        lock.update([_track(1, 0.1 * k, 2.0, 0.0), _track(2, 0.1 * k, 2.7, 0.1)], 0.1 * k, None)
    assert lock.target_id == 1
    lock.update([_track(1, 1.0, 2.0, 0.0, coasting=True), _track(2, 1.0, 2.7, 0.1)], 1.0, None)
    # the standing bystander's track is dropped and born again as 3 where they stand
    for k in range(11, 19):
        state = lock.update([_track(3, 0.1 * k, 2.7, 0.1)], 0.1 * k, None)
    assert lock.target_id == 1 and state is LockState.COASTING and lock.reacquisitions == 0
    # a new track at the target's own place does take over
    state = lock.update([_track(3, 1.9, 2.7, 0.1), _track(4, 1.9, 2.05, 0.0)], 1.9, None)
    assert lock.target_id == 4 and state is LockState.LOCKED and lock.reacquisitions == 1


def test_two_new_tracks_about_as_near_the_prediction_take_nothing() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    x = _predicted_x(2.0, 1.0, 0.2)
    pair = [_track(8, 1.2, x, 0.3, 0.8), _track(9, 1.2, x, -0.35, 0.8)]
    assert lock.update(pair, 1.2, None) is LockState.COASTING
    x = _predicted_x(2.0, 1.0, 0.3)
    assert lock.update([_track(8, 1.3, x, 0.3, 0.8)], 1.3, None) is LockState.LOCKED  # one left
    assert lock.target_id == 8


# Rule 4: coast


def test_the_lock_coasts_on_the_trackers_prediction_then_on_its_own() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    predicted_by_tracker = _track(1, 1.1, 2.1, 0.0, 0.9, coasting=True)
    assert lock.update([predicted_by_tracker], 1.1, None) is LockState.COASTING
    assert lock.target() is predicted_by_tracker
    assert lock.update([], 1.5, None) is LockState.COASTING  # the track deleted
    own = lock.target()
    assert own is not None and own.track_id == 1 and own.coasting and own.stamp_s == 1.5
    assert (own.x_m, own.y_m) == pytest.approx((_predicted_x(2.0, 1.0, 0.5), 0.0))
    assert (own.vx_mps, own.vy_mps) == pytest.approx((math.exp(-0.5), 0.0))  # the velocity decays


def test_the_status_says_at_the_first_unmeasured_update_and_counts_the_time_unseen() -> None:
    lock = TargetLock(LockConfig(lost_after_s=1.0))
    assert lock.unseen_s is None and not lock.measured  # before the first lock
    _lose_a_walker(lock)
    assert lock.measured and lock.unseen_s == 0.0
    lock.update([_track(1, 1.1, 2.1, 0.0, 1.0, coasting=True)], 1.1, None)  # the first update without it
    assert not lock.measured and lock.state is LockState.COASTING
    assert lock.unseen_s == pytest.approx(0.1)
    for k in range(12, 22):
        lock.update([], 0.1 * k, None)
    assert lock.state is LockState.LOST and not lock.measured
    assert lock.unseen_s == pytest.approx(1.1)
    lock.update([_track(1, 2.2, 3.2, 0.0, 1.0)], 2.2, None)
    assert lock.measured and lock.unseen_s == 0.0


# Rule 5: lost


def test_a_target_last_seen_still_stays_coasting_longer_than_a_walker() -> None:
    for speed, expected in ((0.0, LockState.COASTING), (1.0, LockState.LOST)):
        lock = TargetLock(LockConfig(lost_after_s=2.5, still_lost_after_s=20.0))
        lock.update([_track(1, 0.0, 2.0, 0.0, speed)], 0.0, None)
        for k in range(1, 81):  # unseen for 8 s
            state = lock.update([], 0.1 * k, None)
        assert state is expected
        assert lock.target_id == 1


def test_a_lost_target_is_locked_again_when_its_track_is_measured() -> None:
    lock = TargetLock(LockConfig(lost_after_s=1.0))
    _lose_a_walker(lock)
    for k in range(11, 26):
        state = lock.update([], 0.1 * k, None)
    assert state is LockState.LOST
    assert lock.update([_track(1, 2.6, 5.0, 1.0)], 2.6, None) is LockState.LOCKED
    assert lock.target_id == 1 and lock.reacquisitions == 0


def test_a_requested_track_never_measured_is_lost_when_it_coasts_on() -> None:
    lock = TargetLock(LockConfig(), target_id=4)
    assert lock.update([_track(4, 0.0, 2.0, 0.0, coasting=True)], 0.0, None) is LockState.COASTING
    assert lock.update([_track(4, 0.1, 2.0, 0.0, coasting=True)], 0.1, None) is LockState.LOST
    assert lock.update([_track(4, 0.2, 2.0, 0.0)], 0.2, None) is LockState.LOCKED


# Rules 6 and 7: watch, swap by motion


def _swap_run(swap: bool, companion: bool = False, config: LockConfig | None = None) -> TargetLock:
    """The target walks at 1 m/s along x past someone at x = 3 m (standing, or walking beside it)."""
    lock = TargetLock(config if config is not None else LockConfig())
    for k in range(60):
        t = 0.1 * k
        tx = 1.0 + 1.0 * min(t, 2.0)  # the target walks to x = 3 m by t = 2 s ...
        ox, ovx = (tx, 1.0) if companion else (3.0, 0.0)
        if t >= 2.0 and (swap or companion):
            # ... and its track stops there, while the other track walks on as the target did
            target, other = _track(1, t, 3.0 if swap else tx, 0.0, 0.0), _track(2, t, 1.0 + t, 0.3, 1.0)
        elif t >= 2.0:
            target, other = _track(1, t, 1.0 + t, 0.0, 1.0), _track(2, t, 3.0, 0.3, 0.0)  # it walks on
        else:
            target, other = _track(1, t, tx, 0.0, 1.0), _track(2, t, ox, 0.3, ovx)
        lock.update([target, other], t, None)
    return lock


def test_identity_swap_at_a_standing_bystander_is_undone() -> None:
    swapped = _swap_run(swap=True)
    assert swapped.target_id == 2 and swapped.reacquisitions == 1  # the lock followed the walker on


def test_no_one_is_watched_while_the_target_walked_slower_than_identity_min_speed() -> None:
    swapped = _swap_run(swap=True, config=LockConfig(identity_min_speed_mps=1.5))
    assert swapped.target_id == 1 and swapped.reacquisitions == 0


def _newborn_run(last_step: int, other_at: dict[int, str] | None = None) -> list[int | None]:
    """The target walks at 1 m/s along x to x = 3 m by t = 2 s, where its track stops.

    From t = 2 s a newborn track walks on as the target did, except at the steps in
    ``other_at``: ``"still"`` (it does not move) or ``"coasting"`` (it is not measured).
    Returns the lock's target id after each step.
    """
    lock = TargetLock(LockConfig())
    ids = []
    for k in range(last_step + 1):
        t = 0.1 * k
        if t < 2.0:
            tracks = [_track(1, t, 1.0 + t, 0.0, 1.0)]
        else:
            how = (other_at or {}).get(k, "walking")
            other = _track(2, t, 1.0 + t, 0.2, 0.0 if how == "still" else 1.0, coasting=how == "coasting")
            tracks = [_track(1, t, 3.0, 0.0), other]
        lock.update(tracks, t, None)
        ids.append(lock.target_id)
    return ids


def test_identity_swap_to_a_newborn_is_undone() -> None:
    ids = _newborn_run(40)
    assert ids[26] == 1 and ids[27] == 2 and ids[-1] == 2  # tested from 0.5 s on, 3 updates in a row


@pytest.mark.parametrize(
    ("other_at", "handover_step"),
    [({26: "still"}, 29), ({26: "coasting"}, 28)],  # a miss restarts the count; an unmeasured update is skipped
)
def test_a_swap_needs_identity_updates_updates_in_a_row(other_at: dict[int, str], handover_step: int) -> None:
    ids = _newborn_run(40, other_at)
    assert ids[handover_step - 1] == 1 and ids[handover_step] == 2


# Rule 8: swap onto a hidden bystander


def _hidden_bystander_run(new_track: bool) -> TargetLock:
    """The target walks at 1 m/s to x = 3 m and stops there (at a seat) beside a bystander at (2.6, 0.6).

    At t = 2 s the target's track jumps onto the bystander (whose own track coasts: hidden
    behind the target) and stands there; with ``new_track`` the target is tracked on as a new track.
    """
    lock = TargetLock(LockConfig())
    for k in range(50):
        t = 0.1 * k
        bystander = _track(2, t, 2.6, 0.6, coasting=t >= 2.0)
        if t < 2.0:
            tracks = [_track(1, t, 1.0 + t, 0.0, 1.0), bystander]
        else:
            tracks = [_track(1, t, 2.62, 0.58), bystander]
            if new_track:
                tracks.append(_track(3, t, 3.0, 0.0))
        lock.update(tracks, t, None)
    return lock


def test_a_swap_onto_a_hidden_bystander_is_undone_though_the_target_stopped() -> None:
    swapped = _hidden_bystander_run(new_track=True)
    assert swapped.target_id == 3 and swapped.reacquisitions == 1


def test_after_a_swap_onto_a_hidden_bystander_without_a_new_track_the_lock_stays() -> None:
    alone = _hidden_bystander_run(new_track=False)  # no one to hand over to
    assert alone.target_id == 1 and alone.reacquisitions == 0


# Rule 9: no swap


def test_a_target_who_walks_past_a_standing_bystander_keeps_the_lock() -> None:
    passed = _swap_run(swap=False)
    assert passed.target_id == 1 and passed.reacquisitions == 0


def test_a_companion_who_walks_on_when_the_target_stops_does_not_take_the_lock() -> None:
    stopped = _swap_run(swap=False, companion=True)
    assert stopped.target_id == 1 and stopped.reacquisitions == 0


def test_a_target_who_stops_beside_a_newborn_keeps_the_lock() -> None:
    lock = TargetLock(LockConfig())
    for k in range(50):
        t = 0.1 * k
        walking = [_track(1, t, 1.0 + t, 0.0, 1.0)]
        stopped = [_track(1, t, 3.0, 0.0), _track(2, t, 3.3, 0.2)]  # clutter beside it is tracked, standing
        lock.update(walking if t < 2.0 else stopped, t, None)
    assert lock.target_id == 1 and lock.reacquisitions == 0


def test_a_target_who_walks_up_to_a_bystander_keeps_the_lock() -> None:
    # the target walks to the bystander and stands beside them (0.3 m); a new track elsewhere
    # (clutter beyond the bystander, farther from where the target was heading) takes nothing
    lock = TargetLock(LockConfig())
    for k in range(50):
        t = 0.1 * k
        tx = 1.0 + min(t, 1.3)
        tracks = [_track(1, t, tx, 0.5, 1.0 if t < 1.3 else 0.0), _track(2, t, 2.6, 0.6, coasting=t >= 1.3)]
        if t >= 1.3:
            tracks.append(_track(3, t, 3.4, 1.8))
        lock.update(tracks, t, None)
    assert lock.target_id == 1 and lock.reacquisitions == 0


# Rule 1, before the first lock: the nearest person walking away in front


def test_first_lock_takes_the_nearest_walker_going_away_when_no_one_is_in_the_cone(
    caplog: pytest.LogCaptureFixture,
) -> None:
    lock = TargetLock(LockConfig())
    robot = Pose2D(10.0, 5.0, math.pi / 2)  # the robot faces +y in the tracks' frame
    ahead = [
        _track(1, 0.0, 10.0, 9.5, 0.0, 1.0),  # 4.5 m ahead, walking away
        _track(2, 0.0, 7.5, 8.0, 0.0, 1.0),  # nearer (3.9 m), 40 deg aside, walking away
        _track(3, 0.0, 12.3, 7.8, 0.0, -1.1),  # nearer still (3.6 m), walking towards the robot
        _track(4, 0.0, 11.0, 8.5, 0.0, 0.1),  # nearer still (3.6 m), standing
        _track(5, 0.0, 10.0, 3.0, 0.0, -1.0),  # behind, walking away
    ]
    assert lock.update(ahead, 0.0, robot) is LockState.NONE  # nobody followed for settled_after_s yet
    # the handler on the lock's own logger, and the logger enabled: a library configuring logging in an
    # earlier test (dictConfig disables existing loggers) or one that stops "attendant" propagating
    # must not empty what this test reads
    logger = logging.getLogger("attendant.lock")
    was_disabled, floor = logger.disabled, logging.root.manager.disable
    logger.disabled = False
    logging.disable(logging.NOTSET)
    logger.addHandler(caplog.handler)
    try:
        with caplog.at_level("INFO", logger="attendant.lock"):
            for k in range(1, 7):
                t = 0.1 * k
                moved = [
                    _track(p.track_id, t, p.x_m + p.vx_mps * t, p.y_m + p.vy_mps * t, p.vx_mps, p.vy_mps) for p in ahead
                ]
                state = lock.update(moved, t, robot)
    finally:
        logger.removeHandler(caplog.handler)
        logger.disabled = was_disabled
        logging.disable(floor)
    assert state is LockState.LOCKED and lock.target_id == 2 and lock.acquired_by == "walking_away"
    assert "walking_away" in caplog.text and "track 2" in caplog.text


def test_first_lock_prefers_the_cone_and_the_wide_rule_never_reacquires() -> None:
    lock = TargetLock(LockConfig())
    for k in range(8):  # a walker going away at 4 m, and someone standing in the cone at 2.5 m
        t = 0.1 * k
        lock.update([_track(1, t, 4.0 + t, 0.0, 1.0), _track(2, t, 2.5, 0.3)], t, None)
    assert lock.target_id == 2 and lock.acquired_by == "cone"
    fresh = TargetLock(LockConfig())
    for k in range(8):
        t = 0.1 * k
        fresh.update([_track(1, t, 4.0 + t, 0.0, 1.0)], t, None)
    assert fresh.target_id == 1 and fresh.acquired_by == "walking_away"
    for k in range(8, 60):  # the target is gone for good; a new walker going away 5 m in front is not taken
        t = 0.1 * k
        state = fresh.update([_track(9, t, 4.0 + 0.1 * (k - 8), 3.5, 1.0)], t, None)
    assert state is LockState.LOST and fresh.target_id == 1 and fresh.reacquisitions == 0


def test_first_lock_beyond_its_reach_takes_no_one() -> None:
    lock = TargetLock(LockConfig(first_acquire_max_distance_m=4.0))
    for k in range(8):
        t = 0.1 * k
        state = lock.update([_track(1, t, 4.5 + t, 0.0, 1.0)], t, None)
    assert state is LockState.NONE and lock.acquired_by is None
    with pytest.raises(ValueError, match="first_acquire_half_angle_rad"):
        LockConfig(first_acquire_half_angle_rad=math.radians(100.0))


# Rule 3c: the prediction made for the candidate's own motion


def test_a_target_who_walked_on_for_four_seconds_is_found_where_they_walked_to() -> None:
    lock = TargetLock(LockConfig())
    for k in range(11):  # walking at 1.2 m/s along x, measured until t = 1 s (at x = 2.2 m)
        lock.update([_track(1, 0.1 * k, 1.0 + 0.12 * k, 0.0, 1.2)], 0.1 * k, None)
    for k in range(11, 50):
        lock.update([], 0.1 * k, None)
    # 4 s later they walk on 4.8 m further on: beyond the reach of the stopping prediction (3 m)
    state = lock.update([_track(7, 5.0, 2.2 + 4.8 + 0.1, 0.1, 1.15, 0.05)], 5.0, None)
    assert state is LockState.LOCKED and lock.target_id == 7
    # ... and one standing there is not taken: had they stopped, the target would be near x = 3.4 m
    lock = TargetLock(LockConfig())
    for k in range(11):
        lock.update([_track(1, 0.1 * k, 1.0 + 0.12 * k, 0.0, 1.2)], 0.1 * k, None)
    for k in range(11, 50):
        lock.update([], 0.1 * k, None)
    assert lock.update([_track(7, 5.0, 7.1, 0.1)], 5.0, None) is LockState.LOST


def test_a_newborn_that_took_over_keeps_the_targets_walk_until_its_own_velocity_settles() -> None:
    lock = TargetLock(LockConfig())
    for k in range(11):  # walking at 1.2 m/s along x, measured until t = 1 s (at x = 2.2 m)
        lock.update([_track(1, 0.1 * k, 1.0 + 0.12 * k, 0.0, 1.2)], 0.1 * k, None)
    x = _predicted_x(2.2, 1.2, 0.3)
    # the target's track is gone; a newborn where the target would be takes over, its velocity still its prior (0)
    lock.update([], 1.1, None)
    assert lock.update([_track(5, 1.3, x, 0.0, 0.2)], 1.3, None) is LockState.LOCKED and lock.target_id == 5
    assert lock.update([_track(5, 1.4, x + 0.1, 0.0, 0.3)], 1.4, None) is LockState.LOCKED
    for k in range(15, 50):  # hidden again, 3.6 s
        lock.update([], 0.1 * k, None)
    assert lock.state is LockState.LOST  # a walker: lost after lost_after_s (a stander would still coast)
    # they walked on: 3.6 s at 1.2 m/s from x + 0.1, beyond the reach of the stopping prediction
    walked = _track(9, 5.0, x + 0.1 + 1.2 * 3.6, 0.05, 1.15, 0.0)
    assert lock.update([walked], 5.0, None) is LockState.LOCKED and lock.target_id == 9


def test_a_new_track_walking_off_across_the_targets_way_does_not_take_over() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)  # walking at 1 m/s along x, lost at (2, 0)
    x = _predicted_x(2.0, 1.0, 0.4)
    across = _track(6, 1.4, x, 0.1, 0.1, 0.8)  # where the target would be, leaving through a side door
    back = _track(7, 1.4, x - 0.5, -0.3, -0.5)  # walking back towards where the robot is
    assert lock.update([across, back], 1.4, None) is LockState.COASTING
    assert lock.update([_track(8, 1.5, _predicted_x(2.0, 1.0, 0.5), 0.05, 0.7, 0.1)], 1.5, None) is LockState.LOCKED
    assert lock.target_id == 8


# Rule 3g: someone else's track born again


def _walk_with_a_follower(lock: TargetLock) -> None:
    """The target (track 1) walks at 1 m/s along x, someone (track 2) 0.9 m behind; both measured until t = 1 s."""
    for k in range(11):
        t = 0.1 * k
        lock.update([_track(1, t, 2.0 + t, 0.0, 1.0), _track(2, t, 1.1 + t, 0.1, 1.0)], t, None)
    assert lock.target_id == 1


def test_the_person_behind_the_target_born_again_does_not_take_over() -> None:
    lock = TargetLock(LockConfig(), target_id=1)
    _walk_with_a_follower(lock)
    for k in range(11, 16):  # both tracks gone
        assert lock.update([], 0.1 * k, None) is LockState.COASTING
    # a new track where the follower would be, walking on: the follower, not the target
    assert lock.update([_track(5, 1.6, 1.1 + 1.6, 0.1, 1.0)], 1.6, None) is LockState.COASTING
    assert lock.target_id == 1 and lock.reacquisitions == 0
    # a new track where the target would be takes over
    both = [_track(5, 1.7, 1.1 + 1.7, 0.1, 1.0), _track(6, 1.7, 2.0 + 1.7, 0.0, 1.0)]
    assert lock.update(both, 1.7, None) is LockState.LOCKED and lock.target_id == 6


# Rule 3h: whoever stands in the way hides the target


def test_a_new_track_between_the_robot_and_the_prediction_does_not_take_over() -> None:
    lock = TargetLock(LockConfig(reacquire_radius_m=1.5))
    robot = Pose2D(0.0, 0.0, 0.0)
    for k in range(11):  # the target stands 3 m ahead of the robot
        lock.update([_track(1, 0.1 * k, 3.0, 0.0)], 0.1 * k, robot)
    # someone steps in 1.1 m in front of where the target stood, on the line of sight: not the target
    assert lock.update([_track(4, 1.1, 1.9, 0.1)], 1.1, robot) is LockState.COASTING
    # the same 1.1 m off to the side of the target is within reach, and takes over
    assert lock.update([_track(4, 1.2, 1.9, 0.1), _track(5, 1.2, 3.0, 1.1)], 1.2, robot) is LockState.LOCKED
    assert lock.target_id == 5


# Rule 2: a track measured again where someone who hid the target would be is disowned


def test_the_targets_track_measured_again_on_the_person_behind_is_disowned() -> None:
    lock = TargetLock(LockConfig(), target_id=1)
    _walk_with_a_follower(lock)
    for k in range(11, 18):  # the target's track coasts, the follower's is gone
        t = 0.1 * k
        assert lock.update([_track(1, t, 2.0 + 1.0, 0.0, 0.3, coasting=True)], t, None) is LockState.COASTING
    # the target's track takes the follower's legs, where the follower would be
    taken = _track(1, 1.8, 1.1 + 1.8, 0.1, 1.0)
    assert lock.update([taken], 1.8, None) is LockState.COASTING
    assert lock.target() is not taken
    assert lock.update([_track(1, 1.9, 1.1 + 1.9, 0.1, 1.0)], 1.9, None) is LockState.COASTING  # for good
    # the target, found again as a new track where they would have walked to, takes over
    found = [_track(1, 2.0, 1.1 + 2.0, 0.1, 1.0), _track(8, 2.0, 2.0 + 2.0, 0.0, 1.0)]
    assert lock.update(found, 2.0, None) is LockState.LOCKED and lock.target_id == 8


def test_the_targets_track_measured_again_where_the_target_would_be_is_kept() -> None:
    lock = TargetLock(LockConfig(), target_id=1)
    _walk_with_a_follower(lock)
    for k in range(11, 18):
        t = 0.1 * k
        lock.update([_track(1, t, 2.0 + 1.0, 0.0, 0.3, coasting=True)], t, None)
    assert lock.update([_track(1, 1.8, 2.0 + 1.8, 0.0, 1.0)], 1.8, None) is LockState.LOCKED
    assert lock.target_id == 1 and lock.reacquisitions == 0


# Rule 7: a target's track that speeds up has not stopped


def test_a_newborn_where_a_slow_reference_predicts_does_not_take_the_lock_from_a_target_speeding_up() -> None:
    lock = TargetLock(LockConfig())
    for k in range(41):
        t = 0.1 * k
        # the target sets off at 0.6 m/s (its track's velocity lagging) and walks at 1.5 m/s from t = 1 s
        x = 1.0 + 0.6 * t if t < 1.0 else 1.6 + 1.5 * (t - 1.0)
        tracks = [_track(1, t, x, 0.0, 0.6 if t < 1.0 else 1.5)]
        if t >= 1.5:  # someone walks at 0.6 m/s where the reference (t = 0.5 s) predicts the target
            tracks.append(_track(2, t, 1.3 + 0.6 * (t - 0.5), 0.2, 0.6))
        lock.update(tracks, t, None)
    assert lock.target_id == 1 and lock.reacquisitions == 0


def test_a_new_track_with_a_nan_velocity_never_takes_over() -> None:
    lock = TargetLock(LockConfig())
    _lose_a_walker(lock)
    broken = _track(6, 1.3, _predicted_x(2.0, 1.0, 0.3), 0.0, math.nan, 0.0)
    assert lock.update([broken], 1.3, Pose2D(0.0, 0.0, 0.0)) is LockState.COASTING
    assert lock.target_id == 1 and lock.reacquisitions == 0
    fresh = TargetLock(LockConfig())
    assert fresh.update([_track(1, 0.0, 4.0, 0.0, math.nan, 0.0)], 0.0, None) is LockState.NONE
