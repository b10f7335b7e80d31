"""The default stages where they need adapting to :mod:`attendant.system.interfaces`.

- :class:`LockedTracker`: the people tracker and the target lock as one :class:`~attendant.system.interfaces.Tracker`.
- :class:`StateMachineRecogniser`: the HCRF state machine as the :class:`~attendant.system.interfaces.Recogniser`.
- :class:`FollowOnlyRecogniser`: the paper's "without" condition, which never recognises.
- :class:`MclLocaliser`: Monte Carlo localisation as the :class:`~attendant.system.interfaces.Localiser`.
- :class:`DeadReckoning`: odometry from a known start, when the robot does not localise.
"""

from __future__ import annotations

from collections.abc import Sequence

from attendant.navigation.localization import MonteCarloLocalizer
from attendant.recognition.state_machine import StateMachine
from attendant.system.interfaces import Tracked
from attendant.tracking.lock import TargetLock
from attendant.tracking.tracker import PeopleTracker
from attendant.types import Detection, HumanState, LaserScan, LockState, Odometry, Pose2D, Track
from attendant.world.furniture import Seat


class LockedTracker:
    """One :class:`~attendant.tracking.tracker.PeopleTracker` update, then the :class:`~attendant.tracking.lock.TargetLock`'s."""

    def __init__(self, tracker: PeopleTracker, lock: TargetLock) -> None:
        self.tracker = tracker
        self.lock = lock

    def track(self, detections: Sequence[Detection], stamp_s: float, pose: Pose2D) -> Tracked:
        """The confirmed tracks at ``stamp_s`` (map frame) and the lock's target among them."""
        tracks = tuple(self.tracker.update(detections, stamp_s, pose))
        lock = self.lock.update(tracks, stamp_s, pose)
        return Tracked(tracks, self.lock.target(), lock, self.lock.target_id)


class StateMachineRecogniser:
    """The HCRF state machine, fed the target's track while it is locked (None otherwise: not seen)."""

    def __init__(self, state_machine: StateMachine, seats: Sequence[Seat]) -> None:
        self.state_machine = state_machine
        self.seats = tuple(seats)

    def recognise(self, stamp_s: float, target: Track | None, lock: LockState) -> HumanState:
        """One state-machine update; a coasting or lost target counts as unseen."""
        seen = target if lock is LockState.LOCKED else None
        return self.state_machine.update(stamp_s, seen, self.seats)


class FollowOnlyRecogniser:
    """The paper's "without" condition: INITIAL until the target is first locked, then WALKING for good."""

    def __init__(self) -> None:
        self.state = HumanState.INITIAL

    def recognise(self, stamp_s: float, target: Track | None, lock: LockState) -> HumanState:
        """WALKING from the first update with the target locked on."""
        if self.state is HumanState.INITIAL and lock is LockState.LOCKED:
            self.state = HumanState.WALKING
        return self.state


class MclLocaliser:
    """:class:`~attendant.navigation.localization.MonteCarloLocalizer`'s estimate as the pose.

    ``mcl`` is the filter itself: the ROS 2 node restarts it at an initial pose and
    publishes its covariance (:mod:`attendant.io.ros2.attendant_stack`).
    """

    def __init__(self, mcl: MonteCarloLocalizer) -> None:
        self.mcl = mcl

    def localise(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D:
        """One filter update (or odometry's dead reckoning between updates); raises ``NavigationError`` on failure."""
        return self.mcl.update(odometry, scans).pose


class DeadReckoning:
    """The pose from odometry alone: ``start`` composed with odometry's motion since the first reading.

    ``pose_t = start (+) (odom_0^-1 (+) odom_t)``, with ``(+)`` pose composition: no map, no
    correction, odometry's drift kept.
    """

    def __init__(self, start: Pose2D) -> None:
        self.start = start
        self._odom0: Pose2D | None = None

    def localise(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D:
        """The dead-reckoned pose (map frame); the first call sets odometry's origin."""
        if self._odom0 is None:
            self._odom0 = odometry.pose
        return self.start.compose(self._odom0.inverse().compose(odometry.pose))
