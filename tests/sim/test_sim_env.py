"""The environment: interface, determinism, robot limits, collisions, odometry noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.sim import LaserConfig, OdometryNoiseConfig, RigConfig, ScannerConfig, SimConfig, SimEnv
from attendant.sim.config import RobotConfig
from attendant.sim.robot import RobotState, limit_twist, noisy_increments, step_robot, twist_increment
from attendant.types import HumanState, Pose2D, Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario


@pytest.fixture(scope="module")
def scenario2():
    return load_scenario(resolve_scenario("scenario2"))


def test_interface_scans_and_truth(scenario2):
    env = SimEnv(scenario2)
    assert env.dt_s == pytest.approx(0.025)
    obs = env.reset(0)
    assert [s.frame_id for s in obs.scans] == ["front_shin", "rear_shin", "front_waist", "rear_waist"]
    assert [s.height_m for s in obs.scans] == [0.30, 0.30, 0.95, 0.95]
    assert obs.scans[1].mount == Pose2D(-0.25, 0.0, math.pi)
    for s in obs.scans:
        assert s.num_beams == 1081 and s.angle_min_rad == pytest.approx(-math.radians(135))
        assert s.angle_increment_rad == pytest.approx(math.radians(0.25))
        # the rear scanners are 0.10 m from the west wall: beams back and sideways read below range_min
        assert s.valid_mask().mean() > (0.95 if s.frame_id.startswith("front") else 0.8)
    obs, truth = env.step(Twist2D())
    assert obs.stamp_s == truth.stamp_s == pytest.approx(0.025)
    assert truth.target.person_id == "target" and truth.target.is_target
    assert {p.person_id for p in truth.people} == {"target", "bystander"}
    assert truth.person("bystander").state is HumanState.STANDING
    assert truth.target.legs_xy_m.shape == (2, 2)


def test_scan_matches_the_wall_within_resolution_and_noise(scenario2):
    env = SimEnv(scenario2)
    obs = env.reset(1)
    robot = scenario2.robot_start  # (1.0, 2.0) facing +x; the rear scanner looks at the west wall
    rear = obs.scans[1]
    west_wall_x = 0.65  # inner face of the wall cells 0.50-0.65 m
    expected = (robot.x_m - 0.25) - west_wall_x
    centre_beam = rear.ranges_m[540]
    if np.isfinite(centre_beam):
        assert abs(centre_beam - expected) < scenario2.grid.resolution_m + 4 * 0.01
    # every front-waist beam that sees the east wall: 15.35 m face
    front = obs.scans[2]
    a = front.angles_rad()[500:580]
    r = front.ranges_m[500:580]
    x_hit = robot.x_m + 0.25 + r * np.cos(a)
    ok = np.isfinite(r)
    assert ok.sum() > 70
    # beams aimed down the corridor end at the east wall or the bin (x 13.0-13.4 m) or people
    assert np.all(x_hit[ok] <= 15.35 + 0.05)


def test_same_seed_same_bytes_different_seed_differs(scenario2):
    def run(seed: int) -> bytes:
        env = SimEnv(scenario2)
        obs = env.reset(seed)
        chunks = [b"".join(s.ranges_m.tobytes() for s in obs.scans)]
        for k in range(40):
            obs, truth = env.step(Twist2D(0.5, 0.1 * math.sin(k), 0.2))
            chunks.append(b"".join(s.ranges_m.tobytes() for s in obs.scans))
            chunks.append(np.array([obs.odometry.pose.x_m, obs.odometry.pose.y_m, obs.odometry.pose.yaw_rad]).tobytes())
            chunks.append(np.array([truth.robot.x_m, truth.robot.y_m]).tobytes())
            for p in truth.people:
                chunks.append(p.legs_xy_m.tobytes() + np.array([p.pose.x_m, p.pose.y_m, p.pose.yaw_rad]).tobytes())
        return b"".join(chunks)

    a, b = run(7), run(7)
    assert a == b
    assert run(8) != a


def test_acceleration_and_speed_limits():
    cfg = RobotConfig()
    dt = 0.025
    state = RobotState(Pose2D(0.0, 0.0, 0.0), Twist2D())
    prev = state.twist
    for _ in range(200):
        state = step_robot(state, Twist2D(5.0, 5.0, 9.0), cfg, dt)
        t = state.twist
        assert math.hypot(t.vx_mps - prev.vx_mps, t.vy_mps - prev.vy_mps) <= cfg.max_accel_mps2 * dt + 1e-12
        assert abs(t.wz_radps - prev.wz_radps) <= cfg.max_yaw_accel_radps2 * dt + 1e-12
        assert math.hypot(t.vx_mps, t.vy_mps) <= cfg.max_speed_mps + 1e-12
        assert abs(t.wz_radps) <= cfg.max_yaw_rate_radps + 1e-12
        prev = t
    assert math.hypot(prev.vx_mps, prev.vy_mps) == pytest.approx(cfg.max_speed_mps)
    assert limit_twist(prev, Twist2D(math.nan, 0.0, math.inf), cfg, dt).vx_mps < prev.vx_mps  # NaN = stop


def test_braking_is_bounded_by_the_deceleration_limit():
    cfg = RobotConfig(max_speed_mps=1.5, max_accel_mps2=1.0, max_decel_mps2=2.0)
    dt = 0.025
    moving = Twist2D(1.2, 0.0, 0.0)
    stopped = limit_twist(moving, Twist2D(), cfg, dt)
    assert stopped.vx_mps == pytest.approx(1.2 - 2.0 * dt) and stopped.vy_mps == 0.0
    faster = limit_twist(moving, Twist2D(1.5, 0.0, 0.0), cfg, dt)
    assert faster.vx_mps == pytest.approx(1.2 + 1.0 * dt)
    # turning: the sideways part of the change is an acceleration, the slowing part braking
    turned = limit_twist(moving, Twist2D(0.0, 1.2, 0.0), cfg, dt)
    assert turned.vx_mps == pytest.approx(1.2 - 2.0 * dt) and turned.vy_mps == pytest.approx(1.0 * dt)
    # from rest everything is acceleration
    assert limit_twist(Twist2D(), Twist2D(-1.0, 0.0, 0.0), cfg, dt).vx_mps == pytest.approx(-1.0 * dt)


def test_twist_increment_is_exact_on_an_arc():
    inc = twist_increment(Twist2D(1.0, 0.0, 1.0), math.pi)  # half a circle of radius 1
    assert inc.x_m == pytest.approx(0.0, abs=1e-12) and inc.y_m == pytest.approx(2.0)
    assert abs(inc.yaw_rad) == pytest.approx(math.pi)


def test_robot_stops_at_walls_and_reports_the_collision(scenario2):
    env = SimEnv(scenario2)
    env.reset(0)
    hits = 0
    for _ in range(200):  # drive south into the wall at y = 0.65 m
        _, truth = env.step(Twist2D(0.0, -1.0, 0.0))
        hits += truth.robot_collision
        assert truth.clearance_map_m >= -1e-9
    assert hits > 0
    assert truth.robot.y_m - 0.3 >= 0.65 - 1e-9
    assert truth.robot.y_m - 0.3 < 0.65 + 0.05


def test_odometry_noise_statistics():
    cfg = OdometryNoiseConfig(
        translation_noise_m2_per_m=0.02**2, rotation_noise_rad2_per_m=0.01**2, scale_bias_sigma=0.0
    )
    rng = np.random.default_rng(3)
    trials, steps = 2000, 100
    inc = np.tile([0.02, 0.0, 0.0], (trials * steps, 1))  # 2 m straight in 100 steps
    noisy = noisy_increments(inc, np.zeros(3), cfg, rng.standard_normal((trials * steps, 3))).reshape(trials, steps, 3)
    dx = noisy[:, :, 0].sum(axis=1) - 2.0
    dyaw = noisy[:, :, 2].sum(axis=1)
    assert np.var(dx) == pytest.approx(0.02**2 * 2.0, rel=0.1)
    assert np.var(dyaw) == pytest.approx(0.01**2 * 2.0, rel=0.1)
    assert abs(dx.mean()) < 4 * math.sqrt(0.02**2 * 2.0 / trials)
    # the scale bias makes the error grow in proportion to distance
    biased = noisy_increments(
        inc[:steps], np.array([0.05, 0.0, 0.0]), OdometryNoiseConfig(0, 0, 0, 0), np.zeros((steps, 3))
    )
    assert biased[:, 0].sum() == pytest.approx(2.0 * 1.05)


def test_perfect_odometry_equals_the_true_motion(scenario2):
    cfg = SimConfig(odometry=OdometryNoiseConfig(0.0, 0.0, 0.0, 0.0))
    env = SimEnv(scenario2, cfg)
    env.reset(0)
    for k in range(80):
        obs, truth = env.step(Twist2D(0.6, 0.2, 0.5 * math.cos(k / 10)))
    rel = scenario2.robot_start.inverse().compose(truth.robot)
    assert obs.odometry.pose.x_m == pytest.approx(rel.x_m, abs=1e-9)
    assert obs.odometry.pose.y_m == pytest.approx(rel.y_m, abs=1e-9)
    assert obs.odometry.pose.yaw_rad == pytest.approx(rel.yaw_rad, abs=1e-9)


def test_custom_rig_and_config_validation(scenario2):
    rig = RigConfig(
        (ScannerConfig("only", Pose2D(0.2, 0.0, 0.0), 0.3, LaserConfig(num_beams=361, dropout_probability=0.0)),)
    )
    obs = SimEnv(scenario2, SimConfig(rig=rig)).reset(0)
    assert len(obs.scans) == 1 and obs.scans[0].num_beams == 361
    with pytest.raises(ValueError, match="unique"):
        RigConfig((rig.scanners[0], rig.scanners[0]))
    with pytest.raises(ValueError, match="dropout"):
        LaserConfig(dropout_probability=1.5)
    with pytest.raises(ValueError, match="max_speed"):
        RobotConfig(max_speed_mps=-1.0)


def test_touching_a_person_is_reported_and_clearance_is_exact(scenario2):
    import dataclasses

    sc = dataclasses.replace(scenario2, robot_start=Pose2D(6.9, 3.55, 0.0))  # the bystander stands at (8.0, 3.55)
    env = SimEnv(sc, SimConfig(odometry=OdometryNoiseConfig(0.0, 0.0, 0.0, 0.0)))
    env.reset(0)
    model = env._models[1]
    half_depth = model.params.torso_half_depth_m
    seen_contact = False
    for _ in range(120):
        _, truth = env.step(Twist2D(0.4, 0.0, 0.0))
        by = truth.person("bystander")
        gap = by.pose.x_m - truth.robot.x_m
        legs = np.min(np.hypot(*(by.legs_xy_m - [truth.robot.x_m, truth.robot.y_m]).T) - model.params.leg_radius_m)
        expected = min(gap - half_depth, legs) - 0.3  # the torso's back faces the robot along x
        if gap > half_depth:
            assert truth.clearance_people_m == pytest.approx(expected, abs=2e-3)
        if truth.clearance_people_m < 0:
            seen_contact = True
            assert truth.robot_collision
    assert seen_contact
    assert truth.robot.x_m > 8.0 - 0.3  # people do not stop the robot
