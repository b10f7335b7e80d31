"""The closed-loop :class:`~attendant.system.pipeline.Attendant` as the node's stack, with its localiser exposed.

``Attendant.step`` publishes what a ROS 2 node needs except the pose estimate; this
adapter runs ``Attendant.cycle`` instead, adds the estimate to the
:class:`~attendant.system.output.StackOutput`, and is
:class:`~attendant.io.ros2.stack.Localizing`: an initial pose restarts the Monte Carlo
localiser around it (``MonteCarloLocalizer.initialize``), as ``/initialpose`` does for
``amcl``. It is also :class:`~attendant.io.ros2.stack.Attending`: from the last cycle's
report it says why no target is locked (nobody tracked; nobody within the lock's reach in
front of the robot, with the nearest person's distance and bearing; the target lost). The
node wraps any ``Attendant`` a stack factory returns (:func:`node_stack`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from attendant.io.ros2.stack import Stack
from attendant.system.output import StackOutput
from attendant.system.pipeline import Attendant
from attendant.system.report import CycleReport
from attendant.system.stages import MclLocaliser
from attendant.types import FloatArray, LaserScan, LockState, Odometry, Pose2D


class AttendantStack:
    """An :class:`Attendant` as a :class:`~attendant.io.ros2.stack.Stack` that is also ``Localizing``."""

    def __init__(self, attendant: Attendant) -> None:
        self.attendant = attendant
        self.last: CycleReport | None = None
        """The report of the last cycle (None before the first)."""

    def step(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> StackOutput:
        """One ``Attendant.cycle``; its outputs plus the robot's pose estimate (map frame)."""
        self.last = self.attendant.cycle(scans, odometry, stamp_s)
        return self.last.to_stack_output()

    def target_problem(self) -> str | None:
        """Why the last cycle had no target locked (None: locked or coasting); distances in m, bearings in deg."""
        report = self.last
        if report is None:
            return "the stack has not run a frame yet"
        if report.lock in (LockState.LOCKED, LockState.COASTING):
            return None
        if report.lock is LockState.LOST:
            t = report.target
            where = f" near ({t.x_m:.1f}, {t.y_m:.1f}) m" if t is not None else ""
            return f"the target was lost{where}; the lock takes it back when a new track appears near its prediction"
        cfg = self.attendant.config.lock
        reach = (
            f"the person to attend must stand within {cfg.acquire_max_distance_m:.1f} m and "
            f"{math.degrees(cfg.acquire_half_angle_rad):.0f} deg of the robot's heading to be locked, or, "
            f"before the first lock, walk away from it at {cfg.first_acquire_min_speed_mps:.1f} m/s or more "
            f"within {cfg.first_acquire_max_distance_m:.1f} m and {math.degrees(cfg.first_acquire_half_angle_rad):.0f} deg"
        )
        pose = report.robot_pose
        measured = [t for t in report.tracks if not t.coasting]
        if pose is None:
            return f"the robot is not localised yet; {reach}"
        if not measured:
            return f"nobody is tracked; {reach}"
        to_robot = pose.inverse()
        local = [to_robot.compose(Pose2D(t.x_m, t.y_m)) for t in measured]
        near = min(local, key=lambda p: math.hypot(p.x_m, p.y_m))
        return (
            f"{len(measured)} tracked, the nearest {math.hypot(near.x_m, near.y_m):.1f} m away at "
            f"{math.degrees(math.atan2(near.y_m, near.x_m)):+.0f} deg; {reach}"
        )

    def relocalize(self, pose: Pose2D, std_xy_m: float | None, std_yaw_rad: float | None) -> None:
        """Spread the localiser's particles around ``pose`` (spreads in m and rad; None: its defaults).

        Raises:
            ValueError: the attendant does not run Monte Carlo localisation (it dead-reckons
                from a configured start), or the pose or a spread is not finite and non-negative.
        """
        localiser = self.attendant.localiser
        if not isinstance(localiser, MclLocaliser):
            raise ValueError("this attendant does not localise (localize: false); it cannot take an initial pose")
        if not all(math.isfinite(v) for v in (pose.x_m, pose.y_m, pose.yaw_rad)):
            raise ValueError(f"initial pose is not finite: {pose}")
        for name, value in (("std_xy_m", std_xy_m), ("std_yaw_rad", std_yaw_rad)):
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise ValueError(f"initial pose {name} must be finite and >= 0, got {value}")
        localiser.mcl.initialize(pose, std_xy_m, std_yaw_rad)

    def pose_covariance(self) -> FloatArray | None:
        """``(3, 3)`` covariance of the particles over ``[x_m, y_m, yaw_rad]`` (None without Monte Carlo localisation)."""
        localiser = self.attendant.localiser
        if not isinstance(localiser, MclLocaliser) or localiser.mcl.num_particles == 0:
            return None
        return localiser.mcl.estimate()[1]


def node_stack(stack: Stack) -> Stack:
    """``stack``, with an :class:`Attendant` wrapped as an :class:`AttendantStack`."""
    return AttendantStack(stack) if isinstance(stack, Attendant) else stack
