"""The target lock: acquisition, a 2 s occlusion by a crossing bystander, no transfer to a bystander."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.tracking.bench import StraightWalker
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


def _run(tracker_cfg: TrackerConfig, occlusion: tuple[float, float], steps: int) -> tuple[list, TargetLock, list]:
    rng = np.random.default_rng(7)
    target = StraightWalker((2.0, 0.0), (0.6, 0.0))
    # The bystander walks across the line of sight at the target's range and stays near it.
    bystander = StraightWalker((2.8, -2.4), (0.6, 1.2))
    tracker = PeopleTracker(tracker_cfg)
    lock = TargetLock(LockConfig())
    log = []
    for k in range(steps):
        t = k * DT
        hidden = {0} if occlusion[0] <= t < occlusion[1] else set()
        tracks = tracker.update(_dets([target, bystander], t, rng, hidden), t, None)
        state = lock.update(tracks, t, None)
        est = lock.target()
        log.append((t, state, lock.target_id, est, target.position(t), bystander.position(t)))
    return log, lock, tracks


@pytest.mark.parametrize("max_coast_s", [2.5, 1.0])  # the tracker bridges the gap, or the lock re-acquires
def test_lock_survives_a_two_second_occlusion_by_a_crossing_bystander(max_coast_s: float) -> None:
    log, lock, _ = _run(TrackerConfig(max_coast_s=max_coast_s), occlusion=(1.5, 3.5), steps=120)
    states = [s for _, s, *_ in log]
    assert LockState.COASTING in states[30:70]
    for t, state, _, est, (tx, ty), _bystander in log:
        if t < 0.3:
            continue
        assert est is not None
        err = math.hypot(est.x_m - tx, est.y_m - ty)
        if state is LockState.LOCKED:
            assert err < 0.3, (t, err)  # locked means on the target, never on the bystander
        else:
            assert err < 1.5, (t, err)
    assert states[-1] is LockState.LOCKED
    assert (lock.reacquisitions > 0) == (max_coast_s < 2.0)


def test_lock_is_not_transferred_to_a_bystander_when_the_target_vanishes() -> None:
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


def _track(track_id: int, t: float, x: float, y: float, coasting: bool = False) -> Track:
    return Track(track_id, t, "map", x, y, 0.0, 0.0, 0.0, np.eye(5) * 0.01, 1.0, coasting)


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


def _moving(track_id: int, t: float, x: float, y: float, vx: float, vy: float = 0.0) -> Track:
    return Track(track_id, t, "map", x, y, vx, vy, 0.0, np.eye(5) * 0.01, 1.0, False)


def _swap_run(swap: bool, companion: bool = False) -> TargetLock:
    """The target walks at 1 m/s along x past someone at x = 3 m (standing, or walking beside it)."""
    lock = TargetLock(LockConfig())
    for k in range(60):
        t = 0.1 * k
        tx = 1.0 + 1.0 * min(t, 2.0)  # the target walks to x = 3 m by t = 2 s ...
        ox, ovx = (tx, 1.0) if companion else (3.0, 0.0)
        if t >= 2.0 and (swap or companion):
            # ... and its track stops there, while the other track walks on as the target did
            target, other = _moving(1, t, 3.0 if swap else tx, 0.0, 0.0), _moving(2, t, 1.0 + t, 0.3, 1.0)
        elif t >= 2.0:
            target, other = _moving(1, t, 1.0 + t, 0.0, 1.0), _moving(2, t, 3.0, 0.3, 0.0)  # it walks on
        else:
            target, other = _moving(1, t, tx, 0.0, 1.0), _moving(2, t, ox, 0.3, ovx)
        lock.update([target, other], t, None)
    return lock


def test_identity_swap_at_a_standing_bystander_is_undone() -> None:
    swapped = _swap_run(swap=True)
    assert swapped.target_id == 2 and swapped.reacquisitions == 1  # the lock followed the walker on
    passed = _swap_run(swap=False)
    assert passed.target_id == 1 and passed.reacquisitions == 0  # no swap: nothing changes
    # a companion walking beside the target walks on when the target stops: the lock stays
    stopped = _swap_run(swap=False, companion=True)
    assert stopped.target_id == 1 and stopped.reacquisitions == 0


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
            tracks = [_moving(1, t, 1.0 + t, 0.0, 1.0), bystander]
        else:
            tracks = [_track(1, t, 2.62, 0.58), bystander]
            if new_track:
                tracks.append(_track(3, t, 3.0, 0.0))
        lock.update(tracks, t, None)
    return lock


def test_a_swap_onto_a_hidden_bystander_is_undone_though_the_target_stopped() -> None:
    swapped = _hidden_bystander_run(new_track=True)
    assert swapped.target_id == 3 and swapped.reacquisitions == 1
    # without a new track where the target went, the lock stays (no one to hand over to)
    alone = _hidden_bystander_run(new_track=False)
    assert alone.target_id == 1 and alone.reacquisitions == 0


def test_a_target_who_walks_up_to_a_bystander_keeps_the_lock() -> None:
    # the target walks to the bystander and stands beside them (0.3 m); a new track elsewhere
    # (clutter beyond the bystander, farther from where the target was heading) takes nothing
    lock = TargetLock(LockConfig())
    for k in range(50):
        t = 0.1 * k
        tx = 1.0 + min(t, 1.3)
        tracks = [_moving(1, t, tx, 0.5, 1.0 if t < 1.3 else 0.0), _track(2, t, 2.6, 0.6, coasting=t >= 1.3)]
        if t >= 1.3:
            tracks.append(_track(3, t, 3.4, 1.8))
        lock.update(tracks, t, None)
    assert lock.target_id == 1 and lock.reacquisitions == 0


def test_a_target_last_seen_still_stays_coasting_longer_than_a_walker() -> None:
    for speed, expected in ((0.0, LockState.COASTING), (1.0, LockState.LOST)):
        lock = TargetLock(LockConfig(lost_after_s=2.5, still_lost_after_s=20.0))
        lock.update([_moving(1, 0.0, 2.0, 0.0, speed)], 0.0, None)
        for k in range(1, 81):  # unseen for 8 s
            state = lock.update([], 0.1 * k, None)
        assert state is expected
        assert lock.target_id == 1
