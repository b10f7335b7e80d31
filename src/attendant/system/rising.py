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
the baseline began. The monitor is :class:`~attendant.recognition.torso_rise.TorsoRiseMonitor`
(the recognition benchmark's replay runs the same one); :class:`RiseWatch` runs it every frame
while the target counts as seated on a registered seat and moves the state machine to STANDING
on a rise.

The same torso says whether a person recognised as sitting *is* seated
(:meth:`RiseWatch.torso_seated`): seated, the torso is over the seat, ``knee_forward_m`` (about
0.45 m) behind the shins the tracker follows; standing, lowering or shuffling back towards the
seat, it is over the feet. A torso centroid less than ``seated_behind_m`` behind the legs
(against the seat's facing) is a person not yet seated, whom the robot does not approach
within the hold distance (:class:`~attendant.safety.separation.SeatedTimer`): a person who
stopped beside a seat and was taken for sitting, or one still lowering, may step off at once.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.recognition.state_machine import StateMachine
from attendant.recognition.torso_rise import TorsoRiseConfig, TorsoRiseMonitor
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
            rising (m): 0.05 m, chosen on the recognition benchmark's train and validation
            stand-ups (at 0.04 m a seated person's jitter made false rises).
        count_change: a frame with fewer than ``1 - count_change`` times the baseline's mean
            number of torso points says nothing (part of the torso hidden).
        count_growth: a frame with more than ``1 + count_growth`` times that number says nothing
            (something else came into view); the torso rising into the scanners' view adds
            points, 20-80 % over a simulated rise, so a rule as tight as ``count_change``
            rejected the very frames of the rise.
        make_room_s: for this long after a rise the robot keeps at least the hold distance from
            the person, backing off if nearer (s).
        robot_still_m: the robot moving farther than this from where the baseline began starts
            a new baseline (m).
        seated_behind_m: a torso centroid at least this far behind the tracked legs (against
            the seat's facing) is a seated torso (m); a standing person's is over their feet.
        seated_check_behind_m, seated_check_radius_m: that centroid is of the waist points
            within ``seated_check_radius_m`` of the point ``seated_check_behind_m`` behind the
            legs (m).
    """

    waist_min_height_m: float = 0.6
    torso_behind_m: float = 0.3
    radius_m: float = 0.4
    min_points: int = 4
    baseline_s: float = 1.0
    shift_m: float = 0.05
    count_change: float = 0.2
    count_growth: float = 1.0
    make_room_s: float = 3.0
    robot_still_m: float = 0.03
    seated_behind_m: float = 0.15
    seated_check_behind_m: float = 0.15
    seated_check_radius_m: float = 0.45

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))
        if self.count_change > 1.0:
            raise ValueError(f"count_change must be in (0, 1], got {self.count_change}")

    def torso(self) -> TorsoRiseConfig:
        """The rise monitor's own configuration (:class:`~attendant.recognition.torso_rise.TorsoRiseMonitor`)."""
        return TorsoRiseConfig(
            torso_behind_m=self.torso_behind_m,
            radius_m=self.radius_m,
            min_points=self.min_points,
            baseline_s=self.baseline_s,
            shift_m=self.shift_m,
            count_drop=self.count_change,
            count_growth=self.count_growth,
            robot_still_m=self.robot_still_m,
        )


def torso_points(
    legs_xy_m: FloatArray, seat_yaw_rad: float, waist_points_xy_m: FloatArray, behind_m: float, radius_m: float
) -> FloatArray:
    """The waist points ``(K, 2)`` within ``radius_m`` of the point ``behind_m`` behind the legs (map frame, m).

    Behind: against the seat's facing ``seat_yaw_rad``; none when that point is not finite.
    """
    legs = np.asarray(legs_xy_m, dtype=np.float64).reshape(2)
    centre = legs - behind_m * np.array([math.cos(seat_yaw_rad), math.sin(seat_yaw_rad)])
    pts = np.asarray(waist_points_xy_m, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(centre)):
        return pts[:0]
    near: FloatArray = pts[np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) <= radius_m]
    return near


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
    """The torso's rise monitor on the target while the state machine has them sitting on a registered seat.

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
        self._monitor = TorsoRiseMonitor(config.torso())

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

    def torso_seated(self, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None) -> bool | None:
        """Whether the torso of a target recognised as sitting on a registered seat is seated.

        True when the centroid of the waist points within ``seated_check_radius_m`` of the point
        ``seated_check_behind_m`` behind the legs (:func:`torso_points`: a region that holds a
        standing torso over the feet and a seated one over the seat) is
        ``seated_behind_m`` or more behind the tracked legs, False when it is nearer them (over the
        feet: standing), None when there is no verdict (not recognised as sitting, no registered
        seat, the torso not seen).
        """
        sm, cfg = self.state_machine, self.config
        seat = next((x for x in self.seats if x.seat_id == sm.seat_id), None)
        if target is None or seat is None or sm.state is not HumanState.SITTING:
            return None
        legs = np.array([target.x_m, target.y_m])
        points = waist_points(scans, pose, cfg.waist_min_height_m)
        near = torso_points(legs, seat.pose.yaw_rad, points, cfg.seated_check_behind_m, cfg.seated_check_radius_m)
        if near.shape[0] < cfg.min_points:
            return None
        facing = np.array([math.cos(seat.pose.yaw_rad), math.sin(seat.pose.yaw_rad)])
        return bool((legs - near.mean(axis=0)) @ facing >= cfg.seated_behind_m)
