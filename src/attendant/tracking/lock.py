"""Target lock: which track is the person the robot attends, kept through crossings and occlusions.

Positions are in metres, velocities in m/s, stamps in seconds, all in the tracks' frame.
Every :meth:`TargetLock.update` applies one rule set, in this order (each rule has its
tests in ``tests/tracking/test_tracking_lock.py``):

1. **Acquire** (no target yet): the track with the id the caller asked for (``COASTING``
   if it coasts), else the nearest measured track in front of the robot, within
   ``acquire_max_distance_m`` and ``acquire_half_angle_rad`` of its heading: ``LOCKED``.
   No such track: ``NONE``.
2. **Keep**: the target's track is measured in this scan: ``LOCKED`` on it.
3. **Re-acquire** (the target's track coasts or is gone): a track takes over, ``LOCKED``
   and counted in ``reacquisitions``, if it is

   a. new: unknown to the lock when the target's track was last measured (never a
      bystander the tracker already knew);
   b. measured in this scan;
   c. within ``reacquire_radius_m + reacquire_speed_mps * t`` (at most
      ``reacquire_max_radius_m``) of the predicted position, ``t`` the time since the
      target's track was last measured;
   d. within ``reacquire_max_speed_change_mps`` of the predicted velocity (the
      prediction's velocity decays, so a target that stopped or sat down while hidden is
      found);
   e. no nearer to where a standing person stood when the target was lost than to the
      predicted position (that person's track dropped and born again; standing as in
      rule 6);
   f. unambiguous: every other candidate is at least ``reacquire_ambiguity_ratio`` times
      as far from the prediction (distances below 0.1 m count as 0.1 m).

   The prediction is the tracker's coasting track while it exists, else the last measured
   state extrapolated with its velocity decaying with time constant ``coast_velocity_time_s``.
4. **Coast**: no take-over, and the target's track was last measured at most
   ``lost_after_s`` ago, or ``still_lost_after_s`` if it was then slower than
   ``still_speed_mps`` (a seated person's legs under a bench or in the robot's near field
   can go undetected for seconds): ``COASTING``, the estimate being the prediction.
5. **Lost**: longer, or the target's track was never measured (a requested id that only
   coasted): ``LOST``, the estimate still the prediction. The lock keeps the target's id:
   rules 2 and 3 still apply.

Then the identity check, since the tracker itself can swap identities when the target
walks close past a standing person (the target's track takes the other's legs and stops,
and the target walks on as a new track or as the other's):

6. **Watch**: while the target walked, ``identity_lookback_s`` ago, at
   ``identity_min_speed_mps`` or faster, a measured track that comes within
   ``identity_watch_radius_m`` of the target's estimate and is newborn (first seen in this
   scan) or standing (someone else, followed for ``settled_after_s``, slower than
   ``still_speed_mps``; a newborn track's velocity is its prior, not a measurement) is
   watched until ``identity_check_s[1]`` after it came near (or until its track is gone),
   against the target's measured state ``identity_lookback_s`` before it came near (the
   reference). It is tested by rules 7 and 8 from ``identity_check_s[0]`` on, in every
   update in which both it and the target's track are measured.
7. **Swap, motion**: the watched track is nearer than the target's track to the
   reference's constant-velocity prediction, and within ``identity_watch_radius_m`` of it;
   its velocity is within ``identity_speed_change_mps`` of the reference's (a newborn's:
   plus two standard deviations of its velocity estimate) while the target's track's
   differs by more than that; and the target's track has lost the reference velocity by
   at least ``identity_stop_change_mps`` (a newborn watched) or is within
   ``identity_swap_radius_m`` of where the watched one stood when it came near (a
   standing one watched: the two swapped places).
8. **Swap, hidden bystander** (no motion needed): the target walks in front of someone
   hidden behind them, its track takes that person's legs and stands there (their own
   track coasts or is gone), and the target, arriving at a seat, stops as a new track. A
   newborn watched track nearer than the target's track to the reference's prediction,
   and no farther from the reference position than the target could have walked since
   (at the reference's speed) plus ``identity_watch_radius_m``, is the target when
   the target's track, slower than ``still_speed_mps``, stands within
   ``identity_swap_radius_m`` of where a standing person stood (in the last
   ``identity_check_s[1]``) whose track now coasts or is gone, a place the reference was
   not within ``identity_swap_radius_m`` of.

   Rule 7 or 8 holding for ``identity_updates`` tested updates in a row moves the lock
   to the watched track: ``LOCKED``, counted in ``reacquisitions``.
9. **No swap**: a target who stops, turns or sits keeps the lock (no other track moves on
   as the target did); so does a target who walks up to a standing person (no newborn
   nearer where the target was heading); a companion walking beside the target is never
   watched (neither newborn nor standing).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace

from attendant.types import LockState, Pose2D, Track
from attendant.validation import require_non_negative, require_positive

_XY = tuple[float, float]
"""A position ``(x_m, y_m)`` in the tracks' frame."""


@dataclass(frozen=True)
class LockConfig:
    """Parameters of :class:`TargetLock` (the rules that use them: see the module docstring)."""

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
        require_positive(
            self,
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
        )
        require_non_negative(self, "reacquire_speed_mps")
        if self.identity_updates < 1:
            raise ValueError(f"identity_updates must be >= 1, got {self.identity_updates}")
        lo, hi = self.identity_check_s
        if not 0.0 <= lo < hi:
            raise ValueError(
                f"identity_check_s must be (start, end) with 0 <= start < end, got {self.identity_check_s}"
            )
        if self.reacquire_ambiguity_ratio < 1.0:
            raise ValueError(f"reacquire_ambiguity_ratio must be >= 1, got {self.reacquire_ambiguity_ratio}")


@dataclass(frozen=True)
class _Loss:
    """What the lock knew when the target's track first went unmeasured (rules 3a and 3e).

    ``known_ids``: every track id seen before that update; ``standing_xy_m``: where the
    standing people of that update stood.
    """

    known_ids: frozenset[int]
    standing_xy_m: tuple[_XY, ...]


@dataclass
class _Watch:
    """A track that came near the target (rule 6).

    Attributes:
        track_id: the watched track; since_s: when it came near (s).
        reference: the target's measured state ``identity_lookback_s`` before that.
        newborn: it was first seen then (else it was standing).
        other_xy_m: where it was then.
        evidence: for how many tested updates in a row rule 7 or 8 has held.
    """

    track_id: int
    reference: Track
    since_s: float
    newborn: bool
    other_xy_m: _XY
    evidence: int = 0


class TargetLock:
    """Keeps one person locked as the target across the tracker's updates (rules: module docstring).

    Args:
        config: lock parameters.
        target_id: lock this track id from the start (``None``: acquire the person in front).
    """

    def __init__(self, config: LockConfig | None = None, target_id: int | None = None) -> None:
        self.config = config if config is not None else LockConfig()
        self._requested_id = target_id
        self._target_id: int | None = None
        self._state = LockState.NONE
        self._last: Track | None = None  # the target's last measured track
        self._estimate: Track | None = None
        self._loss: _Loss | None = None  # set while the target's track is unmeasured
        self._handovers = 0
        self._known_ids: set[int] = set()
        self._first_seen_s: dict[int, float] = {}  # current track ids -> first stamp (s)
        self._history: deque[Track] = deque()  # the target's recent measured tracks
        self._watches: list[_Watch] = []
        self._standing_spots: dict[int, tuple[float, float, float]] = {}  # id -> (x_m, y_m, last stamp_s)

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
        """How often the lock moved to another track (rules 3, 7 and 8)."""
        return self._handovers

    def target(self) -> Track | None:
        """The target's track, or the lock's prediction of it while it is coasting or lost."""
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
            chosen = self._acquire(tracks, robot_pose)  # rule 1
            if chosen is not None:
                self._follow(chosen)
        else:
            own = by_id.get(self._target_id)
            if own is not None and not own.coasting:
                self._follow(own)  # rule 2
            else:
                self._bridge(own, tracks, stamp_s)  # rules 3 to 5
            self._check_identity(by_id, stamp_s)  # rules 6 to 9
        self._remember_standing(tracks, stamp_s)
        self._known_ids.update(by_id)
        return self._state

    def _follow(self, track: Track) -> None:
        self._target_id = track.track_id
        self._estimate = track
        if track.coasting:
            self._state = LockState.COASTING
        else:
            self._state = LockState.LOCKED
            self._last = track
            self._loss = None

    def _standing(self, track: Track) -> bool:
        """Whether ``track`` is someone else, measured now, followed for ``settled_after_s`` and standing."""
        if track.track_id == self._target_id or track.coasting:
            return False
        first = self._first_seen_s.get(track.track_id, track.stamp_s)
        settled = track.stamp_s - first >= self.config.settled_after_s
        return bool(settled and track.speed_mps < self.config.still_speed_mps)

    def _remember_standing(self, tracks: Sequence[Track], stamp_s: float) -> None:
        """Note where standing people stand, for ``identity_check_s[1]`` after they were last seen there (rule 8)."""
        for t in tracks:
            if self._standing(t):
                self._standing_spots[t.track_id] = (t.x_m, t.y_m, stamp_s)
            elif not t.coasting:
                self._standing_spots.pop(t.track_id, None)  # measured and moving (or the target)
        horizon = self.config.identity_check_s[1]
        self._standing_spots = {i: v for i, v in self._standing_spots.items() if stamp_s - v[2] <= horizon}

    # Rule 1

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

    # Rules 3 to 5

    def _bridge(self, own: Track | None, tracks: Sequence[Track], stamp_s: float) -> None:
        """The target's track ``own`` coasts (or is ``None``, gone): re-acquire, coast or be lost."""
        if self._loss is None:
            standing = tuple((t.x_m, t.y_m) for t in tracks if self._standing(t))
            self._loss = _Loss(frozenset(self._known_ids), standing)
        predicted = own if own is not None else self._extrapolated(stamp_s)
        successor = self._successor(tracks, stamp_s, predicted, self._loss)
        if successor is not None:
            self._handovers += 1
            self._follow(successor)  # rule 3
            return
        self._estimate = predicted
        last = self._last
        patience = self.config.lost_after_s
        if last is not None and last.speed_mps < self.config.still_speed_mps:
            patience = max(patience, self.config.still_lost_after_s)
        lost = last is None or stamp_s - last.stamp_s > patience
        self._state = LockState.LOST if lost else LockState.COASTING  # rule 5 or 4

    def _extrapolated(self, stamp_s: float) -> Track | None:
        """The last measured target state extrapolated to ``stamp_s`` (velocity decaying), flagged coasting."""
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

    def _successor(self, tracks: Sequence[Track], stamp_s: float, predicted: Track | None, loss: _Loss) -> Track | None:
        """The track that takes over from the lost target by rule 3, if any."""
        cfg = self.config
        last = self._last
        if predicted is None or last is None:
            return None
        elapsed = max(0.0, stamp_s - last.stamp_s)
        radius = min(cfg.reacquire_max_radius_m, cfg.reacquire_radius_m + cfg.reacquire_speed_mps * elapsed)
        candidates: list[tuple[float, Track]] = []
        for t in tracks:
            if t.track_id in loss.known_ids or t.coasting:  # 3a, 3b
                continue
            d = math.hypot(t.x_m - predicted.x_m, t.y_m - predicted.y_m)
            dv = math.hypot(t.vx_mps - predicted.vx_mps, t.vy_mps - predicted.vy_mps)
            if any(math.hypot(t.x_m - x, t.y_m - y) < d for x, y in loss.standing_xy_m):  # 3e
                continue
            if d <= radius and dv <= cfg.reacquire_max_speed_change_mps:  # 3c, 3d
                candidates.append((d, t))
        if not candidates:
            return None
        candidates.sort(key=lambda c: c[0])
        if len(candidates) > 1 and candidates[1][0] < cfg.reacquire_ambiguity_ratio * max(candidates[0][0], 0.1):
            return None  # 3f
        return candidates[0][1]

    # Rules 6 to 9

    def _check_identity(self, by_id: dict[int, Track], stamp_s: float) -> None:
        """Watch tracks that come near the target; move the lock when the tracker swapped identities."""
        cfg = self.config
        target = by_id.get(self._target_id) if self._target_id is not None else None
        if target is not None and not target.coasting:
            self._history.append(target)
        while self._history and stamp_s - self._history[0].stamp_s > cfg.identity_lookback_s + cfg.identity_check_s[1]:
            self._history.popleft()
        self._watch_newcomers(by_id, stamp_s)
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

    def _watch_newcomers(self, by_id: dict[int, Track], stamp_s: float) -> None:
        """Rule 6: start watching newborn or standing tracks near the target while it walked."""
        cfg = self.config
        here = self._estimate
        if here is None:
            return
        watched = {w.track_id for w in self._watches}
        newcomers = [
            t
            for t in by_id.values()
            if t.track_id != self._target_id
            and t.track_id not in watched
            and not t.coasting
            and not math.hypot(t.x_m - here.x_m, t.y_m - here.y_m) > cfg.identity_watch_radius_m
            and (t.track_id not in self._known_ids or self._standing(t))
        ]
        if not newcomers:
            return
        reference = self._state_before(stamp_s - cfg.identity_lookback_s)
        if reference is None or not reference.speed_mps >= cfg.identity_min_speed_mps:
            return
        for t in newcomers:
            newborn = t.track_id not in self._known_ids
            self._watches.append(_Watch(t.track_id, reference, stamp_s, newborn, (t.x_m, t.y_m)))

    def _state_before(self, stamp_s: float) -> Track | None:
        """The target's measured state nearest to ``stamp_s`` in the recent history (``None`` if empty)."""
        if not self._history:
            return None
        return min(self._history, key=lambda t: abs(t.stamp_s - stamp_s))

    def _swapped(self, target: Track, other: Track, watch: _Watch, stamp_s: float, vanished: Sequence[_XY]) -> bool:
        """Whether rule 7 or rule 8 holds for the watched track ``other`` against the target's track ``target``.

        ``vanished``: where standing people stood whose tracks now coast or are gone.
        """
        cfg, ref = self.config, watch.reference
        dt = stamp_s - ref.stamp_s
        px, py = ref.x_m + ref.vx_mps * dt, ref.y_m + ref.vy_mps * dt  # the reference's constant-velocity prediction
        d_other = math.hypot(other.x_m - px, other.y_m - py)
        d_target = math.hypot(target.x_m - px, target.y_m - py)
        if not d_other < d_target:
            return False
        # Rule 8: the target's track stands where a hidden bystander stood.
        reach = ref.speed_mps * dt + cfg.identity_watch_radius_m  # how far the target can have got
        if watch.newborn and math.hypot(other.x_m - ref.x_m, other.y_m - ref.y_m) <= reach:
            r = cfg.identity_swap_radius_m
            if target.speed_mps < cfg.still_speed_mps and any(
                math.hypot(target.x_m - x, target.y_m - y) <= r < math.hypot(ref.x_m - x, ref.y_m - y)
                for x, y in vanished
            ):
                return True
        # Rule 7: the other moves on as the target did, the target's track lost that velocity.
        dv_other = math.hypot(other.vx_mps - ref.vx_mps, other.vy_mps - ref.vy_mps)
        dv_target = math.hypot(target.vx_mps - ref.vx_mps, target.vy_mps - ref.vy_mps)
        # a newborn's velocity is still uncertain: allow for two standard deviations of it
        sigma = math.sqrt(max(0.0, float(other.covariance[2, 2] + other.covariance[3, 3]))) if watch.newborn else 0.0
        if not dv_other <= cfg.identity_speed_change_mps + 2.0 * sigma:
            return False
        if dv_target <= cfg.identity_speed_change_mps or d_other > cfg.identity_watch_radius_m:
            return False
        if watch.newborn:
            return dv_target >= cfg.identity_stop_change_mps
        sx, sy = watch.other_xy_m
        return math.hypot(target.x_m - sx, target.y_m - sy) <= cfg.identity_swap_radius_m
