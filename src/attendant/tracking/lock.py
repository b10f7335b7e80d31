"""Target lock: which track is the person the robot attends, kept through crossings and occlusions.

Acquisition: the nearest confirmed track in front of the robot (within
``acquire_max_distance_m`` and ``acquire_half_angle_rad`` of the robot's heading), or a
track id given by the caller.

While the target's track exists the lock follows it: ``LOCKED`` when it was measured in
this scan, ``COASTING`` when the tracker predicts it through an occlusion. When the track
is deleted, the lock extrapolates the target itself (velocity decaying with
``coast_velocity_time_s``) and stays ``COASTING`` up to ``lost_after_s``, then ``LOST``.
Re-acquisition never jumps to someone else: only a track that did not exist while the
target was last seen (a new track, so not a bystander the tracker already knew) may
take over, and only if it appeared within a radius of the predicted position that grows
with the time since the target was seen (``reacquire_radius_m +
reacquire_speed_mps * t``, at most ``reacquire_max_radius_m``), its velocity is
consistent with the target's extrapolated velocity (``reacquire_max_speed_change_mps``;
the extrapolation decays, so a target that stopped or sat down while hidden is found), it is
not nearer to where another person stood when the target was lost than to the target's
predicted position (a bystander standing there, slower than ``still_speed_mps``, whose
track was dropped and born again is not the target; a new track's velocity is unknown, so
only tracks whose velocity is known that well count),
and no other candidate is nearly as close (``reacquire_ambiguity_ratio``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from attendant.types import LockState, Pose2D, Track


@dataclass(frozen=True)
class LockConfig:
    """Parameters of :class:`TargetLock` (see the module docstring)."""

    acquire_max_distance_m: float = 3.0
    acquire_half_angle_rad: float = math.radians(35.0)
    lost_after_s: float = 2.5
    coast_velocity_time_s: float = 1.0
    reacquire_radius_m: float = 0.6
    reacquire_speed_mps: float = 0.8
    reacquire_max_radius_m: float = 3.0
    reacquire_max_speed_change_mps: float = 1.2
    reacquire_ambiguity_ratio: float = 1.5
    still_speed_mps: float = 0.3

    def __post_init__(self) -> None:
        for name in (
            "acquire_max_distance_m",
            "acquire_half_angle_rad",
            "lost_after_s",
            "coast_velocity_time_s",
            "reacquire_radius_m",
            "reacquire_max_radius_m",
            "reacquire_max_speed_change_mps",
            "still_speed_mps",
        ):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f"{name} must be positive, got {value}")
        if self.reacquire_speed_mps < 0.0:
            raise ValueError(f"reacquire_speed_mps must be >= 0, got {self.reacquire_speed_mps}")
        if self.reacquire_ambiguity_ratio < 1.0:
            raise ValueError(f"reacquire_ambiguity_ratio must be >= 1, got {self.reacquire_ambiguity_ratio}")


class TargetLock:
    """Keeps one person locked as the target across the tracker's updates.

    Args:
        config: lock parameters.
        target_id: lock this track id from the start (``None``: acquire the person in front).
    """

    def __init__(self, config: LockConfig | None = None, target_id: int | None = None) -> None:
        self.config = config if config is not None else LockConfig()
        self._requested_id = target_id
        self._target_id: int | None = None
        self._state = LockState.NONE
        self._last: Track | None = None
        self._estimate: Track | None = None
        self._known_ids: set[int] = set()
        self._known_at_loss: set[int] | None = None
        self._others_at_loss: list[tuple[float, float]] = []
        self._handovers = 0

    @property
    def target_id(self) -> int | None:
        """Track id of the target (``None`` before acquisition)."""
        return self._target_id

    @property
    def state(self) -> LockState:
        """The lock state after the last update."""
        return self._state

    @property
    def reacquisitions(self) -> int:
        """How often the target was handed to a new track after losing its own."""
        return self._handovers

    def target(self) -> Track | None:
        """The target's track, or the lock's extrapolation while it is coasting or lost."""
        return self._estimate

    def update(self, tracks: Sequence[Track], stamp_s: float, robot_pose: Pose2D | None = None) -> LockState:
        """Follow the target through one tracker update.

        Args:
            tracks: the tracker's confirmed tracks at ``stamp_s``.
            stamp_s: their stamp (s).
            robot_pose: the robot's pose in the tracks' frame (``None``: tracks are in the
                robot's frame), used to find the person in front.

        Returns:
            The new lock state.
        """
        by_id = {t.track_id: t for t in tracks}
        if self._target_id is None:
            chosen = self._acquire(tracks, robot_pose)
            if chosen is not None:
                self._follow(chosen)
        else:
            self._keep(by_id.get(self._target_id), tracks, stamp_s)
        self._known_ids.update(by_id)
        return self._state

    def _keep(self, current: Track | None, tracks: Sequence[Track], stamp_s: float) -> None:
        if current is not None and not current.coasting:
            self._follow(current)
            return
        if self._known_at_loss is None:
            self._known_at_loss = set(self._known_ids)
            self._others_at_loss = [(t.x_m, t.y_m) for t in tracks if self._standing_other(t)]
        predicted = current if current is not None else self._predicted(stamp_s)
        candidate = self._reacquire(tracks, stamp_s, predicted)
        if candidate is not None:
            self._handovers += 1
            self._follow(candidate)
            return
        self._estimate = predicted
        last = self._last
        lost = last is None or stamp_s - last.stamp_s > self.config.lost_after_s
        self._state = LockState.LOST if lost else LockState.COASTING

    def _standing_other(self, track: Track) -> bool:
        """Whether ``track`` is someone else, measured now and known to stand (slow, with a settled velocity)."""
        if track.track_id == self._target_id or track.coasting:
            return False
        velocity_std = math.sqrt(max(0.0, float(track.covariance[2, 2] + track.covariance[3, 3])))
        limit = self.config.still_speed_mps
        return bool(track.speed_mps < limit and velocity_std < limit)

    def _follow(self, track: Track) -> None:
        self._target_id = track.track_id
        self._estimate = track
        if track.coasting:
            self._state = LockState.COASTING
        else:
            self._state = LockState.LOCKED
            self._last = track
            self._known_at_loss = None

    def _acquire(self, tracks: Sequence[Track], robot_pose: Pose2D | None) -> Track | None:
        cfg = self.config
        if self._requested_id is not None:
            return next((t for t in tracks if t.track_id == self._requested_id), None)
        to_robot = robot_pose.inverse() if robot_pose is not None else Pose2D(0.0, 0.0, 0.0)
        best: Track | None = None
        best_d = math.inf
        for t in tracks:
            if t.coasting:
                continue
            local = to_robot.compose(Pose2D(t.x_m, t.y_m))
            d = math.hypot(local.x_m, local.y_m)
            if local.x_m <= 0.0 or d > cfg.acquire_max_distance_m:
                continue
            if abs(math.atan2(local.y_m, local.x_m)) > cfg.acquire_half_angle_rad:
                continue
            if d < best_d:
                best, best_d = t, d
        return best

    def _predicted(self, stamp_s: float) -> Track | None:
        """The last measured target state extrapolated to ``stamp_s`` (velocity decaying)."""
        last = self._last
        if last is None:
            return None
        dt = max(0.0, stamp_s - last.stamp_s)
        tau = self.config.coast_velocity_time_s
        decay = math.exp(-dt / tau)
        travel = tau * (1.0 - decay)
        return replace(
            last,
            stamp_s=stamp_s,
            x_m=last.x_m + last.vx_mps * travel,
            y_m=last.y_m + last.vy_mps * travel,
            vx_mps=last.vx_mps * decay,
            vy_mps=last.vy_mps * decay,
            coasting=True,
        )

    def _reacquire(self, tracks: Sequence[Track], stamp_s: float, predicted: Track | None) -> Track | None:
        cfg = self.config
        last = self._last
        if predicted is None or last is None:
            return None
        excluded = self._known_at_loss if self._known_at_loss is not None else self._known_ids
        elapsed = max(0.0, stamp_s - last.stamp_s)
        radius = min(cfg.reacquire_max_radius_m, cfg.reacquire_radius_m + cfg.reacquire_speed_mps * elapsed)
        candidates: list[tuple[float, Track]] = []
        for t in tracks:
            if t.track_id in excluded or t.coasting:
                continue
            d = math.hypot(t.x_m - predicted.x_m, t.y_m - predicted.y_m)
            dv = math.hypot(t.vx_mps - predicted.vx_mps, t.vy_mps - predicted.vy_mps)
            if any(math.hypot(t.x_m - x, t.y_m - y) < d for x, y in self._others_at_loss):
                continue  # where someone else stood: that person's track born again
            if d <= radius and dv <= cfg.reacquire_max_speed_change_mps:
                candidates.append((d, t))
        if not candidates:
            return None
        candidates.sort(key=lambda c: c[0])
        if len(candidates) > 1 and candidates[1][0] < cfg.reacquire_ambiguity_ratio * max(candidates[0][0], 0.1):
            return None
        return candidates[0][1]
