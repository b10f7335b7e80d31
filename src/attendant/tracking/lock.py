"""Target lock: which track is the person the robot attends, kept through crossings and occlusions.

Positions are in metres, velocities in m/s, stamps in seconds, all in the tracks' frame.
Every :meth:`TargetLock.update` applies one rule set, in this order (each rule has its
tests in ``tests/tracking/test_tracking_lock.py``):

1. **Acquire** (no target yet): the track with the id the caller asked for (``COASTING``
   if it coasts), else the nearest measured track in front of the robot, within
   ``acquire_max_distance_m`` and ``acquire_half_angle_rad`` of its heading (the *cone*):
   ``LOCKED``. Before the first lock ever, when no one is in the cone (a robot whose stack
   came up after the person had walked on), the nearest measured track within
   ``first_acquire_max_distance_m`` and ``first_acquire_half_angle_rad`` that *walks away*
   (followed for ``settled_after_s``, at ``first_acquire_min_speed_mps`` or faster, its
   velocity pointing away from the robot: someone walking towards or past the robot is a
   passer-by, not the person it was started for) is acquired instead. No such track:
   ``NONE``. :attr:`TargetLock.acquired_by` says which rule acquired, and the acquisition
   is logged (logger ``attendant.lock``).
2. **Keep**: the target's track is measured in this scan: ``LOCKED`` on it, unless it went
   unmeasured for ``resume_check_after_s`` or longer and now fails rule 3g or 3h (the
   tracker gave it the legs of someone who hid the target): the lock then disowns it (it is
   someone else from now on) and goes on by rules 3 to 5.
3. **Re-acquire** (the target's track coasts or is gone): a track takes over, ``LOCKED``
   and counted in ``reacquisitions``, if it is

   a. new: unknown to the lock when the target's track was last measured (never a
      bystander the tracker already knew);
   b. measured in this scan;
   c. within ``reacquire_radius_m + reacquire_speed_mps * t`` (at most
      ``reacquire_max_radius_m``) of the target's position predicted *for that track*,
      ``t`` the time since the target's track was last measured: from the last measured
      state, between where the target would be had they stopped (the velocity decaying
      with time constant ``coast_velocity_time_s``) and had they walked on at the same
      velocity, in proportion to the track's own speed along that velocity (a track still
      walking as the target did is looked for where the target would have walked to; one
      standing, where they would have stopped);
   d. within ``reacquire_max_speed_change_mps`` of the velocity predicted for it the same
      way (so a target that stopped or sat down while hidden is found, and one that walked
      on too); and, when the target last walked (``still_speed_mps`` or faster), moving
      across that direction at most at ``reacquire_max_lateral_mps`` and not back against
      it faster than ``still_speed_mps`` (people leaving through a side door, or walking
      back past the robot, are not the target walking on or standing);
   e. no nearer to where a standing person stood when the target was lost than to the
      predicted position (that person's track dropped and born again; standing as in
      rule 6);
   f. unambiguous: every other candidate is at least ``reacquire_ambiguity_ratio`` times
      as far from the prediction (distances below 0.1 m count as 0.1 m);
   g. no nearer to where someone else would be, predicted the same way from their last
      measured state, than to the target's prediction, for everyone whose track has not been
      measured since (for up to ``reacquire_other_memory_s``): the people who hid the target
      are near it, and their tracks drop and are born again too;
   h. not in the way: not nearer to the robot, by ``reacquire_shadow_margin_m`` or more, than
      the target's prediction while within ``reacquire_shadow_width_m`` of the line of sight
      from the robot to it. Whoever stands there hides the target (had the target been there,
      they would have been seen); with ``robot_pose`` unknown the robot is at the origin.

   The target's last measured state is the one these predictions start from; when the
   lock has just moved to a newborn track (followed for less than ``settled_after_s``),
   its velocity is still the tracker's prior (at rest), so the state keeps the velocity
   the target was last measured with until the new track's own has settled.

   The candidates are matched against the prediction made for each of them (3c); the
   lock's estimate while no one takes over (rules 4 and 5) is the tracker's coasting track
   while it exists, else the last measured state extrapolated with its velocity decaying
   with time constant ``coast_velocity_time_s``.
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
   differs by more than that; and the target's track has lost the reference's walk, its
   speed along the reference's direction at least ``identity_stop_change_mps`` below the
   reference's speed (a newborn watched; a target's track speeding up, as when the
   reference was taken while they set off, has lost nothing), or is within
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

What the lock reports after each update: :attr:`TargetLock.state` is ``LOCKED`` only when
the target's track was measured in that update (a detection was associated with it), so
:attr:`TargetLock.measured` (``state is LOCKED``) turns False, and the state ``COASTING``,
in the first update without a measurement of the target; :attr:`TargetLock.unseen_s` says
for how long (s) the target has gone unmeasured (0 while ``LOCKED``), and ``LOST`` follows
after ``lost_after_s``.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace

from attendant.types import LockState, Pose2D, Track
from attendant.validation import require_non_negative, require_positive

LOG = logging.getLogger("attendant.lock")

_XY = tuple[float, float]
"""A position ``(x_m, y_m)`` in the tracks' frame."""

ACQUIRED_BY = ("requested", "cone", "walking_away")
"""What :attr:`TargetLock.acquired_by` can say: the id asked for, the person in the cone, or
(before the first lock, no one in the cone) the nearest person walking away in front (rule 1)."""


@dataclass(frozen=True)
class LockConfig:
    """Parameters of :class:`TargetLock` (the rules that use them: see the module docstring)."""

    acquire_max_distance_m: float = 3.0
    acquire_half_angle_rad: float = math.radians(35.0)
    first_acquire_max_distance_m: float = 6.0
    first_acquire_half_angle_rad: float = math.radians(90.0)
    first_acquire_min_speed_mps: float = 0.5
    lost_after_s: float = 2.5
    still_lost_after_s: float = 60.0
    settled_after_s: float = 0.5
    coast_velocity_time_s: float = 1.0
    reacquire_radius_m: float = 0.6
    reacquire_speed_mps: float = 0.8
    reacquire_max_radius_m: float = 3.0
    reacquire_max_speed_change_mps: float = 1.2
    reacquire_ambiguity_ratio: float = 1.5
    reacquire_max_lateral_mps: float = 0.5
    reacquire_other_memory_s: float = 3.0
    reacquire_shadow_margin_m: float = 0.5
    reacquire_shadow_width_m: float = 0.6
    resume_check_after_s: float = 0.5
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
        if not self.first_acquire_half_angle_rad <= math.pi / 2.0:
            raise ValueError(
                f"first_acquire_half_angle_rad must be at most pi/2 (in front), got {self.first_acquire_half_angle_rad}"
            )
        require_positive(
            self,
            "acquire_max_distance_m",
            "acquire_half_angle_rad",
            "first_acquire_max_distance_m",
            "first_acquire_half_angle_rad",
            "first_acquire_min_speed_mps",
            "lost_after_s",
            "still_lost_after_s",
            "settled_after_s",
            "coast_velocity_time_s",
            "reacquire_radius_m",
            "reacquire_max_radius_m",
            "reacquire_max_speed_change_mps",
            "reacquire_max_lateral_mps",
            "reacquire_other_memory_s",
            "reacquire_shadow_margin_m",
            "reacquire_shadow_width_m",
            "resume_check_after_s",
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


def predicted_for(last: Track, track: Track, stamp_s: float, tau_s: float) -> tuple[float, float, float, float]:
    """Where the person last measured as ``last`` would be at ``stamp_s`` if they are ``track`` (rule 3c).

    Between the stopping prediction (velocity decaying with time constant ``tau_s``) and
    walking on at ``last``'s velocity, in proportion ``r`` to ``track``'s speed along that
    velocity over ``last``'s speed (clipped to [0, 1]); the velocity predicted is ``last``'s
    scaled by the larger of ``r`` and the decay. Returns ``(x_m, y_m, vx_mps, vy_mps)``.
    """
    dt = max(0.0, stamp_s - last.stamp_s)
    decay = math.exp(-dt / tau_s)
    speed = last.speed_mps
    r = 0.0
    if speed > 1e-6:
        r = min(1.0, max(0.0, (track.vx_mps * last.vx_mps + track.vy_mps * last.vy_mps) / (speed * speed)))
    travel = tau_s * (1.0 - decay) + r * (dt - tau_s * (1.0 - decay))
    scale = max(r, decay)
    return (
        last.x_m + last.vx_mps * travel,
        last.y_m + last.vy_mps * travel,
        last.vx_mps * scale,
        last.vy_mps * scale,
    )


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
        self._acquired_by: str | None = None
        self._last: Track | None = None  # the target's last measured track
        self._estimate: Track | None = None
        self._loss: _Loss | None = None  # set while the target's track is unmeasured
        self._handovers = 0
        self._known_ids: set[int] = set()
        self._first_seen_s: dict[int, float] = {}  # current track ids -> first stamp (s)
        self._history: deque[Track] = deque()  # the target's recent measured tracks
        self._watches: list[_Watch] = []
        self._standing_spots: dict[int, tuple[float, float, float]] = {}  # id -> (x_m, y_m, last stamp_s)
        self._others: dict[int, Track] = {}  # everyone else's last measured track (rule 3g)
        self._disowned: set[int] = set()  # tracks the lock found on someone else (rule 2)
        self._robot_xy: _XY = (0.0, 0.0)  # the robot's position in this update (rule 3h)
        self._stamp_s: float | None = None  # the last update's stamp (s)
        self._carried = False  # the last measured state carries an earlier track's velocity (rule 3)

    @property
    def target_id(self) -> int | None:
        """Track id of the target (``None`` before acquisition)."""
        return self._target_id

    @property
    def acquired_by(self) -> str | None:
        """Which part of rule 1 acquired the target (one of :data:`ACQUIRED_BY`; ``None`` before)."""
        return self._acquired_by

    @property
    def state(self) -> LockState:
        """The lock state after the last update."""
        return self._state

    @property
    def reacquisitions(self) -> int:
        """How often the lock moved to another track (rules 3, 7 and 8)."""
        return self._handovers

    @property
    def measured(self) -> bool:
        """Whether the last update measured the target (state ``LOCKED``): False while ``COASTING`` or ``LOST``.

        It turns False in the first update whose tracks do not measure the target (the
        tracker's update rate: 10 Hz in the closed loop), so at most one update period
        after the first scan in which the target was not detected.
        """
        return self._state is LockState.LOCKED

    @property
    def unseen_s(self) -> float | None:
        """Time (s) from the target's last measurement to the last update: 0 while ``LOCKED``.

        ``None`` before the first lock, or while no track of the target was ever measured
        (a requested id that only coasted). Grows by the update period every update the
        target goes unmeasured (``COASTING``, then ``LOST`` after ``lost_after_s``).
        """
        if self._stamp_s is None or self._last is None:
            return None
        return 0.0 if self._state is LockState.LOCKED else max(0.0, self._stamp_s - self._last.stamp_s)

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
        self._stamp_s = stamp_s
        self._first_seen_s = {i: self._first_seen_s.get(i, stamp_s) for i in by_id}
        self._robot_xy = (robot_pose.x_m, robot_pose.y_m) if robot_pose is not None else (0.0, 0.0)
        if self._target_id is None:
            chosen = self._acquire(tracks, robot_pose, stamp_s)  # rule 1
            if chosen is not None:
                self._follow(chosen)
                self._log_acquired(chosen, robot_pose)
        else:
            own = self._own(by_id)
            if own is not None and not own.coasting and self._resumes(own, by_id, stamp_s):
                self._follow(own)  # rule 2
            else:
                self._bridge(self._own(by_id), tracks, stamp_s)  # rules 3 to 5
            self._check_identity(by_id, stamp_s)  # rules 6 to 9
        self._remember_standing(tracks, stamp_s)
        self._remember_others(tracks, stamp_s)
        self._known_ids.update(by_id)
        return self._state

    def _own(self, by_id: dict[int, Track]) -> Track | None:
        """The target's track in this update (``None``: gone, or disowned by rule 2)."""
        if self._target_id is None or self._target_id in self._disowned:
            return None
        return by_id.get(self._target_id)

    def _resumes(self, own: Track, by_id: dict[int, Track], stamp_s: float) -> bool:
        """Rule 2: whether the target's measured track ``own`` is still the target (else it is disowned)."""
        last = self._last
        if self._loss is None or last is None or stamp_s - last.stamp_s < self.config.resume_check_after_s:
            return True
        px, py, _, _ = predicted_for(last, own, stamp_s, self.config.coast_velocity_time_s)
        if self._explained_by_other(own, stamp_s, by_id) or self._in_the_way(own, (px, py)):
            self._disowned.add(own.track_id)
            LOG.info("track %d is measured again where someone else would be: the lock disowns it", own.track_id)
            return False
        return True

    def _follow(self, track: Track) -> None:
        self._target_id = track.track_id
        self._estimate = track
        if track.coasting:
            self._state = LockState.COASTING
        else:
            self._state = LockState.LOCKED
            self._last = self._with_walk(track)
            self._loss = None

    def _with_walk(self, track: Track) -> Track:
        """``track`` as the target's last measured state: a newborn keeps the velocity the target had (rule 3).

        A track followed for less than ``settled_after_s`` has its prior for a velocity (it starts
        at rest), not a measurement: taken over from the target's earlier track, it would say the
        target stood still. Until it is settled, the target's last measured velocity goes on.
        """
        prev = self._last
        settled = track.stamp_s - self._first_seen_s.get(track.track_id, track.stamp_s) >= self.config.settled_after_s
        if prev is None or settled or (prev.track_id == track.track_id and not self._carried):
            self._carried = False  # the track's own velocity (the first lock's young track: nothing to carry)
            return track
        self._carried = True
        return replace(track, vx_mps=prev.vx_mps, vy_mps=prev.vy_mps)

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

    def _remember_others(self, tracks: Sequence[Track], stamp_s: float) -> None:
        """Keep everyone else's last measured track for ``reacquire_other_memory_s`` (rule 3g)."""
        for t in tracks:
            if not t.coasting and (t.track_id != self._target_id or t.track_id in self._disowned):
                self._others[t.track_id] = t
        if self._target_id is not None and self._target_id not in self._disowned:
            self._others.pop(self._target_id, None)  # a track that took over is the target, not someone else
        horizon = self.config.reacquire_other_memory_s
        self._others = {i: t for i, t in self._others.items() if stamp_s - t.stamp_s <= horizon}

    # Rule 1

    def _acquire(self, tracks: Sequence[Track], robot_pose: Pose2D | None, stamp_s: float) -> Track | None:
        cfg = self.config
        if self._requested_id is not None:
            requested = next((t for t in tracks if t.track_id == self._requested_id), None)
            self._acquired_by = "requested" if requested is not None else None
            return requested
        to_robot = robot_pose.inverse() if robot_pose is not None else Pose2D(0.0, 0.0, 0.0)
        cone: list[tuple[float, Track]] = []
        walking: list[tuple[float, Track]] = []
        for t in tracks:
            if t.coasting:
                continue
            local = to_robot.compose(Pose2D(t.x_m, t.y_m))
            d = math.hypot(local.x_m, local.y_m)
            if local.x_m <= 0.0:
                continue
            bearing = abs(math.atan2(local.y_m, local.x_m))
            if d <= cfg.acquire_max_distance_m and bearing <= cfg.acquire_half_angle_rad:
                cone.append((d, t))
            elif (
                d <= cfg.first_acquire_max_distance_m
                and bearing <= cfg.first_acquire_half_angle_rad
                and self._walks_away(t, robot_pose, stamp_s)
            ):
                walking.append((d, t))
        if cone:
            self._acquired_by = "cone"
            return min(cone, key=lambda c: c[0])[1]
        if walking:
            self._acquired_by = "walking_away"
            return min(walking, key=lambda c: c[0])[1]
        return None

    def _walks_away(self, track: Track, robot_pose: Pose2D | None, stamp_s: float) -> bool:
        """Whether ``track`` walks away from the robot at ``robot_pose`` (``None``: the origin) (rule 1)."""
        cfg = self.config
        if stamp_s - self._first_seen_s.get(track.track_id, stamp_s) < cfg.settled_after_s:
            return False  # a newborn's velocity is its prior, not a measurement
        if not track.speed_mps >= cfg.first_acquire_min_speed_mps:
            return False
        rx, ry = (robot_pose.x_m, robot_pose.y_m) if robot_pose is not None else (0.0, 0.0)
        away = track.vx_mps * (track.x_m - rx) + track.vy_mps * (track.y_m - ry)  # velocity . offset from the robot
        return away > 0.0

    def _log_acquired(self, track: Track, robot_pose: Pose2D | None) -> None:
        to_robot = robot_pose.inverse() if robot_pose is not None else Pose2D(0.0, 0.0, 0.0)
        local = to_robot.compose(Pose2D(track.x_m, track.y_m))
        LOG.info(
            "target acquired (%s): track %d at %.1f m, %.0f deg from the robot's heading, walking %.1f m/s",
            self._acquired_by,
            track.track_id,
            math.hypot(local.x_m, local.y_m),
            math.degrees(math.atan2(local.y_m, local.x_m)),
            track.speed_mps,
        )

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
        by_id = {t.track_id: t for t in tracks}
        candidates: list[tuple[float, Track]] = []
        for t in tracks:
            if t.track_id in loss.known_ids or t.coasting:  # 3a, 3b
                continue
            px, py, pvx, pvy = predicted_for(last, t, stamp_s, cfg.coast_velocity_time_s)
            d = math.hypot(t.x_m - px, t.y_m - py)
            dv = math.hypot(t.vx_mps - pvx, t.vy_mps - pvy)
            if any(math.hypot(t.x_m - x, t.y_m - y) < d for x, y in loss.standing_xy_m):  # 3e
                continue
            if not (d <= radius and dv <= cfg.reacquire_max_speed_change_mps) or self._turned_off(
                t
            ):  # 3c, 3d (NaN: no)
                continue
            if not self._explained_by_other(t, stamp_s, by_id) and not self._in_the_way(t, (px, py)):  # 3g, 3h
                candidates.append((d, t))
        if not candidates:
            return None
        candidates.sort(key=lambda c: c[0])
        if len(candidates) > 1 and candidates[1][0] < cfg.reacquire_ambiguity_ratio * max(candidates[0][0], 0.1):
            return None  # 3f
        return candidates[0][1]

    def _turned_off(self, track: Track) -> bool:
        """Rule 3d: ``track`` moves across, or back against, the direction the target last walked in."""
        cfg, last = self.config, self._last
        if last is None or last.speed_mps < cfg.still_speed_mps:
            return False
        ux, uy = last.vx_mps / last.speed_mps, last.vy_mps / last.speed_mps
        along = track.vx_mps * ux + track.vy_mps * uy
        across = abs(track.vy_mps * ux - track.vx_mps * uy)
        return not (across <= cfg.reacquire_max_lateral_mps and along >= -cfg.still_speed_mps)  # NaN: turned off

    def _in_the_way(self, track: Track, predicted_xy: _XY) -> bool:
        """Rule 3h: ``track`` stands between the robot and the target's predicted position ``predicted_xy``."""
        cfg = self.config
        rx, ry = self._robot_xy
        ux, uy = predicted_xy[0] - rx, predicted_xy[1] - ry
        reach = math.hypot(ux, uy)
        if reach < 1e-6:
            return False
        ux, uy = ux / reach, uy / reach
        along = (track.x_m - rx) * ux + (track.y_m - ry) * uy
        across = abs(-(track.x_m - rx) * uy + (track.y_m - ry) * ux)
        return bool(0.0 < along <= reach - cfg.reacquire_shadow_margin_m and across <= cfg.reacquire_shadow_width_m)

    def _explained_by_other(self, track: Track, stamp_s: float, by_id: dict[int, Track]) -> bool:
        """Rule 3g: ``track`` is nearer to where someone unmeasured since would be than to where the target would be."""
        last = self._last
        if last is None:
            return False
        tau = self.config.coast_velocity_time_s
        px, py, _, _ = predicted_for(last, track, stamp_s, tau)
        d_target = math.hypot(track.x_m - px, track.y_m - py)
        for other_id, other in self._others.items():
            now = by_id.get(other_id)
            if other_id == track.track_id or (now is not None and not now.coasting):
                continue  # that person is the track itself, or measured elsewhere now
            ox, oy, _, _ = predicted_for(other, track, stamp_s, tau)
            if math.hypot(track.x_m - ox, track.y_m - oy) < d_target:
                return True
        return False

    # Rules 6 to 9

    def _check_identity(self, by_id: dict[int, Track], stamp_s: float) -> None:
        """Watch tracks that come near the target; move the lock when the tracker swapped identities."""
        cfg = self.config
        target = self._own(by_id)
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
        if watch.newborn:  # the target's track lost the reference's walk: slower along it (not faster) by that much
            along = (target.vx_mps * ref.vx_mps + target.vy_mps * ref.vy_mps) / max(ref.speed_mps, 1e-6)
            return ref.speed_mps - along >= cfg.identity_stop_change_mps
        sx, sy = watch.other_xy_m
        return math.hypot(target.x_m - sx, target.y_m - sy) <= cfg.identity_swap_radius_m
