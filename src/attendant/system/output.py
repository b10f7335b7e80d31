"""What the closed loop hands to a robot once per frame: :class:`StackOutput`.

The ROS 2 node (:mod:`attendant.io.ros2.attendant_node`) publishes it, recordings store it
(:mod:`attendant.io.recording`); any stack (:class:`~attendant.io.ros2.stack.Stack`) returns one.
"""

from __future__ import annotations

from dataclasses import dataclass

from attendant.types import HumanState, Pose2D, Track, Twist2D


@dataclass(frozen=True, eq=False)
class StackOutput:
    """What a stack decides at one frame.

    Attributes:
        cmd: velocity command for the base, in the base frame (m/s, rad/s).
        tracks: the tracked people, in ``frame_id``.
        target_state: the target's recognised state (None before the target is known).
        goal: the pose the robot is heading for, in ``frame_id`` (None: holding).
        frame_id: frame of ``tracks`` and ``goal`` (``map`` once localised).
        robot_pose: the robot's pose estimate in ``frame_id`` (None: not localised).
    """

    cmd: Twist2D
    tracks: tuple[Track, ...] = ()
    target_state: HumanState | None = None
    goal: Pose2D | None = None
    frame_id: str = "map"
    robot_pose: Pose2D | None = None
