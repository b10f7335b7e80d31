"""The closed loop on the simulator: it follows, it stops when it must, it never raises."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from attendant.experiments.trial import run_trial, sim_config_for
from attendant.recognition import load_default_model
from attendant.sim.env import SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
from attendant.types import LockState, Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario


def _setup(name: str, adaptive: bool = False, seed: int = 3):  # type: ignore[no-untyped-def]
    scenario = load_scenario(resolve_scenario(name))
    cfg = AttendantConfig(adaptive=adaptive)
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(seed)
    hcrf = load_default_model() if adaptive else None
    att = build_attendant(scenario.grid, scenario.seats, cfg, scenario.robot_start, seed=seed, hcrf=hcrf)
    return scenario, env, obs, att


def test_robot_locks_on_and_follows_the_walking_target() -> None:
    _, env, obs, att = _setup("scenario1")
    distances = []
    for _ in range(int(7.0 / env.dt_s)):
        report = att.cycle(obs.scans, obs.odometry, obs.stamp_s)
        obs, truth = env.step(report.cmd)
        assert not truth.robot_collision
        distances.append(truth.robot.distance_to(truth.target.pose))
    assert report.lock is LockState.LOCKED
    assert truth.robot.x_m > 3.0  # it moved along the corridor behind the target
    # 1.0 m behind (the paper's distance): the pursuit of the moving follow goal keeps pace
    assert 0.85 < float(np.median(distances[-80:])) < 1.25


def test_stale_or_corrupt_scans_stop_the_robot_without_raising() -> None:
    _, env, obs, att = _setup("scenario1")
    for _ in range(int(3.0 / env.dt_s)):
        report = att.cycle(obs.scans, obs.odometry, obs.stamp_s)
        obs, _ = env.step(report.cmd)
    stale = att.cycle(obs.scans, obs.odometry, obs.stamp_s + 0.5)
    assert stale.cmd == Twist2D(0.0, 0.0, 0.0)
    assert "old" in stale.stopped_by
    broken = tuple(dataclasses.replace(s, ranges_m=np.full(s.num_beams, np.nan)) for s in obs.scans)
    odom = dataclasses.replace(obs.odometry, stamp_s=obs.stamp_s + 0.55)
    report = att.cycle(broken, odom, obs.stamp_s + 0.55)
    assert report.cmd == Twist2D() and "blind: 0% valid beams" in report.stopped_by
    short = tuple(dataclasses.replace(s, ranges_m=s.ranges_m[:10]) for s in obs.scans)
    odom = dataclasses.replace(obs.odometry, stamp_s=obs.stamp_s + 0.575)
    report = att.cycle(short, odom, obs.stamp_s + 0.575)
    assert report.cmd == Twist2D() and "has 10 beams" in report.stopped_by
    assert att.cycle((), obs.odometry, obs.stamp_s + 0.6).stopped_by == "no scan"


@pytest.mark.slow
def test_adaptive_trial_goes_to_the_waiting_position_and_follow_only_does_not() -> None:
    scenario = load_scenario(resolve_scenario("scenario1"))
    hcrf = load_default_model()
    with_ = run_trial(scenario, 5, True, hcrf)
    without = run_trial(scenario, 5, False)
    assert with_.measures["collisions"] == 0 and without.measures["collisions"] == 0
    assert with_.recognised_at_s is not None and with_.sat_at_s is not None
    assert with_.measures["final_distance_error_m"] < 0.25
    assert with_.measures["final_distance_error_m"] < without.measures["final_distance_error_m"]
    assert with_.measures["screen_in_reach"] == 1.0
    assert with_.measures["final_bearing_error_deg"] < 20.0  # front-left or front-right
    assert with_.measures["face_time_s"] < 1.0  # it passes the face, it does not stand there
    assert with_.outcome == "settled"  # and stands still there, not hunting round the goal


def _fast_walker_gap(filter_s: float) -> tuple[float, float]:
    """Mean robot speed over 2-5 s (m/s) and the distance at 5 s (m) behind a 1.3 m/s walker."""
    scenario = load_scenario(resolve_scenario("scenario1"))
    scenario = dataclasses.replace(scenario, target=dataclasses.replace(scenario.target, speed_mps=1.3))
    cfg = AttendantConfig(velocity_filter_s=filter_s)
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(0)
    att = build_attendant(scenario.grid, scenario.seats, cfg, scenario.robot_start, seed=0)
    speeds, distances = [], []
    for _ in range(int(5.0 / env.dt_s)):
        report = att.cycle(obs.scans, obs.odometry, obs.stamp_s)
        obs, truth = env.step(report.cmd)
        speeds.append(math.hypot(truth.robot_twist.vx_mps, truth.robot_twist.vy_mps))
        distances.append(truth.robot.distance_to(truth.target.pose))
    return float(np.mean(speeds[80:])), distances[-1]


def test_a_fast_walker_is_caught_up_with_despite_noisy_odometry() -> None:
    # odometry's velocity is a 25 ms pose difference (about 0.2 m/s of noise here); commands
    # that start from it follow the noise and the robot never holds the speed it needs
    speed, gap = _fast_walker_gap(0.1)
    raw_speed, raw_gap = _fast_walker_gap(0.0)
    assert speed > 1.3  # at least the walker's own 1.3 m/s: it keeps up (the mean starts 2 s in)
    assert gap < 1.25
    assert raw_gap > gap + 0.1 and raw_speed < speed


def test_the_adaptive_attendant_follows_a_walker_on_a_map_without_seats() -> None:
    from attendant.types import HumanState
    from attendant.world.scenario import Walk

    scenario = load_scenario(resolve_scenario("scenario1"))
    walk = next(a for a in scenario.target.script if isinstance(a, Walk))
    target = dataclasses.replace(scenario.target, script=(walk,))
    scenario = dataclasses.replace(scenario, seats=(), target=target, others=())
    cfg = AttendantConfig(adaptive=True)
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(3)
    att = build_attendant(scenario.grid, (), cfg, scenario.robot_start, seed=3, hcrf=load_default_model())
    start = scenario.robot_start
    states = set()
    for _ in range(int(6.0 / env.dt_s)):
        report = att.cycle(obs.scans, obs.odometry, obs.stamp_s)
        obs, truth = env.step(report.cmd)
        assert not truth.robot_collision
        states.add(report.state)
    assert HumanState.WALKING in states and HumanState.SITTING not in states
    assert truth.robot.distance_to(start) > 2.0  # it followed (it stood in INITIAL before)
