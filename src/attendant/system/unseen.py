"""When the target goes unseen: stop at once, then look where they were going.

The target lock coasts (``LockState.COASTING``) when the target's track is not measured in a
scan: the estimate is then a prediction. For a person who was standing or seated that
prediction is where they are (a seated person's legs under a bench go unseen for seconds);
for a person who was walking it is a guess that grows worse every step, so following it means
driving towards where nobody may be, past people the tracker has mixed up with the target.
:class:`UnseenWatch` says when the robot must stop instead: the target was walking
(``walking_mps`` or faster, measured) when it was last measured, and has been unmeasured for
``stop_after_s`` or longer (the second update in a row that coasts). The robot then brakes at
once (the base's own limit; from 1.0 m/s at 2 m/s^2 it is at rest 0.5 s later) and turns in place to face where the target was
heading (:func:`look_rate`). After ``pause_s`` it goes on towards where the behaviour places
the target (the lock's prediction, which slows to a stop where they were heading) at no more
than ``look_speed_mps``, to see round the corner or the people they went behind
(:attr:`Unseen.looking`). Re-acquisition ends it; so does a ``LOST`` lock, which stops the
robot for good.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from attendant.types import LockState, Pose2D, Track
from attendant.validation import require_non_negative, require_positive


@dataclass(frozen=True)
class UnseenConfig:
    """When a coasting target stops the robot, and how it turns to look.

    Attributes:
        stop_after_s: the robot stops once a walking target has gone unmeasured this long (s;
            0: at the first update that coasts; 0.1, the default: at the second in a row, so
            that a single scan that misses the legs of a person turning through a doorway does
            not brake the robot and leave it behind).
        walking_mps: a target last measured at this speed or faster was walking (m/s).
        look_ahead_s: the robot faces where the target would be this long after they were last
            measured, walking on at that velocity (s).
        look_gain_per_s: yaw rate per radian of heading error while looking (1/s).
        look_max_radps: the most the robot turns while looking (rad/s).
        pause_s: how long the robot stays stopped before it moves to look (s; at least the time
            the base takes to brake from its top speed).
        look_speed_mps: the fastest it moves while looking (m/s).
    """

    stop_after_s: float = 0.1
    walking_mps: float = 0.3
    look_ahead_s: float = 1.0
    look_gain_per_s: float = 1.5
    look_max_radps: float = 0.8
    pause_s: float = 0.8
    look_speed_mps: float = 0.4

    def __post_init__(self) -> None:
        require_non_negative(self, "stop_after_s", "look_ahead_s", "pause_s")
        require_positive(self, "walking_mps", "look_gain_per_s", "look_max_radps", "look_speed_mps")


@dataclass(frozen=True)
class Unseen:
    """A walking target gone unseen.

    Attributes:
        since_s: when the target was last measured (the first update that coasted, s).
        unseen_s: how long ago that was (s).
        look_x_m, look_y_m: where the robot looks: the target's last measured position walked on
            for ``look_ahead_s`` (map frame, m).
        looking: the pause is over: the robot moves, slowly, to look for them.
    """

    since_s: float
    unseen_s: float
    look_x_m: float
    look_y_m: float
    looking: bool = False

    @property
    def reason(self) -> str:
        """The report's reason for the stop or the slow move."""
        did = "moving slowly to look" if self.looking else "stopped, looking"
        return (
            f"target unseen for {self.unseen_s:.1f} s while walking: {did} towards "
            f"({self.look_x_m:.1f}, {self.look_y_m:.1f})"
        )


class UnseenWatch:
    """Follows the lock from update to update; :meth:`update` says when the robot must stop."""

    def __init__(self, config: UnseenConfig | None = None) -> None:
        self.config = config or UnseenConfig()
        self._last: Track | None = None  # the target's last measured estimate
        self._since_s: float | None = None  # when the lock started coasting

    def update(self, stamp_s: float, lock: LockState, target: Track | None) -> Unseen | None:
        """The stop for this frame (None: none). ``target`` is the lock's estimate, ``lock`` its state."""
        if lock is LockState.LOCKED and target is not None and not target.coasting:
            self._last, self._since_s = target, None
            return None
        if lock is not LockState.COASTING or self._last is None:
            self._since_s = None
            return None
        if self._since_s is None:
            self._since_s = stamp_s
        last, cfg = self._last, self.config
        if not math.isfinite(last.speed_mps) or last.speed_mps < cfg.walking_mps:
            return None
        unseen_s = stamp_s - self._since_s
        if unseen_s < cfg.stop_after_s - 1e-9:
            return None
        ahead = cfg.look_ahead_s
        x, y = last.x_m + ahead * last.vx_mps, last.y_m + ahead * last.vy_mps
        return Unseen(self._since_s, unseen_s, x, y, unseen_s >= cfg.stop_after_s + cfg.pause_s - 1e-9)


def look_rate(pose: Pose2D, x_m: float, y_m: float, config: UnseenConfig) -> float:
    """The yaw rate (rad/s) that turns the robot at ``pose`` to face ``(x_m, y_m)``, within the limit."""
    error = math.remainder(math.atan2(y_m - pose.y_m, x_m - pose.x_m) - pose.yaw_rad, 2.0 * math.pi)
    return max(-config.look_max_radps, min(config.look_max_radps, config.look_gain_per_s * error))
