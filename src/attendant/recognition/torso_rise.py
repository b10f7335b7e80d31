"""The stand-up event from the torso at waist height: a seated person's torso leaving where it sat.

A person standing up keeps their feet planted and brings the torso forward over them and up; at
shin height nothing moves until the first step, at waist height the torso moves from the first
moment. While the target counts as seated the monitor keeps the centroid of the waist-height
points around the seated torso (within ``radius_m`` of the point ``torso_behind_m`` behind the
tracked legs, against the seat's facing); its mean over the first ``baseline_s`` in which it stays
within ``shift_m / 2`` of that mean is the baseline (a person still lowering onto the seat starts it
again), and a centroid ``shift_m`` or more forward of it (along the seat's facing) is a rise.

The torso rising into the waist scanners' view *adds* points (in the simulated stand-ups their
number grows by 20-80 % over the rise), while part of it hidden (an arm, a bystander in the line of
sight) takes points away. So a frame says nothing when it holds fewer than ``1 - count_drop`` or
more than ``1 + count_growth`` times the baseline's points; a symmetric rule (one share both ways)
rejects the very frames in which the person rises. The scanners see the side of the torso that
faces them, so the baseline is formed anew whenever the robot has moved more than ``robot_still_m``
from where it stood when the baseline began.

The closed loop's :class:`attendant.system.rising.RiseWatch` runs this monitor (its
:class:`~attendant.system.rising.RiseConfig` holds the same parameters), and so does the hard
benchmark's replay (``docs/recognition.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray
from attendant.validation import require_positive


@dataclass(frozen=True)
class TorsoRiseConfig:
    """Where the torso is looked for and how far it must move.

    Attributes:
        torso_behind_m: the seated torso's centre lies this far behind the tracked legs (m).
        radius_m: waist points this close to it are the torso (m).
        min_points: fewer torso points than this say nothing (the torso is not seen).
        baseline_s: the centroid's mean over this long after the person counts as seated is the
            baseline (s).
        shift_m: a centroid this far forward of the baseline (along the seat's facing) is a rise (m).
            0.05 m was chosen on the hard benchmark's train and
            validation stand-ups: at 0.04 m a seated person's jitter makes false rises.
        count_drop: a frame with fewer than ``1 - count_drop`` times the baseline's mean number of
            torso points says nothing (part of the torso hidden); a share in ``(0, 1]``.
        count_growth: a frame with more than ``1 + count_growth`` times that number says nothing
            (something else came into view); 1.0 (twice the points) was chosen with ``shift_m``.
        robot_still_m: the robot moving farther than this from where the baseline began starts a
            new baseline (m).
    """

    torso_behind_m: float = 0.3
    radius_m: float = 0.4
    min_points: int = 4
    baseline_s: float = 1.0
    shift_m: float = 0.05
    count_drop: float = 0.2
    count_growth: float = 1.0
    robot_still_m: float = 0.03

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))
        if self.count_drop > 1.0:
            raise ValueError(f"count_drop must be in (0, 1], got {self.count_drop}")


class TorsoRiseMonitor:
    """The torso's forward shift (m) from where it sat, while the target counts as seated (module docstring)."""

    def __init__(self, config: TorsoRiseConfig) -> None:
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

        Nothing here raises on NaN input: a non-finite position or yaw gives None.
        """
        cfg = self.config
        facing = np.array([math.cos(seat_yaw_rad), math.sin(seat_yaw_rad)])
        centre = np.asarray(legs_xy_m, dtype=np.float64).reshape(2) - cfg.torso_behind_m * facing
        robot = np.asarray(robot_xy_m, dtype=np.float64).reshape(2)
        if not (np.all(np.isfinite(centre)) and np.all(np.isfinite(robot))):
            return None
        pts = np.asarray(waist_points_xy_m, dtype=np.float64).reshape(-1, 2)
        near = pts[np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) <= cfg.radius_m]
        if near.shape[0] < cfg.min_points:
            return None
        centroid = near.mean(axis=0)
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
        n = near.shape[0]
        if n < (1.0 - cfg.count_drop) * seen or n > (1.0 + cfg.count_growth) * seen:
            return None  # part of the torso hidden, or something else came into view: no verdict
        return float((centroid - baseline) @ facing)  # forward, over the feet
