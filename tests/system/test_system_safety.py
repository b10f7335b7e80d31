"""Speed and separation monitoring against closed-form stopping distances."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from attendant.safety.separation import (
    SeatedTimer,
    SeparationConfig,
    limit_closing_speed,
    limit_speed_to_points,
    turning,
)
from attendant.types import Pose2D, Track, Twist2D


def _person(x: float, y: float, vx: float = 0.0, vy: float = 0.0, track_id: int = 1) -> Track:
    return Track(track_id, 0.0, "map", x, y, vx, vy, 0.0, np.eye(5))


CFG = SeparationConfig(robot_brake_mps2=0.8, human_brake_mps2=1.5, min_separation_m=0.75)


def test_speed_towards_a_standing_person_allows_stopping_short() -> None:
    # 1.55 m away: 0.8 m of room -> v = sqrt(2 * 0.8 * 0.8) = 1.131 m/s
    out, cut = limit_closing_speed(Twist2D(1.5, 0.0, 0.3), Pose2D(0.0, 0.0, 0.0), [_person(1.55, 0.0)], CFG)
    assert cut
    assert out.vx_mps == pytest.approx(math.sqrt(2 * 0.8 * 0.8))
    assert out.wz_radps == 0.3
    # a robot braking from that speed at 0.8 m/s^2 stops exactly at the minimum separation
    assert 1.55 - out.vx_mps**2 / (2 * 0.8) == pytest.approx(0.75)


def test_sideways_and_away_motion_is_untouched_and_frames_are_respected() -> None:
    sideways, cut = limit_closing_speed(Twist2D(0.0, 1.0, 0.0), Pose2D(0.0, 0.0, 0.0), [_person(0.8, 0.0)], CFG)
    assert not cut and sideways == Twist2D(0.0, 1.0, 0.0)
    away, cut = limit_closing_speed(Twist2D(-1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [_person(0.8, 0.0)], CFG)
    assert not cut and away == Twist2D(-1.0, 0.0, 0.0)
    # robot facing +y: base-frame forward is map +y, where the person is
    out, cut = limit_closing_speed(Twist2D(1.5, 0.0, 0.0), Pose2D(0.0, 0.0, math.pi / 2), [_person(0.0, 0.75)], CFG)
    assert cut and out.vx_mps == pytest.approx(0.0, abs=1e-12)


def test_a_walker_moving_away_leaves_room_and_seated_target_may_be_approached() -> None:
    walker = _person(1.0, 0.0, vx=1.2)
    out, _ = limit_closing_speed(Twist2D(1.5, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [walker], CFG)
    room = 1.0 - 0.75 + 1.2**2 / (2 * 1.5)
    assert out.vx_mps == pytest.approx(math.sqrt(2 * 0.8 * room))
    seated = _person(0.6, 0.0, track_id=7)
    out, cut = limit_closing_speed(Twist2D(0.3, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [seated], CFG, frozenset({7}))
    assert not cut
    blocked, cut = limit_closing_speed(Twist2D(0.3, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [seated], CFG)
    assert cut and blocked.vx_mps == pytest.approx(0.0, abs=1e-12)


def test_an_unseen_coasting_walker_gets_no_credit_for_moving_on() -> None:
    unseen = dataclasses.replace(_person(1.0, 0.0, vx=1.2), coasting=True)
    out, cut = limit_closing_speed(Twist2D(1.5, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [unseen], CFG)
    assert cut and out.vx_mps == pytest.approx(math.sqrt(2 * 0.8 * (1.0 - 0.75)))  # as if standing


def test_a_walker_turning_back_gets_no_credit_and_the_target_is_held_at_the_hold_distance() -> None:
    """A U-turn: the body faces sideways (yaw 60 deg) while the lagging velocity still points away."""
    straight = _person(1.1, 0.0, vx=1.2)
    turned = dataclasses.replace(straight, yaw_rad=math.radians(60.0))
    assert not turning(straight, CFG) and turning(turned, CFG)
    on, cut = limit_closing_speed(
        Twist2D(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [straight], CFG, hold_ids=frozenset({1})
    )
    assert not cut and on.vx_mps == 1.0  # walking on: room enough to keep up
    held, cut = limit_closing_speed(
        Twist2D(1.2, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [turned], CFG, hold_ids=frozenset({1})
    )
    # no credit for walking away, the 1.0 m hold distance, and the turn may bring them at the
    # robot at their whole speed while it brakes: stop 1.0 m short of where they could be
    assert cut and held.vx_mps == pytest.approx(math.sqrt(1.2**2 + 2 * 0.8 * (1.1 - 1.0)) - 1.2)


def test_a_person_walking_at_the_robot_leaves_it_less_speed_towards_them() -> None:
    """Braking from v, the robot closes v^2 / (2 a) + h v / a: the person's approach h counts too."""
    standing = _person(2.0, 0.0)
    coming = dataclasses.replace(_person(2.0, 0.0, vx=-1.0), yaw_rad=math.pi)  # straight at the robot, 1 m/s
    passing = dataclasses.replace(
        _person(2.0, 0.0, vy=1.0), yaw_rad=math.pi / 2
    )  # crossing: neither nearer nor farther
    limits = {}
    for name, person in (("standing", standing), ("coming", coming), ("passing", passing)):
        out, _ = limit_closing_speed(Twist2D(1.5, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0), [person], CFG)
        limits[name] = out.vx_mps
    room = 2.0 - CFG.min_separation_m
    assert limits["standing"] == pytest.approx(math.sqrt(2 * 0.8 * room))
    assert limits["passing"] == pytest.approx(limits["standing"])
    assert limits["coming"] == pytest.approx(math.sqrt(1.0 + 2 * 0.8 * room) - 1.0)
    assert limits["coming"] < 0.6 * limits["standing"]
    # the robot's stop plus their approach meanwhile ends d_min short of them
    v, a = limits["coming"], 0.8
    assert v**2 / (2 * a) + 1.0 * v / a == pytest.approx(room)


def test_turning_needs_a_walking_speed_and_finite_numbers() -> None:
    slow = dataclasses.replace(_person(1.0, 0.0, vx=0.2), yaw_rad=math.pi / 2)
    unknown = dataclasses.replace(_person(1.0, 0.0, vx=1.2), yaw_rad=math.nan)
    back = dataclasses.replace(_person(1.0, 0.0, vx=-1.2), yaw_rad=math.radians(175.0))  # facing where they go
    assert not turning(slow, CFG) and not turning(unknown, CFG) and not turning(back, CFG)


def test_invalid_config_rejected() -> None:
    with pytest.raises(ValueError, match="robot_brake_mps2"):
        SeparationConfig(robot_brake_mps2=0.0)
    with pytest.raises(ValueError, match="seated_release_speed_mps"):
        SeparationConfig(still_speed_mps=0.2, seated_release_speed_mps=0.1)


def test_a_seated_target_stays_seated_through_a_speed_blip_but_not_when_leaving() -> None:
    timer = SeatedTimer(CFG)
    dt = 0.025
    t = 0.0
    # sitting but still moving (lowering, shuffling): not yet seated
    for _ in range(40):
        t += dt
        assert not timer.update(t, 0.2, sitting=True)
    # still for still_time_s: seated
    states = []
    for _ in range(round(CFG.still_time_s / dt) + 2):
        t += dt
        states.append(timer.update(t, 0.05, sitting=True))
    assert not states[0] and states[-1]
    # a jitter of the tracked legs above still_speed but below the release speed: still seated
    t += dt
    assert timer.update(t, 0.25, sitting=True)
    t += dt
    assert timer.update(t, 0.05, sitting=True)
    # one fast update (a blip of the seated legs' track): still seated
    t += dt
    assert timer.update(t, CFG.seated_release_speed_mps, sitting=True)
    t += dt
    assert timer.update(t, 0.0, sitting=True)
    # stepping off (fast for seated_release_s), or the state leaving Sitting: no longer seated,
    # and the timer starts over
    fast = [timer.update(t + k * dt, CFG.seated_release_speed_mps, sitting=True) for k in range(1, 20)]
    assert fast[0] and not fast[-1]
    assert sum(fast) == round(CFG.seated_release_s / dt)  # seated until the speed lasted that long
    t += 20 * dt
    assert not timer.update(t, 0.0, sitting=True)
    for _ in range(round(CFG.still_time_s / dt) + 2):
        t += dt
        timer.update(t, 0.0, sitting=True)
    assert timer.update(t + dt, 0.0, sitting=True)
    assert not timer.update(t + 2 * dt, 0.0, sitting=False)
    assert not timer.update(t + 3 * dt, float("nan"), sitting=True)


def test_speed_towards_a_wall_point_allows_stopping_short_and_other_motion_is_untouched() -> None:
    # a robot at (1, 2) facing +y; a wall point 0.5 m ahead of it (map +y), 0.15 m of room
    pose = Pose2D(1.0, 2.0, math.pi / 2)
    wall = np.array([[1.0, 2.5], [3.0, 2.0]])  # the second point is 2 m to the robot's right, out of reach
    out, cut = limit_speed_to_points(Twist2D(1.0, 0.4, 0.2), pose, wall, 0.35, 1.6)
    assert cut
    assert out.vx_mps == pytest.approx(math.sqrt(2 * 1.6 * 0.15))  # forward (map +y), cut
    assert out.vy_mps == pytest.approx(0.4)  # leftwards (map -x): away from the far point, untouched
    assert out.wz_radps == 0.2
    same, cut = limit_speed_to_points(Twist2D(-1.0, 0.0, 0.0), pose, wall, 0.35, 1.6)
    assert not cut and same == Twist2D(-1.0, 0.0, 0.0)  # backing away
    # inside the minimum distance nothing towards the point is allowed; no points, no change
    stuck, cut = limit_speed_to_points(Twist2D(0.5, 0.0, 0.0), pose, np.array([[1.0, 2.3]]), 0.35, 1.6)
    assert cut and stuck.vx_mps == pytest.approx(0.0, abs=1e-12)
    assert limit_speed_to_points(Twist2D(0.5, 0.0, 0.0), pose, np.zeros((0, 2)), 0.35, 1.6) == (
        Twist2D(0.5, 0.0, 0.0),
        False,
    )


def test_a_torso_over_the_feet_holds_off_seated_until_it_is_over_the_seat() -> None:
    timer = SeatedTimer(CFG)
    dt, t = 0.025, 0.0
    steps = round(CFG.still_time_s / dt) + 4
    for _ in range(steps):  # still and recognised as sitting, but the torso is over the feet (standing)
        t += dt
        assert not timer.update(t, 0.0, sitting=True, torso_seated=False)
    t += dt
    assert timer.update(t, 0.0, sitting=True, torso_seated=True)  # the still time ran meanwhile: seated at once
    t += dt
    assert timer.update(t, 0.0, sitting=True, torso_seated=False)  # once seated, leaning forward changes nothing
    t += dt
    assert timer.update(t, 0.0, sitting=True, torso_seated=None)


def test_walking_away_needs_a_measured_velocity_away_from_the_robot() -> None:
    from attendant.safety.separation import walking_away

    robot = Pose2D(0.0, 0.0, 0.0)
    cfg = SeparationConfig()
    assert walking_away(robot, _person(1.0, 0.0, vx=0.5), cfg)
    assert not walking_away(robot, _person(1.0, 0.0, vx=-0.5), cfg)  # coming closer
    assert not walking_away(robot, _person(1.0, 0.0, vy=0.5), cfg)  # passing across
    coasting = Track(1, 0.0, "map", 1.0, 0.0, 0.5, 0.0, 0.0, np.eye(5), coasting=True)
    assert not walking_away(robot, coasting, cfg)  # a guess is no credit
    assert not walking_away(robot, _person(1.0, 0.0, vx=math.nan), cfg)
