"""Making room for a target who rises from a seat: step along the seat's row, not into the walkway.

A person standing up from a seat brings the torso forward and steps out in front of the seat,
then turns along the corridor or the room. A robot waiting beside them (the paper's 0.5 m
front-left or front-right) that backs straight away from their legs moves diagonally out
into the walkway, which is where they walk next: people who do not watch for the robot then
walk into it. So while the target rises, the robot moves across the seat's facing
direction ``f`` (along the row of seats, on the side of the person it already is), until
its offset across ``f`` from the person, ``|lateral|``, is ``lateral_m``; it stays close to
the wall or the row the seat stands in, out of the person's way in every direction they may
set off in, and the yielding rule (:mod:`attendant.safety.yielding`) steps it closer still
to the wall if they then walk at it.

With the robot's offset ``rel`` from the person, ``lateral = rel . n`` (``n`` the seat's
left, ``f`` rotated by +90 deg) and ``needed = lateral_m - |lateral|``, the velocity (map
frame) is ``sign(lateral) n min(max_speed_mps, gain_per_s needed + base_speed_mps)``.
The step is taken only when the straight move by ``needed`` keeps ``min_clearance_m`` from
the map's obstacles (else as much of it as is free, down to a quarter); with no free room on
its own side the robot stays where it is if it is already ``min_lateral_m`` across, and
otherwise the caller backs straight away instead (crossing in front of the rising person
to the other side is worse).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.safety.yielding import ClearanceFn, move_clear
from attendant.types import FloatArray
from attendant.validation import require_positive
from attendant.world.furniture import Seat


@dataclass(frozen=True)
class MakeRoomConfig:
    """How the robot makes room for a rising target.

    Attributes:
        lateral_m: the offset across the seat's facing, from the person's legs, the robot
            moves out to (m): the robot's radius 0.3 m, a walker's half-width with swinging
            arms 0.35 m, and the sideways sway of a first step 0.35 m.
        gain_per_s: speed per metre still missing (1/s).
        base_speed_mps: speed added to that while any is missing (m/s), so that the last
            centimetres do not take long.
        max_speed_mps: the fastest it moves (m/s).
        min_clearance_m: the move keeps this far from the map's obstacles (m): the robot's
            radius 0.3 m and 0.05 m.
        min_lateral_m: with no room to move on, an offset of at least this much is kept as it
            is (m): the robot's radius 0.3 m and a rising person's half-width 0.3 m.
        front_m: a person counts as at a seat when their legs are at most this far in front
            of its front edge (m) ...
        beside_m: ... and at most this far past its ends (m).
    """

    lateral_m: float = 1.0
    gain_per_s: float = 2.0
    base_speed_mps: float = 0.2
    max_speed_mps: float = 0.8
    min_clearance_m: float = 0.35
    min_lateral_m: float = 0.6
    front_m: float = 0.8
    beside_m: float = 0.3

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))


def seat_at(x_m: float, y_m: float, seats: Sequence[Seat], cfg: MakeRoomConfig) -> Seat | None:
    """The seat a person whose legs are at ``(x_m, y_m)`` (map frame, m) sits on or stands at, if any.

    A person is at a seat when their legs lie over it or at most ``front_m`` in front of its
    front edge, and at most ``beside_m`` past its ends; of several, the nearest front-centre.
    """
    found: list[tuple[float, Seat]] = []
    if not (math.isfinite(x_m) and math.isfinite(y_m)):
        return None
    for seat in seats:
        local = seat.pose.inverse().transform_points(np.array([[x_m, y_m]]))[0]
        front = float(local[0]) - seat.depth_m / 2.0
        if -seat.depth_m <= front <= cfg.front_m and abs(float(local[1])) <= seat.width_m / 2.0 + cfg.beside_m:
            found.append((seat.distance_to(x_m, y_m), seat))
    return min(found, key=lambda item: item[0])[1] if found else None


def make_room_velocity(
    robot_xy_m: FloatArray, person_xy_m: FloatArray, facing_rad: float, clearance: ClearanceFn, cfg: MakeRoomConfig
) -> tuple[float, float] | None:
    """The velocity (map frame, m/s) that makes room across the seat's facing (see the module docstring).

    Args:
        robot_xy_m: the robot's position ``(2,)`` (map frame, m).
        person_xy_m: the rising person's legs ``(2,)`` (m).
        facing_rad: the facing of the seat they rise from (rad, map frame).
        clearance: distance to the map's obstacles for points ``(K, 2)``.
        cfg: the parameters.

    Returns:
        ``(0, 0)`` when the robot is already ``lateral_m`` across, or ``min_lateral_m`` across
        with no room to go on; None when it is nearer and its own side has no room (or an
        input is not finite): the caller backs straight away instead.
    """
    r = np.asarray(robot_xy_m, dtype=np.float64).reshape(2)
    p = np.asarray(person_xy_m, dtype=np.float64).reshape(2)
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(p)) and math.isfinite(facing_rad)):
        return None
    normal = np.array([-math.sin(facing_rad), math.cos(facing_rad)])
    lateral = float((r - p) @ normal)
    needed = cfg.lateral_m - abs(lateral)
    if needed <= 0.0:
        return 0.0, 0.0
    side = normal if lateral >= 0.0 else -normal
    for fraction in (1.0, 0.75, 0.5, 0.25):
        if move_clear(r, r + side * needed * fraction, clearance, cfg.min_clearance_m):
            speed = min(cfg.max_speed_mps, cfg.gain_per_s * needed * fraction + cfg.base_speed_mps)
            return float(side[0] * speed), float(side[1] * speed)
    return (0.0, 0.0) if abs(lateral) >= cfg.min_lateral_m else None
