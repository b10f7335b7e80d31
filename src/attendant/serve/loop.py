"""What the web side serves: a loop's frames, the protocol both loops satisfy, and what they both do.

Two loops are served: :class:`~attendant.serve.runner.LoopRunner` (the simulator and the
attendant in-process) and :class:`~attendant.serve.ros2_loop.NodeLoop` (the attendant's ROS 2
node on a DDS graph). The application (:mod:`~attendant.serve.app`), the snapshot
(:mod:`~attendant.serve.snapshot`) and the operations (:mod:`~attendant.serve.operations`)
read any :class:`ServedLoop`. Both loops apply the operator's target choice with
:func:`retarget` and the screen's "go away" with :func:`go_away_command`.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from attendant.serve.controls import Controls
from attendant.serve.retreat import RetreatConfig, retreat_command
from attendant.sim.env import GroundTruth, Observation
from attendant.system.pipeline import Attendant
from attendant.system.report import CycleReport
from attendant.system.stages import LockedTracker
from attendant.tracking.lock import TargetLock
from attendant.types import HumanState, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.serve")

RTF_WINDOW_S = 2.0
"""The real-time factor is measured over this much wall time (s)."""


@dataclass(frozen=True, eq=False)
class LoopFrame:
    """One cycle of the loop, as the pages and the Foxglove view see it.

    Attributes:
        wall_s: when the cycle ended (s since the epoch).
        observation: the scans and odometry the attendant decided on.
        truth: the simulator's ground truth after the step (None on the ROS 2 node: a robot
            has none).
        report: what the attendant decided.
        cmd: the command the base got (base frame, m/s, rad/s).
        override: why ``cmd`` is not the attendant's ("" when it is).
        rtf: sensor time over wall time in the last few seconds (NaN at first).
        trial: how many trials ran before this one in this process (0 on the node).
    """

    wall_s: float
    observation: Observation
    truth: GroundTruth | None
    report: CycleReport
    cmd: Twist2D
    override: str
    rtf: float
    trial: int

    @property
    def stamp_s(self) -> float:
        """The frame's time (s): the ground truth's after the step, else the attendant's cycle's."""
        return self.truth.stamp_s if self.truth is not None else self.report.stamp_s


class World(Protocol):
    """The site a loop runs in: its name, map and registered seats (a :class:`~attendant.world.scenario.Scenario` is one)."""

    @property
    def name(self) -> str:
        """Shown on the pages."""
        ...

    @property
    def grid(self) -> OccupancyGrid:
        """The map the attendant localises and plans in."""
        ...

    @property
    def seats(self) -> Sequence[Seat]:
        """The registered seats."""
        ...


@dataclass(frozen=True)
class Site:
    """A :class:`World` without a scenario: a map and seats from a ROS 2 graph."""

    name: str
    grid: OccupancyGrid
    seats: tuple[Seat, ...]


class ServedLoop(Protocol):
    """What the web side reads from a running loop and how it starts and ends it."""

    @property
    def scenario(self) -> World:
        """Where the loop runs."""
        ...

    @property
    def adaptive(self) -> bool:
        """The paper's "with" condition (False: follow only)."""
        ...

    @property
    def phase(self) -> str:
        """One of :data:`~attendant.serve.runner.PHASES`."""
        ...

    @property
    def scanners(self) -> tuple[str, ...]:
        """The scanners' names, in the order of the frames' scans (the Foxglove channels ``/scan/<name>``)."""
        ...

    @property
    def footprint_m(self) -> float:
        """The robot's footprint radius (m), as Foxglove draws it."""
        ...

    @property
    def error(self) -> str:
        """Why the loop failed ("" unless ``phase`` is ``failed``)."""
        ...

    def latest(self) -> LoopFrame | None:
        """The newest frame (None before the first cycle)."""
        ...

    def add_hook(self, hook: Callable[[LoopFrame], None]) -> None:
        """Call ``hook`` with every frame (quickly; off the web server's threads)."""
        ...

    def start(self) -> None:
        """Start the loop's thread."""
        ...

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the loop (the robot commanded to rest) and wait up to ``timeout_s`` (s)."""
        ...

    def wait_running(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` (s) for the first frame; whether the loop runs."""
        ...


def retarget(attendant: Attendant, track_id: int, controls: Controls) -> None:
    """Start a new target lock asked for ``track_id``: the next tracker update locks it by rule 1.

    The old lock's memory goes with it; an attendant without a target lock is refused (recorded).
    """
    tracker = attendant.tracker
    if not isinstance(tracker, LockedTracker):
        controls.record("refused", "loop", reason="this attendant's tracker has no target lock to set")
        return
    tracker.lock = TargetLock(tracker.lock.config, target_id=track_id)
    LOG.info("target lock asked for track %d", track_id)


def go_away_command(
    controls: Controls, grid: OccupancyGrid, report: CycleReport, cmd: Twist2D, retreat: RetreatConfig
) -> tuple[Twist2D, str]:
    """The screen's "go away" command instead of ``cmd`` (and why), until the person walks on."""
    if report.state is HumanState.WALKING:
        controls.end_go_away("the person walks on")
        return cmd, ""
    target_id = report.target.track_id if report.target is not None else None
    others = [t for t in report.tracks if t.track_id != target_id]
    return retreat_command(grid, report.robot_pose, report.target, others, retreat)


class RealTimeFactor:
    """Sensor (or simulated) time over wall time in the last :data:`RTF_WINDOW_S` of wall time."""

    def __init__(self) -> None:
        self._rates: deque[tuple[float, float]] = deque()

    def clear(self) -> None:
        """Start again (a new trial)."""
        self._rates.clear()

    def add(self, wall_s: float, stamp_s: float) -> float:
        """Take one frame's wall time and stamp (s); the factor, NaN over less than 50 ms of wall time."""
        self._rates.append((wall_s, stamp_s))
        while self._rates and wall_s - self._rates[0][0] > RTF_WINDOW_S:
            self._rates.popleft()
        w0, s0 = self._rates[0]
        return (stamp_s - s0) / (wall_s - w0) if wall_s - w0 > 0.05 else math.nan
