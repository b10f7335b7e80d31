"""Target lock: which track is the person the robot attends, kept through crossings and occlusions.

Acquisition: the nearest confirmed track in front of the robot (within
``acquire_max_distance_m`` and ``acquire_half_angle_rad`` of the robot's heading), or a
track id given by the caller.

While the target's track exists the lock follows it: ``LOCKED`` when it was measured in
this scan, ``COASTING`` when the tracker predicts it through an occlusion. When the track
is deleted, the lock extrapolates the target itself (velocity decaying with
``coast_velocity_time_s``) and stays ``COASTING`` up to ``lost_after_s``, then ``LOST``; a
target last seen standing still or seated (slower than ``still_speed_mps``) is where it was
far longer than a walker, and stays ``COASTING`` up to ``still_lost_after_s`` (a seated
person's legs under a bench or in the robot's near field can go undetected for seconds).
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
only tracks followed for ``settled_after_s`` count),
and no other candidate is nearly as close (``reacquire_ambiguity_ratio``).

Identity check: the tracker itself can swap identities when the target walks close past a
standing bystander: the target's track takes the bystander's legs and stops, and the target
walks on as a new track or as the bystander's. A newborn or standing track that comes within
``identity_watch_radius_m`` of the target is watched for ``identity_check_s``. The lock
moves to it once it moves on as the target was moving ``identity_lookback_s`` before (within
``identity_speed_change_mps`` of that velocity, and nearer the constant-velocity prediction
from then) while the target's track has lost that velocity: by ``identity_stop_change_mps``
for a newborn, or by coming to stand within ``identity_swap_radius_m`` of where the standing
one stood (the two swapped places), for ``identity_updates`` updates in a row. A target who
stops, turns or sits keeps the lock: the other then does not move as the target did; a
companion walking beside the target is not watched (neither newborn nor standing). One swap
needs no motion: the target walks in front of a bystander who is hidden behind them, their
track takes the bystander's legs and stands there (the bystander's own track coasts), and the
target, arriving at a seat, stops as a new track; a newborn nearer the prediction then takes
over when the target's track stands where that bystander stood (see ``_swapped``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace

from attendant.types import LockState, Pose2D, Track


@dataclass(frozen=True)
class LockConfig:
    """Parameters of :class:`TargetLock` (see the module docstring)."""

    acquire_max_distance_m: float = 3.0
    acquire_half_angle_rad: float = math.radians(35.0)
    lost_after_s: float = 2.5
    still_lost_after_s: float = 60.0
    settled_after_s: float = 0.5
    coast_velocity_time_s: float = 1.0
    reacquire_radius_m: float = 0.6
    reacquire_speed_mps: float = 0.8
    reacquire_max_radius_m: float = 3.0
    reacquire_max_speed_change_mps: float = 1.2
    reacquire_ambiguity_ratio: float = 1.5
    still_speed_mps: float = 0.3
    identity_watch_radius_m: float = 1.2
    identity_lookback_s: float = 1.0
    identity_check_s: tuple[float, float] = (0.5, 2.0)
    identity_speed_change_mps: float = 0.5
    identity_stop_change_mps: float = 0.8
    identity_min_speed_mps: float = 0.5
    identity_swap_radius_m: float = 0.4
    identity_updates: int = 3

    def __post_init__(self) -> None:
        for name in (
            "acquire_max_distance_m",
            "acquire_half_angle_rad",
            "lost_after_s",
            "still_lost_after_s",
            "settled_after_s",
            "coast_velocity_time_s",
            "reacquire_radius_m",
            "reacquire_max_radius_m",
            "reacquire_max_speed_change_mps",
            "still_speed_mps",
            "identity_watch_radius_m",
            "identity_lookback_s",
            "identity_speed_change_mps",
            "identity_stop_change_mps",
            "identity_min_speed_mps",
            "identity_swap_radius_m",
        ):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f"{name} must be positive, got {value}")
        if self.reacquire_speed_mps < 0.0:
            raise ValueError(f"reacquire_speed_mps must be >= 0, got {self.reacquire_speed_mps}")
        if self.identity_updates < 1:
            raise ValueError(f"identity_updates must be >= 1, got {self.identity_updates}")
        lo, hi = self.identity_check_s
        if not 0.0 <= lo < hi:
            raise ValueError(
                f"identity_check_s must be (start, end) with 0 <= start < end, got {self.identity_check_s}"
            )
        if self.reacquire_ambiguity_ratio < 1.0:
            raise ValueError(f"reacquire_ambiguity_ratio must be >= 1, got {self.reacquire_ambiguity_ratio}")


@dataclass
class _Watch:
    """A track that came near the target: since when, the target's state before, how it stood,
    and for how many updates in a row it has looked like the target (``evidence``)."""

    track_id: int
    reference: Track
    since_s: float
    newborn: bool
    other_xy_m: tuple[float, float]
    evidence: int = 0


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
        self._history: deque[Track] = deque()
        self._watches: list[_Watch] = []
        self._first_seen_s: dict[int, float] = {}
        self._standing_spots: dict[int, tuple[float, float, float]] = {}  # id -> (x, y, last stamp)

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
        self._first_seen_s = {i: self._first_seen_s.get(i, stamp_s) for i in by_id}
        if self._target_id is None:
            chosen = self._acquire(tracks, robot_pose)
            if chosen is not None:
                self._follow(chosen)
        else:
            self._keep(by_id.get(self._target_id), tracks, stamp_s)
            self._check_identity(by_id, stamp_s)
        self._note_standing(tracks, stamp_s)
        self._known_ids.update(by_id)
        return self._state

    def _note_standing(self, tracks: Sequence[Track], stamp_s: float) -> None:
        """Remember where other people stood (for ``identity_check_s[1]`` after they were last seen there)."""
        for t in tracks:
            if self._standing_other(t):
                self._standing_spots[t.track_id] = (t.x_m, t.y_m, stamp_s)
            elif not t.coasting:
                self._standing_spots.pop(t.track_id, None)  # measured and moving (or the target)
        horizon = self.config.identity_check_s[1]
        self._standing_spots = {i: v for i, v in self._standing_spots.items() if stamp_s - v[2] <= horizon}

    def _check_identity(self, by_id: dict[int, Track], stamp_s: float) -> None:
        """Watch tracks that come near the target; move the lock when the tracker swapped identities."""
        cfg = self.config
        target = by_id.get(self._target_id) if self._target_id is not None else None
        if target is not None and not target.coasting:
            self._history.append(target)
        while self._history and stamp_s - self._history[0].stamp_s > cfg.identity_lookback_s + cfg.identity_check_s[1]:
            self._history.popleft()
        here = self._estimate
        watched = {w.track_id for w in self._watches}
        if here is not None:
            for t in by_id.values():
                if t.track_id == self._target_id or t.track_id in watched or t.coasting:
                    continue
                if math.hypot(t.x_m - here.x_m, t.y_m - here.y_m) > cfg.identity_watch_radius_m:
                    continue
                ref = self._state_before(stamp_s - cfg.identity_lookback_s)
                if ref is not None and ref.speed_mps >= cfg.identity_min_speed_mps:
                    newborn = t.track_id not in self._known_ids
                    standing = self._standing_other(t)
                    if newborn or standing:
                        self._watches.append(_Watch(t.track_id, ref, stamp_s, newborn, (t.x_m, t.y_m)))
        self._watches = [
            w for w in self._watches if stamp_s - w.since_s <= cfg.identity_check_s[1] and w.track_id in by_id
        ]
        if target is None or target.coasting:
            return
        vanished = [
            (x, y)
            for i, (x, y, _) in self._standing_spots.items()
            if i != target.track_id and (i not in by_id or by_id[i].coasting)
        ]
        for w in self._watches:
            other = by_id[w.track_id]
            if stamp_s - w.since_s < cfg.identity_check_s[0] or other.coasting or other.track_id == target.track_id:
                continue
            w.evidence = w.evidence + 1 if self._swapped(target, other, w, stamp_s, vanished) else 0
            if w.evidence >= cfg.identity_updates:
                self._handovers += 1
                self._watches = []
                self._history.clear()
                self._follow(other)
                return

    def _swapped(
        self, target: Track, other: Track, watch: _Watch, stamp_s: float, vanished: Sequence[tuple[float, float]]
    ) -> bool:
        """Whether ``other`` now moves as the target did and the target's track has stopped.

        ``other`` must be nearer than the target's track to the constant-velocity prediction
        from the reference state (within ``identity_watch_radius_m``), with a velocity within
        ``identity_speed_change_mps`` of the reference (for a newborn, plus two standard
        deviations of its own velocity estimate), while the target's track has lost that velocity.
        A newborn ``other`` must take the target's motion while the target's track lost it by
        ``identity_stop_change_mps``; an ``other`` who stood there must in addition have left
        the target's track standing where they stood (the positions swapped).

        A newborn ``other`` nearer the prediction (and no farther from the reference position
        than the target could have walked, plus ``identity_watch_radius_m``) also takes over,
        whatever its velocity (the target may have stopped right then, at a seat), when the
        target's track, which was elsewhere at the reference time, now stands within
        ``identity_swap_radius_m`` of where a standing person stood whose own track has since
        vanished or coasts (``vanished``): the target's track took that person's legs, the
        classic swap at a bystander hidden behind the target.
        """
        cfg, ref = self.config, watch.reference
        dt = stamp_s - ref.stamp_s
        px, py = ref.x_m + ref.vx_mps * dt, ref.y_m + ref.vy_mps * dt
        d_other = math.hypot(other.x_m - px, other.y_m - py)
        d_target = math.hypot(target.x_m - px, target.y_m - py)
        reach = ref.speed_mps * dt + cfg.identity_watch_radius_m  # how far the target can have got
        if watch.newborn and d_other < d_target and math.hypot(other.x_m - ref.x_m, other.y_m - ref.y_m) <= reach:
            r = cfg.identity_swap_radius_m
            if target.speed_mps < cfg.still_speed_mps and any(
                math.hypot(target.x_m - x, target.y_m - y) <= r < math.hypot(ref.x_m - x, ref.y_m - y)
                for x, y in vanished
            ):
                return True
        dv_other = math.hypot(other.vx_mps - ref.vx_mps, other.vy_mps - ref.vy_mps)
        dv_target = math.hypot(target.vx_mps - ref.vx_mps, target.vy_mps - ref.vy_mps)
        # a newborn's velocity is still uncertain: allow for two standard deviations of it
        sigma = math.sqrt(max(0.0, float(other.covariance[2, 2] + other.covariance[3, 3]))) if watch.newborn else 0.0
        if not (dv_other <= cfg.identity_speed_change_mps + 2.0 * sigma and d_other < d_target):
            return False
        if dv_target <= cfg.identity_speed_change_mps or d_other > cfg.identity_watch_radius_m:
            return False
        if watch.newborn:
            return dv_target >= cfg.identity_stop_change_mps
        sx, sy = watch.other_xy_m
        return math.hypot(target.x_m - sx, target.y_m - sy) <= cfg.identity_swap_radius_m

    def _state_before(self, stamp_s: float) -> Track | None:
        """The target's measured state nearest to ``stamp_s`` in the recent history (None if empty)."""
        if not self._history:
            return None
        return min(self._history, key=lambda t: abs(t.stamp_s - stamp_s))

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
        patience = self.config.lost_after_s
        if last is not None and last.speed_mps < self.config.still_speed_mps:
            patience = max(patience, self.config.still_lost_after_s)
        lost = last is None or stamp_s - last.stamp_s > patience
        self._state = LockState.LOST if lost else LockState.COASTING

    def _standing_other(self, track: Track) -> bool:
        """Whether ``track`` is someone else, measured now, tracked for ``settled_after_s`` and standing.

        A newborn track's velocity is its prior (zero), not a measurement: it does not count.
        """
        if track.track_id == self._target_id or track.coasting:
            return False
        first = self._first_seen_s.get(track.track_id, track.stamp_s)
        settled = track.stamp_s - first >= self.config.settled_after_s
        return bool(settled and track.speed_mps < self.config.still_speed_mps)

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
