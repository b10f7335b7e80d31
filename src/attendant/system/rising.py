"""Seeing a seated person rise, from the torso at waist height, before their legs move.

A person standing up from a seat keeps their feet planted and brings the torso forward over
them (about 0.45 m in 1.6 s in the simulator, much as people do): at shin height nothing
moves until the first step, by which time a robot waiting 0.5 m away is in the way. At waist
height the torso moves from the first moment. While the target counts as seated, the monitor
keeps the centroid of the waist-height scan points around the seated torso (within
``radius_m`` of the point ``torso_behind_m`` behind the tracked legs, against the seat's
facing); its mean over the first ``baseline_s`` in which it stays within ``shift_m / 2`` of
that mean (a person still lowering onto the seat starts it again) is the baseline, and a centroid
``shift_m`` or more forward of it (along the seat's facing) means the person is rising. The scanners see the side of the torso
that faces them, so the centroid of what they see moves when the robot does: the baseline is
formed anew whenever the robot has moved more than ``robot_still_m`` from where it stood when
the baseline began. :class:`RiseWatch` runs the monitor every frame while the target
counts as seated on a registered seat and moves the state machine to STANDING on a rise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.recognition.state_machine import StateMachine
from attendant.types import FloatArray, HumanState, LaserScan, Pose2D, Track
from attendant.validation import require_positive
from attendant.world.furniture import Seat


@dataclass(frozen=True)
class RiseConfig:
    """Where the torso is looked for and how far it must move.

    Attributes:
        waist_min_height_m: scans mounted at least this high see the torso (m).
        torso_behind_m: the seated torso's centre lies this far behind the tracked legs (m).
        radius_m: waist points this close to it are the torso (m).
        min_points: fewer torso points than this say nothing (the torso is not seen).
        baseline_s: the centroid's mean over this long after the person counts as seated is
            the baseline (s).
        shift_m: a centroid this far forward of the baseline (along the seat's facing) means
            rising (m).
        count_change: a frame whose number of torso points differs from the baseline's mean by
            more than this share says nothing (something else came into view).
        make_room_s: for this long after a rise the robot keeps at least the hold distance from
            the person, backing off if nearer (s).
        robot_still_m: the robot moving farther than this from where the baseline began starts
            a new baseline (m).
    """

    waist_min_height_m: float = 0.6
    torso_behind_m: float = 0.3
    radius_m: float = 0.4
    min_points: int = 4
    baseline_s: float = 1.0
    shift_m: float = 0.08
    count_change: float = 0.2
    make_room_s: float = 3.0
    robot_still_m: float = 0.03

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))


class RiseMonitor:
    """The torso's shift (m) from where it sat, while the target counts as seated."""

    def __init__(self, config: RiseConfig) -> None:
        self.config = config
        self._since_s: float | None = None
        self._sum = np.zeros(2)
        self._count = 0
        self._points = 0.0
        self._robot_at: FloatArray | None = None

    def reset(self) -> None:
        """Forget the baseline (the person is no longer seated)."""
        self._since_s = None
        self._sum = np.zeros(2)
        self._count = 0
        self._points = 0.0
        self._robot_at = None

    def update(
        self,
        stamp_s: float,
        legs_xy_m: FloatArray,
        seat_yaw_rad: float,
        waist_points_xy_m: FloatArray,
        robot_xy_m: FloatArray,
    ) -> float | None:
        """The torso's forward shift from its baseline (m), or None while the baseline forms or the view is unclear.

        Args:
            stamp_s: the frame's time (s).
            legs_xy_m: the seated target's tracked position ``(2,)`` (map frame, m).
            seat_yaw_rad: the direction the seat faces (rad).
            waist_points_xy_m: this frame's waist-height scan points ``(M, 2)`` (map frame, m).
            robot_xy_m: the robot's position ``(2,)`` (map frame, m).
        """
        cfg = self.config
        centre = np.asarray(legs_xy_m, dtype=np.float64).reshape(2) - cfg.torso_behind_m * np.array(
            [math.cos(seat_yaw_rad), math.sin(seat_yaw_rad)]
        )
        pts = np.asarray(waist_points_xy_m, dtype=np.float64).reshape(-1, 2)
        near = pts[np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) <= cfg.radius_m]
        if near.shape[0] < cfg.min_points or not np.all(np.isfinite(centre)):
            return None
        centroid = near.mean(axis=0)
        robot = np.asarray(robot_xy_m, dtype=np.float64).reshape(2)
        if self._robot_at is not None and float(np.hypot(*(robot - self._robot_at))) > cfg.robot_still_m:
            self.reset()
        if self._since_s is None:
            self._since_s = stamp_s
            self._robot_at = robot
        if stamp_s - self._since_s <= cfg.baseline_s:
            if self._count and float(np.hypot(*(centroid - self._sum / self._count))) > cfg.shift_m / 2:
                # still settling (lowering onto the seat): the baseline starts again here
                self._since_s, self._sum, self._count, self._points = stamp_s, np.zeros(2), 0, 0.0
            self._sum += centroid
            self._count += 1
            self._points += near.shape[0]
            return None
        baseline = self._sum / max(self._count, 1)
        seen = self._points / max(self._count, 1)
        if abs(near.shape[0] - seen) > cfg.count_change * seen:
            return None  # something else came into view (an arm, a bystander): no verdict
        facing = np.array([math.cos(seat_yaw_rad), math.sin(seat_yaw_rad)])
        return float((centroid - baseline) @ facing)  # forward, over the feet


def waist_points(scans: Sequence[LaserScan], pose: Pose2D, min_height_m: float) -> FloatArray:
    """Every valid end point ``(M, 2)`` of the scans mounted at least ``min_height_m`` high, in the map frame."""
    out = []
    for scan in scans:
        if scan.height_m is None or scan.height_m < min_height_m or scan.mount is None:
            continue  # a scan with no mount cannot be placed
        local = scan.mount.transform_points(scan.points_xy())
        out.append(pose.transform_points(local))  # base frame -> map
    return np.vstack(out) if out else np.zeros((0, 2))


class RiseWatch:
    """The :class:`RiseMonitor` on the target while the state machine has them sitting on a registered seat.

    Args:
        state_machine: the recogniser's state machine (its seat, its state, and its
            :meth:`~attendant.recognition.state_machine.StateMachine.rise`).
        seats: the registered seats.
        config: where the torso is looked for and how far it must move.
    """

    def __init__(self, state_machine: StateMachine, seats: Sequence[Seat], config: RiseConfig) -> None:
        self.state_machine = state_machine
        self.seats = tuple(seats)
        self.config = config
        self._monitor = RiseMonitor(config)

    def watch(
        self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None, seated: bool
    ) -> HumanState | None:
        """STANDING (from :meth:`StateMachine.rise`) when the torso shifted ``shift_m`` forward, else None.

        The monitor watches only while the target is known, counts as ``seated`` (the safety
        layer's verdict) and is recognised as sitting on a registered seat; otherwise, and
        after a rise, its baseline is forgotten.
        """
        sm, cfg = self.state_machine, self.config
        seat = next((x for x in self.seats if x.seat_id == sm.seat_id), None)
        if target is None or seat is None or not seated or sm.state is not HumanState.SITTING:
            self._monitor.reset()
            return None
        points = waist_points(scans, pose, cfg.waist_min_height_m)
        legs, robot = np.array([target.x_m, target.y_m]), np.array([pose.x_m, pose.y_m])
        shift = self._monitor.update(stamp_s, legs, seat.pose.yaw_rad, points, robot)
        if shift is None or not shift >= cfg.shift_m:  # a NaN shift is no rise
            return None
        state = sm.rise(stamp_s, shift)
        self._monitor.reset()
        return state
