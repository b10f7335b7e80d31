"""Getting out of a person's way: a person on a collision course makes the robot step aside.

Speed and separation monitoring (:mod:`attendant.safety.separation`) keeps the robot from
driving into people; it cannot keep a person from walking into the robot. People who do
not notice the robot (turning back past it, rising from a seat and setting off, walking
the other way in a corridor) need the robot to move out of their path. For each person
walking at ``min_speed_mps`` or faster, at position ``p`` with velocity ``v`` (speed ``s``,
direction ``u``), the robot at ``r`` is on their path when, with both at constant velocity
and the robot standing,

    along = (r - p) . u  >  0                   (the robot is ahead of them)
    t_ca  = along / s  <=  horizon_s              (they reach it soon, or along <= near_m)
    d_ca  = |cross(u, r - p)|  <  clear_m         (and pass closer than ``clear_m``)

The most urgent such person (smallest ``t_ca``) sets the escape: sideways, along the
normal ``n`` of their path on the side the robot already is (or, when that one is blocked and the robot is
within ``cross_m`` of their path, the other side), by the lateral distance still missing, ``clear_m - d_ca``, at the speed that
covers it, as fast as the base allows (``max_speed_mps``). A side is free when every point
of the escape keeps ``robot_radius_m + margin_m`` from the map's obstacles and ``clear_m``
from every other person. With both sides blocked the robot moves ahead of the person along
``u`` if that is free; with no way out it stops and says so. Before that, where a wall leaves
its own side too little room for ``clear_m``, it steps as far that way as is free if that keeps
``pass_m`` between its centre and their path (crossing in front of them is worse).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from attendant.safety.separation import body_turned
from attendant.types import FloatArray
from attendant.validation import require_positive

SIDE_MEMORY_MIN = 0.5
"""The remembered escape direction's component across a person's path (of a unit vector) below which it is
not used: it then runs nearly along the path (a person who turned 60 deg or more since it was chosen)."""

ClearanceFn = Callable[[FloatArray], FloatArray]
"""Distance (m) from each point ``(K, 2)`` (map frame) to the nearest obstacle, shape ``(K,)``."""


@dataclass(frozen=True)
class YieldConfig:
    """When a person counts as on a collision course, and how the robot gets out of the way.

    Attributes:
        horizon_s: a person who reaches the robot's position within this long counts (s).
        near_m: so does one heading for it from closer than this, however slowly they seem to
            walk (m): a tracker's velocity lags behind a person who sets off or turns back.
        clear_m: the centre-to-centre distance the robot keeps from a passing person's path (m):
            the robot's radius 0.3 m, a walker's half-width with swinging arms 0.35 m, and 0.15 m.
        min_speed_mps: people slower than this are not passing (m/s; a standing person's tracked
            velocity jitters by up to about 0.2 m/s).
        max_speed_mps: the fastest the robot steps aside (m/s).
        robot_radius_m: the robot's footprint radius (m).
        margin_m: the escape keeps this much more than the radius from the map (m).
        cross_m: the robot steps to the far side of a person's path only when it is nearer the
            path than this (m); from farther off it would cross in front of them.
        pass_m: where its own side has no room for ``clear_m`` (a wall), the robot steps as far
            to that side as is free if that leaves at least this much between its centre and
            the person's path (m): the robot's radius 0.3 m, a walker's half-width 0.25 m and
            0.07 m; crossing in front of them to the other side is worse.
        memory_m: the side chosen before decides only while the robot is within this of the
            person's path (m), where the side it is on flips with the wobble of their estimate;
            farther off, it steps to the side it is on.
        side_memory_s: the side chosen for a person is kept this long after they were last a
            threat (s; the caller keeps it, see ``sides`` of :func:`yield_velocity`).
        aside_range_m: a stopped target this close, with the robot on the line they walked
            along, makes the robot stand aside (:func:`stand_aside`) (m).
        aside_m: how far off that line the robot stands (m).
        aside_speed_mps: how fast it moves there (m/s).
        aside_after_s: the robot stands aside once the target has stood this long (s): one who
            only slows down to turn a corner or to sit is not stopping.
        aside_seat_m: nor near a seat: a target this close to a seat's front is about to sit (m).
        aside_window_s: the robot stands aside only this long after the target stopped (s): one
            who stays stopped is staying (they sat down, or talk to someone), and a robot that
            kept stepping off their line would never come to rest behind them.
        walking_mps: a target at least this fast is walking: their direction is the line (m/s).
        stopped_mps: a target slower than this has stopped (m/s; a standing person's tracked
            velocity jitters by about 0.1 m/s).
    """

    horizon_s: float = 2.5
    near_m: float = 1.3
    clear_m: float = 0.8
    min_speed_mps: float = 0.3
    max_speed_mps: float = 1.5
    robot_radius_m: float = 0.3
    margin_m: float = 0.05
    cross_m: float = 0.25
    pass_m: float = 0.62
    memory_m: float = 0.1
    side_memory_s: float = 1.5
    aside_range_m: float = 1.8
    aside_m: float = 0.6
    aside_speed_mps: float = 0.5
    aside_after_s: float = 0.3
    aside_seat_m: float = 1.5
    aside_window_s: float = 2.5
    walking_mps: float = 0.5
    stopped_mps: float = 0.3

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))


@dataclass(frozen=True)
class Yield:
    """The escape: map-frame velocity (m/s), the person it is for (their index), what the robot
    does, the direction (map frame, unit) it steps off their path in (0, 0: none), and how soon
    that person reaches the robot's place (``time_s``, s; inf when inactive)."""

    vx_mps: float = 0.0
    vy_mps: float = 0.0
    person: int = -1
    reason: str = ""
    away_x: float = 0.0
    away_y: float = 0.0
    time_s: float = math.inf

    @property
    def active(self) -> bool:
        """Whether someone is on a collision course (the robot moves aside or, with no way out, stops)."""
        return self.person >= 0


def anticipated_velocity(
    vx_mps: float, vy_mps: float, yaw_rad: float, turning_rad: float, min_speed_mps: float
) -> tuple[float, float]:
    """Where a turning walker goes: along their body's yaw, at their speed, not along their lagging velocity.

    A walker's tracked velocity lags a turn by a few tenths of a second while the torso's
    orientation follows it. A walker (``min_speed_mps`` or faster) whose body yaw differs from
    their velocity's direction by more than ``turning_rad`` is taken to walk where their body
    points, at their speed: in a U-turn the robot behind them sees them coming back sooner,
    and after a turn onto a corridor the side it steps to is judged against the corridor's
    direction. Anyone else: the velocity as it is (m/s, map frame).
    """
    if not body_turned(vx_mps, vy_mps, yaw_rad, turning_rad, min_speed_mps):
        return vx_mps, vy_mps
    speed = math.hypot(vx_mps, vy_mps)
    return speed * math.cos(yaw_rad), speed * math.sin(yaw_rad)


def yield_velocity(
    robot_xy_m: FloatArray,
    people_xy_m: FloatArray,
    people_v_mps: FloatArray,
    clearance: ClearanceFn,
    cfg: YieldConfig,
    preferred: FloatArray | None = None,
) -> Yield:
    """The escape from the most urgent person on a collision course (see the module docstring).

    Args:
        robot_xy_m: the robot's position ``(2,)`` (map frame, m).
        people_xy_m: people's positions ``(P, 2)`` (m).
        people_v_mps: their velocities ``(P, 2)`` (m/s); non-finite rows are ignored.
        clearance: distance to the map's obstacles for points ``(K, 2)``.
        cfg: thresholds.
        preferred: ``(P, 2)`` the direction (map frame) the robot stepped off each person's
            path last time (zeros: none). The side of the path that lies that way is kept while
            it is free, so that the robot does not dither between sides as the estimate of a
            person walking at it wobbles, nor step through them as they turn round (their
            left and right swap as they turn; the map directions do not).

    Returns:
        :class:`Yield`; inactive (``person`` -1) when nobody is on a collision course.
    """
    r = np.asarray(robot_xy_m, dtype=np.float64).reshape(2)
    p = np.asarray(people_xy_m, dtype=np.float64).reshape(-1, 2)
    v = np.asarray(people_v_mps, dtype=np.float64).reshape(-1, 2)
    best: tuple[float, int, FloatArray, float, float] | None = None
    for i in range(p.shape[0]):
        s = float(np.hypot(*v[i]))
        if not (math.isfinite(s) and np.all(np.isfinite(p[i]))) or s < cfg.min_speed_mps:
            continue
        u = v[i] / s
        rel = r - p[i]
        along = float(rel @ u)
        lateral = float(u[0] * rel[1] - u[1] * rel[0])  # > 0: the robot is on the person's left
        if along <= 0.0:
            continue  # the robot is beside or behind them: not on their path (the separation rule covers it)
        t_ca = along / s
        d_ca = abs(lateral)
        if d_ca >= cfg.clear_m or (t_ca > cfg.horizon_s and along > cfg.near_m):
            continue
        if best is None or t_ca < best[0]:
            best = (t_ca, i, u, lateral, d_ca)
    if best is None:
        return Yield()
    t_ca, i, u, lateral, d_ca = best
    others = np.delete(p, i, axis=0)
    normal = np.array([-u[1], u[0]])  # the person's left
    kept = float(np.asarray(preferred)[i] @ normal) if preferred is not None and i < len(preferred) else 0.0
    # the remembered side decides only where the robot stands on their path (within memory_m),
    # where the side it is on flips with every wobble of their estimate, and only while it lies clearly to
    # one side of that path (more than 30 deg off it); clearly off the path the robot keeps to its
    # side: after a person turned onto a new direction (rising from a seat and setting off along
    # the corridor) the side remembered from before the turn may be across the new path
    remembered = abs(kept) > SIDE_MEMORY_MIN and abs(lateral) < cfg.memory_m
    first = (1.0 if kept > 0.0 else -1.0) if remembered else (1.0 if lateral >= 0.0 else -1.0)
    needed = cfg.clear_m - d_ca
    # as fast as the base allows: a tracker underestimates the speed of a person who sets off
    # or turns (its velocity lags), so the time to contact is shorter than it seems
    speed = cfg.max_speed_mps

    def step_to(side: float, distance_m: float) -> Yield | None:
        if not _free(r, r + side * normal * distance_m, others, clearance, cfg):
            return None
        away = side * normal
        vx, vy = float(away[0] * speed), float(away[1] * speed)
        return Yield(vx, vy, i, "stepping aside for a person", float(away[0]), float(away[1]), t_ca)

    own_lateral = d_ca if first * lateral >= 0.0 else -d_ca  # the robot's offset towards its side (m)
    escape = step_to(first, needed + 0.05)
    # no room for clear_m on its own side (a wall): as far that way as is free, if that lets
    # them pass; crossing in front of them to the other side is worse
    for fraction in (0.75, 0.5, 0.25):
        if escape is not None or own_lateral + needed * fraction < cfg.pass_m:
            break
        escape = step_to(first, needed * fraction)
    # the far side of their path only from (nearly) on it: from well off it, going there crosses it
    if escape is None and abs(lateral) < cfg.cross_m:
        escape = step_to(-first, needed + 0.05)
    if escape is not None:
        return escape
    ahead = r + u * (cfg.max_speed_mps * cfg.horizon_s)
    if _free(r, ahead, others, clearance, cfg):
        return Yield(
            float(u[0] * cfg.max_speed_mps), float(u[1] * cfg.max_speed_mps), i, "moving ahead of a person", time_s=t_ca
        )
    return Yield(0.0, 0.0, i, "a person is coming and there is no way out: stopped", time_s=t_ca)


def _steps(start: FloatArray, end: FloatArray) -> FloatArray:
    """Five points ``(5, 2)`` evenly along the straight move from ``start`` to ``end`` (``end`` included)."""
    return start[None, :] + np.linspace(0.0, 1.0, 6)[1:, None] * (end - start)[None, :]


def move_clear(start: FloatArray, end: FloatArray, clearance: ClearanceFn, min_clearance_m: float) -> bool:
    """Whether the straight move from ``start`` to ``end`` ``(2,)`` keeps ``min_clearance_m`` from the map (m)."""
    return bool(np.all(clearance(_steps(start, end)) >= min_clearance_m))


def _free(start: FloatArray, end: FloatArray, others: FloatArray, clearance: ClearanceFn, cfg: YieldConfig) -> bool:
    """Whether the straight escape from ``start`` to ``end`` keeps clear of the map and of ``others`` ``(Q, 2)``."""
    if not move_clear(start, end, clearance, cfg.robot_radius_m + cfg.margin_m):
        return False
    pts = _steps(start, end)
    if others.shape[0]:
        d = np.hypot(pts[:, None, 0] - others[None, :, 0], pts[:, None, 1] - others[None, :, 1])
        if np.any(d < cfg.clear_m):
            return False
    return True


def stand_aside(
    robot_xy_m: FloatArray, target_xy_m: FloatArray, walked_dir: FloatArray, clearance: ClearanceFn, cfg: YieldConfig
) -> Yield:
    """Stand off the line a stopped target walked along, so that they can turn back past the robot.

    A person who stops in front of the robot may turn round and walk back the way they came:
    the robot, behind them on that line, would then have to clear their path within about a
    second, more than a base accelerating at 1 m/s^2 manages. So while the target stands within
    ``aside_range_m`` and the robot is behind them within ``aside_m`` of the line through them
    along ``walked_dir`` (their last walking direction, unit ``(2,)``), the robot moves
    sideways off it at ``aside_speed_mps``, to the free side it is already on. Inactive
    otherwise.
    """
    r = np.asarray(robot_xy_m, dtype=np.float64).reshape(2)
    p = np.asarray(target_xy_m, dtype=np.float64).reshape(2)
    u = np.asarray(walked_dir, dtype=np.float64).reshape(2)
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(p)) and np.all(np.isfinite(u))):
        return Yield()
    rel = r - p
    along = float(rel @ u)
    lateral = float(u[0] * rel[1] - u[1] * rel[0])
    if along >= 0.0 or float(np.hypot(*rel)) > cfg.aside_range_m or abs(lateral) >= cfg.aside_m:
        return Yield()
    normal = np.array([-u[1], u[0]])
    first = 1.0 if lateral >= 0.0 else -1.0
    for side in (first, -first):
        goal = r + side * normal * (cfg.aside_m - side * lateral)
        if _free(r, goal, np.zeros((0, 2)), clearance, cfg):
            away = side * normal
            speed = cfg.aside_speed_mps
            return Yield(float(away[0] * speed), float(away[1] * speed), 0, "standing aside for the target", *away)
    return Yield()
