"""What one cycle of the attendant decided: :class:`CycleReport`, for the robot and for the record."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from attendant.behaviour.actions import ActionKind
from attendant.behaviour.waiting_position import WaitingPosition
from attendant.navigation.trajectory import Trajectory
from attendant.system.output import StackOutput
from attendant.types import HumanState, LockState, Pose2D, Track, Twist2D


@dataclass(frozen=True, eq=False)
class CycleReport:
    """Everything one cycle decided, for the robot and for the record.

    Attributes:
        stamp_s: the frame's time (s).
        cmd: the command sent to the base (base frame, m/s and rad/s).
        robot_pose: the localiser's estimate (map frame), None before the first estimate.
        tracks: confirmed tracks (map frame).
        target: the target's track (or the lock's extrapolation), None when unknown.
        lock: the lock state.
        state: the target's recognised state.
        action: what the behaviour chose.
        goal: where the robot is heading (map frame), None when holding.
        trajectory: the plan being followed (its own clock), None when holding.
        waiting: the last waiting-position result while the target sits.
        stopped_by: why the robot was stopped this cycle ("" when it was not).
        note: the behaviour's reason.
        stage_s: wall time (s) each stage took in this cycle (only the stages that ran;
            see :mod:`attendant.system.pipeline` for their names).
        stage_calls: how often each of them ran in this cycle.
    """

    stamp_s: float
    cmd: Twist2D
    robot_pose: Pose2D | None
    tracks: tuple[Track, ...]
    target: Track | None
    lock: LockState
    state: HumanState
    action: ActionKind
    goal: Pose2D | None
    trajectory: Trajectory | None
    waiting: WaitingPosition | None
    stopped_by: str
    note: str
    stage_s: Mapping[str, float] = field(default_factory=dict)
    stage_calls: Mapping[str, int] = field(default_factory=dict)

    def to_stack_output(self) -> StackOutput:
        """The part a ROS 2 node publishes."""
        return StackOutput(
            cmd=self.cmd,
            tracks=self.tracks,
            target_state=self.state,
            goal=self.goal,
            frame_id="map",
            robot_pose=self.robot_pose,
        )

    def slowed(self, max_speed_mps: float, reason: str) -> CycleReport:
        """This report with its command's speed capped at ``max_speed_mps`` (m/s), for ``reason``.

        The translation ``(vx, vy)`` is scaled by ``max_speed_mps / |(vx, vy)|`` when faster;
        the turn rate is kept. ``stopped_by`` becomes ``reason`` unless it says something already.
        """
        slowed = capped(self.cmd, max_speed_mps)
        if slowed is self.cmd:
            return self
        return dataclasses.replace(self, cmd=slowed, stopped_by=self.stopped_by or reason)


def capped(cmd: Twist2D, max_speed_mps: float) -> Twist2D:
    """``cmd`` with its translation ``(vx, vy)`` scaled down to ``max_speed_mps`` (m/s) when faster (else ``cmd`` itself).

    The turn rate is kept.
    """
    speed = math.hypot(cmd.vx_mps, cmd.vy_mps)
    if speed <= max_speed_mps:
        return cmd
    k = max_speed_mps / speed
    return Twist2D(cmd.vx_mps * k, cmd.vy_mps * k, cmd.wz_radps)
