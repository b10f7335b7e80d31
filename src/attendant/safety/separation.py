"""Speed and separation monitoring: the robot can always stop before it reaches a person.

For each tracked person at distance ``d`` (centre to centre) along the unit vector ``u``
from the robot, the robot's speed towards them is limited to

    v_max = sqrt(h^2 + 2 * a_robot * R) - h,   R = max(0, d - d_min + s_h^2 / (2 * a_human))

where ``a_robot`` is the robot's braking deceleration, ``d_min`` the separation that must
remain when both have stopped, ``s_h`` the person's speed away from the robot (a walking
person cannot stop instantly either; ``a_human`` is how hard they can; a track the tracker is
only predicting, unseen, gets no such credit: it may have stopped), and ``h`` their speed
towards it (all of their speed while they turn: the lagging velocity does not tell where the
turn takes them), which they keep up while the robot brakes. Any excess
of the commanded velocity along ``u`` is removed; motion sideways or away is untouched.
This is the separation rule of ISO/TS 15066 in its simplest form, applied every frame after
the trajectory controller, so a planner that lags behind a person who stops short never
drives the robot into them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from attendant.types import FloatArray, Pose2D, Track, Twist2D
from attendant.validation import require_positive


@dataclass(frozen=True)
class SeparationConfig:
    """Braking and separation parameters (m/s^2, m).

    Attributes:
        robot_brake_mps2: deceleration the robot can be counted on for (80 % of the base's 2.0 m/s^2 braking limit).
        human_brake_mps2: deceleration a walking person stops with.
        min_separation_m: centre distance to a standing or walking person that must remain
            (robot radius 0.3 m plus the reach of a walker's legs, 0.35 m, plus 0.1 m).
        seated_separation_m: the same for a seated target, whose tracked position is
            between their legs (lets the robot reach the 0.5 m waiting position).
        still_speed_mps, still_time_s: a target recognised as seated counts as seated (for
            ``seated_separation_m``) only once slower than ``still_speed_mps`` (m/s) for
            ``still_time_s`` (s): while they turn, shuffle back and lower themselves, their legs
            still move and the full separation holds.
        seated_release_speed_mps: once counted as seated, the target stays so while recognised
            as seated and slower than this (m/s): a blip of the seated legs' tracked speed must
            not push the robot off its waiting position (see :class:`SeatedTimer`).
        seated_release_s: and is released only once that fast for this long in a row (s): one
            blip of the seated legs' track (a single fast update) released the target for 1.5 s,
            and the robot backed off its waiting position and came back. A rise seen at the
            torso, or leaving Sitting, releases at once.
        retreat_gain_per_s: how fast the robot backs off per metre of lost separation (1/s).
        retreat_max_mps: the fastest it backs off (m/s).
        retreat_lookahead_s: how far ahead a person's approach is extrapolated (s).
        hold_m: the distance (centre to centre) the robot never closes below by its own motion
            towards a person in ``hold_ids`` of :func:`limit_closing_speed` who is not walking
            away from it (the paper's hold rule for the target, 1.0 m, made a safety rule).
        walking_away_mps: a person moving away from the robot at least this fast is walking away (m/s).
        turning_rad: a walker whose tracked body yaw is this far from the direction of their
            tracked velocity is turning (rad): the velocity lags a turn by a few tenths of a
            second while the torso's orientation follows it (in a U-turn the body faces
            sideways while the velocity still points on), so no credit is given for their
            walking away, and the target's ``hold_m`` holds.
        turning_min_speed_mps: only walkers at least this fast can be turning (m/s): a standing
            person's velocity direction is noise.
        obstacle_gap_m: the gap to any scan point (wall, furniture) the robot's footprint can
            always stop short of (m).
        obstacle_window_m: blocked map and seat cells this close (in x and y) are checked
            beside the scan points (m).
    """

    robot_brake_mps2: float = 1.6
    human_brake_mps2: float = 3.0
    min_separation_m: float = 0.75
    seated_separation_m: float = 0.42
    still_speed_mps: float = 0.15
    still_time_s: float = 1.5
    seated_release_speed_mps: float = 0.3
    seated_release_s: float = 0.3
    retreat_gain_per_s: float = 2.0
    retreat_max_mps: float = 0.8
    retreat_lookahead_s: float = 0.6
    hold_m: float = 1.0
    walking_away_mps: float = 0.2
    turning_rad: float = math.radians(20.0)
    turning_min_speed_mps: float = 0.3
    obstacle_gap_m: float = 0.05
    obstacle_window_m: float = 0.8

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))
        if self.seated_release_speed_mps < self.still_speed_mps:
            raise ValueError(
                f"seated_release_speed_mps ({self.seated_release_speed_mps}) must be at least "
                f"still_speed_mps ({self.still_speed_mps})"
            )


class SeatedTimer:
    """Whether the target counts as seated for the separation rule, with hysteresis.

    Seated once recognised as sitting and slower than ``still_speed_mps`` for ``still_time_s``,
    unless the torso says otherwise (``torso_seated`` False: over the feet, standing); then
    seated until the recognised state leaves Sitting or the tracked speed reaches
    ``seated_release_speed_mps`` (a seated person's tracked legs jitter; one who stands up
    and steps off moves faster). A non-finite speed changes nothing.
    """

    def __init__(self, cfg: SeparationConfig) -> None:
        self.cfg = cfg
        self._still_since_s: float | None = None
        self._fast_since_s: float | None = None  # since when a seated target has been fast
        self._seated_now = False

    def update(self, stamp_s: float, speed_mps: float, sitting: bool, torso_seated: bool | None = None) -> bool:
        """Advance to ``stamp_s`` (s) with the target's tracked speed (m/s); whether it counts as seated.

        ``torso_seated``: the torso's verdict (None: none); False holds off counting as seated, but
        not the still time, so a torso that settles after it counts at once.
        """
        cfg = self.cfg
        limit = cfg.seated_release_speed_mps if self._seated_now else cfg.still_speed_mps
        fast = speed_mps >= limit
        if fast and self._seated_now and sitting:
            # seated: released only by a speed that lasts seated_release_s (a blip is no step)
            if self._fast_since_s is None:
                self._fast_since_s = stamp_s
            fast = stamp_s - self._fast_since_s >= cfg.seated_release_s - 1e-9
        else:
            self._fast_since_s = None
        if not sitting or fast:
            self._still_since_s = None
            self._fast_since_s = None
        elif self._still_since_s is None:
            self._still_since_s = stamp_s
        still = self._still_since_s is not None and stamp_s - self._still_since_s >= cfg.still_time_s
        self._seated_now = still and (self._seated_now or torso_seated is not False)
        return self._seated_now


def body_turned(vx_mps: float, vy_mps: float, yaw_rad: float, turning_rad: float, min_speed_mps: float) -> bool:
    """Whether a walker (``min_speed_mps`` or faster) has their body yaw more than ``turning_rad`` off their velocity.

    Velocity in m/s and yaw in rad (map frame); false when either is not finite.
    """
    speed = math.hypot(vx_mps, vy_mps)
    if not (math.isfinite(speed) and math.isfinite(yaw_rad)) or speed < min_speed_mps:
        return False
    return abs(math.remainder(yaw_rad - math.atan2(vy_mps, vx_mps), 2.0 * math.pi)) > turning_rad


def turning(person: Track, cfg: SeparationConfig) -> bool:
    """Whether ``person`` is turning: :func:`body_turned` with ``turning_rad`` and ``turning_min_speed_mps``."""
    return body_turned(person.vx_mps, person.vy_mps, person.yaw_rad, cfg.turning_rad, cfg.turning_min_speed_mps)


def limit_closing_speed(
    cmd: Twist2D,
    pose: Pose2D,
    people: Sequence[Track],
    cfg: SeparationConfig,
    seated_ids: frozenset[int] = frozenset(),
    hold_ids: frozenset[int] = frozenset(),
) -> tuple[Twist2D, bool]:
    """``cmd`` (base frame) with its speed towards each person limited; and whether it was cut.

    With ``d`` a person's distance, ``u`` the direction to them, ``w`` their speed away from
    the robot (their tracked velocity along ``u``; 0 for a coasting track or one that is
    :func:`turning`), ``h`` their speed towards it (the same velocity against ``u``; their whole
    speed when they are turning, 0 for a coasting track), ``a_r`` / ``a_h`` the robot's and a
    person's braking and ``R = max(0, d - d_min + w^2 / (2 a_h))``, the robot's speed towards
    them is at most ``sqrt(h^2 + 2 a_r R) - h``: braking from it, the robot stops ``d_min`` short
    of where they could stop even while they keep coming at it (ISO/TS 15066's separation with the
    person's own approach in it). ``d_min`` is ``seated_separation_m`` for
    people in ``seated_ids``, ``hold_m`` for people in ``hold_ids`` who are not walking away,
    else ``min_separation_m``.
    """
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    vx = c * cmd.vx_mps - s * cmd.vy_mps
    vy = s * cmd.vx_mps + c * cmd.vy_mps
    cut = False
    for person in people:
        dx, dy = person.x_m - pose.x_m, person.y_m - pose.y_m
        d = math.hypot(dx, dy)
        if not math.isfinite(d) or d < 1e-6:
            continue
        ux, uy = dx / d, dy / d
        closing = vx * ux + vy * uy
        if closing <= 0.0:
            continue
        # a coasting track's velocity is a guess: no credit for a walker moving on
        measured = not person.coasting and math.isfinite(person.vx_mps + person.vy_mps)
        # ... nor for one who turns: their velocity still points where they no longer go
        credited = measured and not turning(person, cfg)
        along = person.vx_mps * ux + person.vy_mps * uy if measured else 0.0
        away = max(0.0, along) if credited else 0.0
        # how fast they may come at the robot while it brakes: their speed towards it, or, for one
        # who turns, their whole speed (the turn may bring them straight at it; the lagging
        # velocity does not say)
        approach = (math.hypot(person.vx_mps, person.vy_mps) if not credited else max(0.0, -along)) if measured else 0.0
        d_min = cfg.seated_separation_m if person.track_id in seated_ids else cfg.min_separation_m
        if person.track_id in hold_ids and person.track_id not in seated_ids and away < cfg.walking_away_mps:
            d_min = max(d_min, cfg.hold_m)
        room = max(0.0, d - d_min + away**2 / (2.0 * cfg.human_brake_mps2))
        # braking from v takes v / a_r, in which they close approach * v / a_r more:
        # v^2 / (2 a_r) + approach v / a_r <= room
        allowed = math.sqrt(approach**2 + 2.0 * cfg.robot_brake_mps2 * room) - approach
        if closing > allowed:
            vx -= (closing - allowed) * ux
            vy -= (closing - allowed) * uy
            cut = True
    if not cut:
        return cmd, False
    return Twist2D(c * vx + s * vy, -s * vx + c * vy, cmd.wz_radps), True


def walking_away(pose: Pose2D, person: Track, cfg: SeparationConfig) -> bool:
    """Whether ``person`` walks away from the robot at ``pose`` at ``walking_away_mps`` or faster (measured, not turning)."""
    dx, dy = person.x_m - pose.x_m, person.y_m - pose.y_m
    d = math.hypot(dx, dy)
    if person.coasting or not math.isfinite(d + person.vx_mps + person.vy_mps) or d < 1e-6 or turning(person, cfg):
        return False
    return (person.vx_mps * dx + person.vy_mps * dy) / d >= cfg.walking_away_mps


def retreat_velocity(
    pose: Pose2D,
    people: Sequence[Track],
    cfg: SeparationConfig,
    seated_ids: frozenset[int] = frozenset(),
) -> tuple[float, float]:
    """Velocity (map frame, m/s) that backs the robot away from people closer than their separation.

    A person who is, or within ``retreat_lookahead_s`` at their approach speed will be, inside
    ``d_min`` (someone walking up to the robot: people may not see it, and a robot that only
    brakes cannot keep clear of them) pushes the robot straight away at
    ``retreat_gain_per_s * (d_min - d_soon)`` plus the speed they approach with, capped at
    ``retreat_max_mps``. Zero when everyone is clear.
    """
    vx = vy = 0.0
    for person in people:
        dx, dy = person.x_m - pose.x_m, person.y_m - pose.y_m
        d = math.hypot(dx, dy)
        d_min = cfg.seated_separation_m if person.track_id in seated_ids else cfg.min_separation_m
        if not math.isfinite(d) or d < 1e-6:
            continue
        ux, uy = dx / d, dy / d
        approach = -(person.vx_mps * ux + person.vy_mps * uy) if math.isfinite(person.vx_mps + person.vy_mps) else 0.0
        approach = max(0.0, approach)
        soon = d - approach * cfg.retreat_lookahead_s
        if soon >= d_min:
            continue
        speed = cfg.retreat_gain_per_s * (d_min - soon) + approach
        vx -= speed * ux
        vy -= speed * uy
    norm = math.hypot(vx, vy)
    if norm > cfg.retreat_max_mps:
        vx, vy = vx * cfg.retreat_max_mps / norm, vy * cfg.retreat_max_mps / norm
    return vx, vy


def limit_speed_to_points(
    cmd: Twist2D, pose: Pose2D, points_xy_m: FloatArray, min_distance_m: float, brake_mps2: float, rounds: int = 3
) -> tuple[Twist2D, bool]:
    """``cmd`` (base frame) with its speed towards each scan point limited so that it stops in time.

    The same rule as :func:`limit_closing_speed`, for static things: towards a point at
    distance ``d`` the speed is at most ``sqrt(2 * brake_mps2 * max(0, d - min_distance_m))``.
    ``points_xy_m`` ``(M, 2)`` are in the map frame. A sensor-based last line of defence against
    walls and furniture whatever the plan or the tracking error; the most violated point is
    cut first, ``rounds`` times.
    """
    pts = np.ascontiguousarray(points_xy_m, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] == 0:
        return cmd, False
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    vx, vy = c * cmd.vx_mps - s * cmd.vy_mps, s * cmd.vx_mps + c * cmd.vy_mps
    vx, vy, cut = _limit_to_points(vx, vy, pose.x_m, pose.y_m, pts, min_distance_m, brake_mps2, rounds)
    if not cut:
        return cmd, False
    return Twist2D(c * vx + s * vy, -s * vx + c * vy, cmd.wz_radps), True


@numba.njit(cache=True)
def _limit_to_points(
    vx: float, vy: float, x: float, y: float, pts: FloatArray, min_distance_m: float, brake_mps2: float, rounds: int
) -> tuple[float, float, bool]:
    """The map-frame velocity ``(vx, vy)`` of a robot at ``(x, y)`` after :func:`limit_speed_to_points`'s cuts."""
    m = pts.shape[0]
    ux, uy, allowed = np.empty(m), np.empty(m), np.empty(m)
    k = 0
    for i in range(m):
        dx, dy = pts[i, 0] - x, pts[i, 1] - y
        d = math.hypot(dx, dy)
        if d > 1e-6:
            ux[k], uy[k] = dx / d, dy / d
            allowed[k] = math.sqrt(2.0 * brake_mps2 * max(0.0, d - min_distance_m))
            k += 1
    cut = False
    for _ in range(rounds):
        worst, at = -math.inf, -1
        for i in range(k):
            excess = ux[i] * vx + uy[i] * vy - allowed[i]
            if excess > worst:
                worst, at = excess, i
        if at < 0 or worst <= 1e-9:
            break
        vx -= worst * ux[at]
        vy -= worst * uy[at]
        cut = True
    return vx, vy, cut
