"""What the safety layer and the loop do with impossible input: they stop or stay stopped, say why, never raise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from attendant.experiments.trial import sim_config_for
from attendant.safety.layer import SafetyLayer, SafetyScene
from attendant.safety.scan_points import ScanPoints
from attendant.safety.separation import SeparationConfig
from attendant.safety.yielding import YieldConfig
from attendant.sim.env import SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
from attendant.types import HumanState, Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import load_scenario, resolve_scenario


def _track(track_id: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0, yaw: float = 0.0) -> Track:
    return Track(track_id, 0.0, "map", x, y, vx, vy, yaw, np.eye(5) * 0.01)


def _layer(grid: OccupancyGrid) -> SafetyLayer:
    return SafetyLayer(grid, [], SeparationConfig(), YieldConfig(), 0.3, 3.0)


def _scene(robot: Pose2D, target: Track, others: tuple[Track, ...] = ()) -> SafetyScene:
    points = ScanPoints(np.zeros((0, 2)), 0.6)
    return SafetyScene(1.0, robot, target, (target, *others), target.track_id, HumanState.WALKING, -math.inf, points)


def _open() -> OccupancyGrid:
    return OccupancyGrid(np.zeros((100, 100), dtype=np.int8), 0.05)


def _finite(cmd: Twist2D) -> bool:
    return all(math.isfinite(v) for v in (cmd.vx_mps, cmd.vy_mps, cmd.wz_radps))


def test_a_track_with_nan_velocity_gives_a_finite_command_that_does_not_close_in() -> None:
    robot = Pose2D(1.0, 2.5, 0.0)
    target = _track(1, 2.0, 2.5, vx=math.nan, vy=math.nan, yaw=math.nan)
    out = _layer(_open()).filter(Twist2D(1.0, 0.0, 0.0), "following", _scene(robot, target))
    assert _finite(out.cmd)
    assert out.cmd.vx_mps <= 1e-9  # 1.0 m away, the hold distance: no closer, whatever its velocity


def test_a_person_on_the_robots_own_centre_gets_no_motion_towards_them_and_no_exception() -> None:
    robot = Pose2D(2.5, 2.5, 0.0)
    target = _track(1, 2.5, 2.5)  # inside the footprint: no direction to them at all
    other = _track(2, 2.9, 2.5)  # and one 0.4 m ahead
    out = _layer(_open()).filter(Twist2D(0.8, 0.0, 0.0), "following", _scene(robot, target, (other,)))
    assert _finite(out.cmd)
    assert out.cmd.vx_mps <= 0.0  # never towards the one ahead
    assert out.reason != ""


def test_with_no_free_side_and_a_person_coming_the_robot_stops_and_says_so() -> None:
    data = np.full((40, 200), 100, dtype=np.int8)  # a dead-end slot just wider than the robot
    data[17:23, 0:120] = 0
    grid = OccupancyGrid(data, 0.05)
    robot = Pose2D(5.5, 1.0, 0.0)  # near the dead end at x = 6
    walker = _track(1, 3.5, 1.0, vx=1.2, yaw=0.0)  # coming along the slot
    out = _layer(grid).filter(Twist2D(0.0, 0.0, 0.0), "holding", _scene(robot, walker))
    assert (out.cmd.vx_mps, out.cmd.vy_mps) == (0.0, 0.0)
    assert "no way out" in out.reason


def test_a_target_spawned_inside_the_robot_never_makes_the_loop_raise_or_drive_into_them() -> None:
    base = load_scenario(resolve_scenario("scenario1"))
    robot = base.robot_start
    scenario = dataclasses.replace(base, target=dataclasses.replace(base.target, start=robot), duration_s=3.0)
    cfg = AttendantConfig()
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(0)
    attendant = build_attendant(scenario.grid, scenario.seats, cfg, initial_pose=robot, seed=0)
    towards = []
    for _ in range(round(scenario.duration_s / env.dt_s)):
        report = attendant.cycle(obs.scans, obs.odometry, obs.stamp_s)
        assert _finite(report.cmd)
        obs, truth = env.step(report.cmd)
        dx, dy = truth.target.pose.x_m - truth.robot.x_m, truth.target.pose.y_m - truth.robot.y_m
        d = math.hypot(dx, dy)
        c, s = math.cos(truth.robot.yaw_rad), math.sin(truth.robot.yaw_rad)
        vx = c * truth.robot_twist.vx_mps - s * truth.robot_twist.vy_mps
        vy = s * truth.robot_twist.vx_mps + c * truth.robot_twist.vy_mps
        if d > 1e-6 and d < 0.8:
            towards.append((vx * dx + vy * dy) / d)
    assert towards, "the target never was within 0.8 m: the case was not tried"
    assert max(towards) <= 0.05  # never towards them while they are that close


def test_a_target_not_seated_is_backed_off_to_the_hold_distance_and_a_seated_one_is_not() -> None:
    robot = Pose2D(2.0, 2.5, 0.0)
    near = _track(1, 2.85, 2.5, yaw=math.pi)  # 0.85 m ahead, standing: inside the 1.0 m hold distance
    out = _layer(_open()).filter(Twist2D(0.0, 0.0, 0.0), "", _scene(robot, near))
    assert out.cmd.vx_mps < -0.1 and out.reason == "backing off from a person"
    # walking away from the robot: no back-off (the robot is catching up, not in their way)
    leaving = _track(1, 2.85, 2.5, vx=0.8)
    assert _layer(_open()).filter(Twist2D(0.0, 0.0, 0.0), "", _scene(robot, leaving)).cmd.vx_mps >= 0.0
    # recognised as sitting but not (or no longer, after a blip of the legs' track) counted as
    # seated: no back-off either (the robot would leave its waiting position at every blip)
    sitting = dataclasses.replace(_scene(robot, near), state=HumanState.SITTING)
    assert _layer(_open()).filter(Twist2D(0.0, 0.0, 0.0), "", sitting).cmd.vx_mps == 0.0
    # seated (recognised sitting, still for the still time): the robot may wait nearer
    layer = _layer(_open())
    seated = dataclasses.replace(_scene(robot, near), state=HumanState.SITTING)
    for k in range(80):
        out = layer.filter(Twist2D(0.0, 0.0, 0.0), "", dataclasses.replace(seated, stamp_s=1.0 + 0.025 * k))
    assert out.seated and out.cmd.vx_mps == 0.0
