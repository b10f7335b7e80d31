"""Making room for a rising target along the seat's row, and yielding to a walker whose torso reads backwards."""

from __future__ import annotations

import math

import numpy as np

from attendant.safety.layer import SafetyLayer, SafetyScene
from attendant.safety.making_room import MakeRoomConfig, make_room_velocity, seat_at
from attendant.safety.scan_points import ScanPoints
from attendant.safety.separation import SeparationConfig
from attendant.safety.yielding import YieldConfig
from attendant.types import FloatArray, HumanState, Pose2D, Track, Twist2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OccupancyGrid

CFG = MakeRoomConfig()
FACING_DOWN = -math.pi / 2.0  # a seat against the top wall of a corridor, facing into it (-y)


def _open(points: FloatArray) -> FloatArray:
    return np.full(len(points), 10.0)


def _wall_right_of(x_m: float):  # type: ignore[no-untyped-def]
    return lambda pts: x_m - np.asarray(pts)[:, 0]


def test_the_robot_moves_along_the_row_on_its_own_side_not_into_the_walkway() -> None:
    # the person's legs at (0, 0), facing -y; the robot front-left of them (their left is +x)
    v = make_room_velocity(np.array([0.35, -0.35]), np.zeros(2), FACING_DOWN, _open, CFG)
    assert v is not None
    assert v[0] > 0.3 and abs(v[1]) < 1e-9  # across the facing, away from them; no step into the corridor
    w = make_room_velocity(np.array([-0.35, -0.35]), np.zeros(2), FACING_DOWN, _open, CFG)
    assert w is not None and w[0] < -0.3 and abs(w[1]) < 1e-9  # front-right: the other way


def test_far_enough_across_it_stays_and_speed_shrinks_with_what_is_missing() -> None:
    assert make_room_velocity(np.array([1.05, -0.4]), np.zeros(2), FACING_DOWN, _open, CFG) == (0.0, 0.0)
    near = make_room_velocity(np.array([0.9, -0.4]), np.zeros(2), FACING_DOWN, _open, CFG)
    far = make_room_velocity(np.array([0.3, -0.4]), np.zeros(2), FACING_DOWN, _open, CFG)
    assert near is not None and far is not None
    assert 0.0 < near[0] < far[0] <= CFG.max_speed_mps + 1e-9


def test_a_wall_on_its_own_side_keeps_it_where_it_is_or_hands_back_to_the_caller() -> None:
    # a wall 0.1 m right of the robot: no room to go on
    assert make_room_velocity(np.array([0.65, -0.4]), np.zeros(2), FACING_DOWN, _wall_right_of(0.7), CFG) == (
        0.0,
        0.0,
    )  # 0.65 m across already: stays
    assert make_room_velocity(np.array([0.3, -0.4]), np.zeros(2), FACING_DOWN, _wall_right_of(0.35), CFG) is None
    # some room: as far as is free, not nothing
    partial = make_room_velocity(np.array([0.3, -0.4]), np.zeros(2), FACING_DOWN, _wall_right_of(1.1), CFG)
    assert partial is not None and partial[0] > 0.0


def test_non_finite_input_is_handed_back() -> None:
    assert make_room_velocity(np.array([math.nan, 0.0]), np.zeros(2), FACING_DOWN, _open, CFG) is None
    assert make_room_velocity(np.array([0.3, -0.3]), np.zeros(2), math.inf, _open, CFG) is None


def test_the_seat_a_person_stands_at_is_found_and_only_that() -> None:
    chair = Seat("c", SeatKind.CHAIR, Pose2D(0.0, 0.25, FACING_DOWN))
    bench = Seat("b", SeatKind.BENCH, Pose2D(3.0, 0.25, FACING_DOWN), width_m=1.6)
    seats = [chair, bench]
    assert seat_at(0.0, -0.3, seats, CFG) is chair  # legs in front of the chair
    assert seat_at(3.7, -0.3, seats, CFG) is bench  # at the bench's end
    assert seat_at(1.5, -0.3, seats, CFG) is None  # between them
    assert seat_at(0.0, -1.5, seats, CFG) is None  # out in the corridor
    assert seat_at(math.nan, 0.0, seats, CFG) is None


def _corridor() -> OccupancyGrid:
    data = np.zeros((60, 120), dtype=np.int8)  # 6 m x 3 m at 0.05 m, walls along the top and the bottom
    data[:2, :] = 100
    data[-2:, :] = 100
    return OccupancyGrid(data, 0.05)


def _track(track_id: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0, yaw: float = 0.0) -> Track:
    return Track(track_id, 0.0, "map", x, y, vx, vy, yaw, np.eye(5) * 0.01)


def _layer(seats: list[Seat]) -> SafetyLayer:
    return SafetyLayer(_corridor(), seats, SeparationConfig(), YieldConfig(), 0.3, 3.0)


def _scene(robot: Pose2D, target: Track, state: HumanState, rose_at_s: float) -> SafetyScene:
    return SafetyScene(
        1.0, robot, target, (target,), target.track_id, state, rose_at_s, ScanPoints(np.zeros((0, 2)), 0.6)
    )


def _map_velocity(cmd: Twist2D, yaw: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    return c * cmd.vx_mps - s * cmd.vy_mps, s * cmd.vx_mps + c * cmd.vy_mps


def test_a_rising_target_makes_the_robot_move_along_the_row_not_diagonally_into_the_corridor() -> None:
    seat = Seat("s", SeatKind.CHAIR, Pose2D(2.0, 2.65, FACING_DOWN))  # against the top wall (y 2.9)
    target = _track(1, 2.0, 2.2, yaw=FACING_DOWN)  # legs in front of the seat
    robot = Pose2D(2.4, 1.85, math.pi)  # the waiting position front-left, facing the other way
    guarded = _layer([seat]).filter(Twist2D(0.0, 0.0, 0.0), "", _scene(robot, target, HumanState.STANDING, 1.0))
    vx, vy = _map_velocity(guarded.cmd, robot.yaw_rad)
    assert vx > 0.3  # along the row, away from the person
    assert abs(vy) < 0.05 * abs(vx)  # not out into the corridor, where they walk next
    assert guarded.reason == "backing off from a person"
    # without a seat the old rule holds: straight away from the legs, to the hold distance
    guarded = _layer([]).filter(Twist2D(0.0, 0.0, 0.0), "", _scene(robot, target, HumanState.STANDING, 1.0))
    vx, vy = _map_velocity(guarded.cmd, robot.yaw_rad)
    assert vx > 0.0 and vy < -0.3


def test_a_walker_tracked_facing_backwards_is_still_yielded_to() -> None:
    # a person who just stood up walks at the robot (-y) while their torso's outline reads them
    # facing the seat (+y): the body-yaw hypothesis says they walk away, the velocity that they come
    target = _track(1, 2.0, 2.2, vx=0.0, vy=-0.6, yaw=math.pi / 2.0)
    robot = Pose2D(2.2, 1.3, 0.0)
    guarded = _layer([]).filter(Twist2D(0.0, 0.0, 0.0), "", _scene(robot, target, HumanState.WALKING, -math.inf))
    assert guarded.reason == "stepping aside for a person"
    vx, _ = _map_velocity(guarded.cmd, robot.yaw_rad)
    assert vx > 0.5  # to its own side of their path (+x), at once
