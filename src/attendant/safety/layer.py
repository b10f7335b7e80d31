"""The safety layer every command passes, whatever the planner, the pursuit or the controller decided.

For the command ``u`` (base frame) of one frame, in order:

1. Yielding (:mod:`attendant.safety.yielding`): a person on a collision course with the
   robot, or a target who stopped with the robot on the line they walked along, replaces
   ``u`` by the escape velocity (or zero when there is no way out). A walker whose body
   faces away from their velocity is checked both ways (:func:`_yield`).
2. Otherwise retreat (:func:`~attendant.safety.separation.retreat_velocity`): a person closer
   than their separation ``d_min``, or about to be within ``retreat_lookahead_s``, replaces
   ``u`` by a velocity straight away from them; for ``make_room_s`` after the target rose
   from a seat, the robot moves across the seat's facing, along its row, out of the walkway
   they are about to step into (:mod:`attendant.safety.making_room`), or, with no room
   there, straight away from them to ``hold_m``.
3. Closing speed (:func:`~attendant.safety.separation.limit_closing_speed`): towards each
   person at distance ``d`` the speed is at most
   ``sqrt(2 a_robot max(0, d - d_min + s_h^2 / (2 a_human)))``.
4. Obstacles (:func:`~attendant.safety.separation.limit_speed_to_points`): towards each scan
   point and each blocked map or seat cell within ``obstacle_window_m``, at distance ``d``,
   the speed is at most ``sqrt(2 a_robot max(0, d - r_robot - obstacle_gap_m))``. The legs
   of people seen walking are left to the separation rule (a walker moves on); a standing
   or seated person's legs, and whatever is where an unseen (coasting) track is only
   guessed to be, stay obstacles.

Positions in metres (map frame), velocities in m/s, times in s.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from attendant.safety.making_room import MakeRoomConfig, make_room_velocity, seat_at
from attendant.safety.scan_points import ScanPoints
from attendant.safety.separation import (
    SeatedTimer,
    SeparationConfig,
    limit_closing_speed,
    limit_speed_to_points,
    retreat_velocity,
    walking_away,
)
from attendant.safety.yielding import Yield, YieldConfig, anticipated_velocity, stand_aside, yield_velocity
from attendant.types import FloatArray, HumanState, Pose2D, Track, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True, eq=False)
class SafetyScene:
    """What the safety layer looks at in one frame (map frame).

    Attributes:
        stamp_s: the frame's time (s).
        pose: the robot's pose.
        target: the target's track (or the lock's extrapolation of it).
        tracks: the confirmed tracks (the target's among them while the tracker has it).
        target_id: the lock's target track id (None before acquisition).
        state: the target's recognised state.
        rose_at_s: when the target was last seen rising from a seat (s; -inf: never).
        points: this frame's scan end points.
        target_seen: False while the robot has stopped for a lost or unseen target: the
            target's estimate is a guess, which people are still kept clear of but which the
            robot does not stand aside for.
        torso_seated: whether a target recognised as sitting has their torso over the seat
            (None: no verdict); False keeps them from counting as seated
            (:class:`~attendant.safety.separation.SeatedTimer`).
    """

    stamp_s: float
    pose: Pose2D
    target: Track
    tracks: tuple[Track, ...]
    target_id: int | None
    state: HumanState
    rose_at_s: float
    points: ScanPoints
    target_seen: bool = True
    torso_seated: bool | None = None


@dataclass(frozen=True)
class Guarded:
    """A command after the safety layer.

    Attributes:
        cmd: the command to send (base frame).
        reason: why it differs from the one given, or the given reason ("" for none).
        seated: whether the target counts as seated for the separation rule
            (:class:`~attendant.safety.separation.SeatedTimer`).
    """

    cmd: Twist2D
    reason: str
    seated: bool


class SafetyLayer:
    """The default safety filter (see the module docstring).

    Args:
        nav_grid: the map with the seats' footprints blocked (map frame).
        seats: the registered seats (a target stopping near one is about to sit).
        separation: speed and separation parameters.
        yielding: when and how the robot gets out of a person's way.
        robot_radius_m: the robot's footprint radius (m).
        make_room_s: how long after the target rose from a seat the robot makes room (s).
        making_room: how it makes room.
    """

    def __init__(
        self,
        nav_grid: OccupancyGrid,
        seats: Sequence[Seat],
        separation: SeparationConfig,
        yielding: YieldConfig,
        robot_radius_m: float,
        make_room_s: float,
        making_room: MakeRoomConfig | None = None,
    ) -> None:
        self.nav_grid = nav_grid
        self.seats = tuple(seats)
        self.separation = separation
        self.yielding = yielding
        self.robot_radius_m = robot_radius_m
        self.make_room_s = make_room_s
        self.making_room = making_room or MakeRoomConfig()
        self._rise: tuple[float, Seat | None] = (-math.inf, None)  # (rose at, the seat they rose from)
        iy, ix = np.nonzero(nav_grid.blocked)
        self._blocked_xy = nav_grid.cell_to_world(np.stack([ix, iy], axis=1)).reshape(-1, 2)
        self._blocked_tree = cKDTree(self._blocked_xy) if self._blocked_xy.shape[0] else None
        self._seated = SeatedTimer(separation)
        # track -> (direction stepped off, when, their heading then): see _remembered_side
        self._yield_sides: dict[int, tuple[float, float, float, float]] = {}
        self._walked_dir: FloatArray | None = None  # the target's last walking direction (unit, map frame)
        self._stopped_since_s: float | None = None  # when the target last stopped

    def filter(self, cmd: Twist2D, reason: str, scene: SafetyScene) -> Guarded:
        """``cmd`` (base frame, given for ``reason``) made safe for ``scene``."""
        sep = self.separation
        pose, target, now = scene.pose, scene.target, scene.stamp_s
        nearby = [t for t in scene.tracks if t.track_id != target.track_id] + [target]
        settled = self._seated.update(now, target.speed_mps, scene.state is HumanState.SITTING, scene.torso_seated)
        seated = frozenset({target.track_id}) if settled else frozenset()
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        escape = self._yield(scene, nearby, seated)
        if not escape.active and not seated:
            escape = self._aside(scene)
        if escape.active:
            # someone walks into the robot's place: step aside (or stop if there is no way out)
            cmd = Twist2D(c * escape.vx_mps + s * escape.vy_mps, -s * escape.vx_mps + c * escape.vy_mps, cmd.wz_radps)
            reason = escape.reason
        else:
            rx, ry = self._retreat(scene, nearby, seated)
            if rx or ry:
                cmd = Twist2D(c * rx + s * ry, -s * rx + c * ry, cmd.wz_radps)
                reason = "backing off from a person"
        # the target is kept at the hold distance until seated (a person recognised as sitting
        # who is still standing, lowering or stepping back to the seat may step off at once)
        hold = frozenset({target.track_id})
        twist, slowed = limit_closing_speed(cmd, pose, nearby, sep, seated, hold)
        # whatever the plan, the tracking error or the retreat: never into a wall or a chair
        # (registered seats count too: a seat board between the two scan heights is invisible)
        walking = [t for t in nearby if t.speed_mps >= sep.still_speed_mps and not t.coasting]
        people_xy = np.array([[t.x_m, t.y_m] for t in walking]).reshape(-1, 2)
        near = np.vstack([scene.points.away_from(people_xy), self._blocked_cells_near(pose)])
        twist, walled = limit_speed_to_points(
            twist, pose, near, self.robot_radius_m + sep.obstacle_gap_m, sep.robot_brake_mps2
        )
        if walled and not reason:
            reason = "slowed for an obstacle"
        if not reason and slowed:
            reason = "slowed for a person"
        return Guarded(twist, reason, settled)

    def _retreat(self, scene: SafetyScene, nearby: Sequence[Track], seated: frozenset[int]) -> tuple[float, float]:
        """The velocity (map frame, m/s) backing the robot off people too near, or making room for a rising target."""
        sep, pose, target, now = self.separation, scene.pose, scene.target, scene.stamp_s
        if now - scene.rose_at_s > self.make_room_s:
            rx, ry = retreat_velocity(pose, nearby, sep, seated)
            sitting = scene.state is HumanState.SITTING
            if target.track_id in seated or sitting or not scene.target_seen or walking_away(pose, target, sep):
                return rx, ry
            # the target, not recognised as sitting, is kept at the hold distance: a person who sat
            # down without being recognised (following only) or who steps towards the robot may rise
            # and walk. (One recognised as sitting whose seated legs' track blips faster stops
            # counting as seated for a moment: backing off then would undo the waiting position.)
            qx, qy = retreat_velocity(pose, [target], dataclasses.replace(sep, min_separation_m=sep.hold_m))
            return (qx, qy) if math.hypot(qx, qy) > math.hypot(rx, ry) else (rx, ry)
        if self._rise[0] != scene.rose_at_s:
            self._rise = (scene.rose_at_s, seat_at(target.x_m, target.y_m, self.seats, self.making_room))
        seat = self._rise[1]
        robot, legs = np.array([pose.x_m, pose.y_m]), np.array([target.x_m, target.y_m])
        across = (
            None
            if seat is None
            else make_room_velocity(robot, legs, seat.pose.yaw_rad, self.nav_grid.clearance_m, self.making_room)
        )
        if across is None:
            # no seat known, or no room along its row: back straight away, to the hold distance
            rx, ry = retreat_velocity(pose, nearby, sep, seated)
            qx, qy = retreat_velocity(pose, [target], dataclasses.replace(sep, min_separation_m=sep.hold_m))
            return (qx, qy) if math.hypot(qx, qy) > math.hypot(rx, ry) else (rx, ry)
        others = [t for t in nearby if t.track_id != target.track_id]
        ox, oy = retreat_velocity(pose, others, sep, seated)
        vx, vy = across[0] + ox, across[1] + oy
        norm = math.hypot(vx, vy)
        cap = max(self.making_room.max_speed_mps, sep.retreat_max_mps)
        return (vx * cap / norm, vy * cap / norm) if norm > cap else (vx, vy)

    def _yield(self, scene: SafetyScene, people: Sequence[Track], seated: frozenset[int]) -> Yield:
        """The escape from a person walking into the robot's place (:mod:`attendant.safety.yielding`).

        Every track counts (one coasting through a stride's occlusion too), a target who counts as
        seated does not (a rise is seen by :mod:`attendant.system.rising`); one recognised as
        sitting but not yet seated does (they may have only stopped beside the seat, and walk on). A walker whose body yaw is off their velocity
        is checked twice, walking where the body points
        (:func:`~attendant.safety.yielding.anticipated_velocity`: turning) and where the
        velocity points (the body's front and back cannot always be told apart from the
        torso's outline: a person who stood up from a seat may be tracked facing the seat), and
        the more urgent of the two escapes is taken.
        """
        seen = [t for t in people if t.track_id not in seated]
        xy = np.array([[t.x_m, t.y_m] for t in seen]).reshape(-1, 2)
        sep = self.separation
        ahead = np.array(
            [
                anticipated_velocity(t.vx_mps, t.vy_mps, t.yaw_rad, sep.turning_rad, sep.turning_min_speed_mps)
                for t in seen
            ]
        ).reshape(-1, 2)
        raw = np.array([[t.vx_mps, t.vy_mps] for t in seen]).reshape(-1, 2)
        now = scene.stamp_s
        memory = self.yielding.side_memory_s
        self._yield_sides = {k: m for k, m in self._yield_sides.items() if now - m[2] <= memory}
        robot = np.array([scene.pose.x_m, scene.pose.y_m])
        escape, v = Yield(), ahead
        for hypothesis in (ahead, raw) if not np.array_equal(ahead, raw) else (ahead,):
            rows = zip(seen, hypothesis, strict=True)
            preferred = np.array([self._remembered_side(t.track_id, row) for t, row in rows]).reshape(-1, 2)
            found = yield_velocity(robot, xy, hypothesis, self.nav_grid.clearance_m, self.yielding, preferred)
            if found.active and found.time_s < escape.time_s:
                escape, v = found, hypothesis
        if escape.active and (escape.away_x or escape.away_y):
            heading = math.atan2(float(v[escape.person, 1]), float(v[escape.person, 0]))
            self._yield_sides[seen[escape.person].track_id] = (escape.away_x, escape.away_y, now, heading)
        return escape

    def _remembered_side(self, track_id: int, velocity: FloatArray) -> tuple[float, float]:
        """The direction the robot last stepped off this person's path, if it still means the same side.

        It does after a U-turn (they walk the same line back: the side in the map stays) and
        while they keep their direction; not after a turn onto another line (45-135 deg from
        their heading then), where it may point across their new path: then none (0, 0).
        """
        memory = self._yield_sides.get(track_id)
        if memory is None:
            return 0.0, 0.0
        away_x, away_y, _, heading = memory
        turned = abs(math.remainder(math.atan2(float(velocity[1]), float(velocity[0])) - heading, 2.0 * math.pi))
        return (0.0, 0.0) if math.radians(45.0) < turned < math.radians(135.0) else (away_x, away_y)

    def _aside(self, scene: SafetyScene) -> Yield:
        """Stand off a stopped target's line of walking (:func:`~attendant.safety.yielding.stand_aside`)."""
        target, now = scene.target, scene.stamp_s
        speed, cfg = target.speed_mps, self.yielding
        if not math.isfinite(speed) or not scene.target_seen:
            return Yield()
        if speed >= cfg.walking_mps:
            self._walked_dir = np.array([target.vx_mps, target.vy_mps]) / speed
        if speed >= cfg.stopped_mps:
            self._stopped_since_s = None
            return Yield()
        if self._stopped_since_s is None:
            self._stopped_since_s = now
        stopped_for = now - self._stopped_since_s
        if not cfg.aside_after_s <= stopped_for <= cfg.aside_window_s:
            return Yield()
        walked = self._walked_dir
        if walked is None or scene.state is HumanState.SITTING or self._near_seat(target, cfg.aside_seat_m):
            return Yield()  # a person stopping at a seat is about to sit, not to turn back
        robot, at = np.array([scene.pose.x_m, scene.pose.y_m]), np.array([target.x_m, target.y_m])
        aside = stand_aside(robot, at, walked, self.nav_grid.clearance_m, cfg)
        rel = robot - at
        lateral = float(walked[0] * rel[1] - walked[1] * rel[0])
        if aside.active or abs(lateral) > 0.05:
            # the side of the target's line the robot stands on: the side to step to if they walk back
            side = np.array([-walked[1], walked[0]]) * (1.0 if lateral >= 0.0 else -1.0)
            walked_heading = math.atan2(float(walked[1]), float(walked[0]))
            self._yield_sides[target.track_id] = (float(side[0]), float(side[1]), now, walked_heading)
        return aside

    def _near_seat(self, person: Track, distance_m: float) -> bool:
        """Whether ``person`` is within ``distance_m`` of a registered seat's front-centre."""
        return any(seat.distance_to(person.x_m, person.y_m) <= distance_m for seat in self.seats)

    def _blocked_cells_near(self, pose: Pose2D) -> FloatArray:
        """Centres ``(K, 2)`` of the blocked map and seat cells within ``obstacle_window_m`` of the robot (in x and y)."""
        if self._blocked_tree is None:
            return np.zeros((0, 2))
        r = self.separation.obstacle_window_m
        idx = self._blocked_tree.query_ball_point([pose.x_m, pose.y_m], r, p=np.inf)
        return self._blocked_xy[np.asarray(idx, dtype=np.int64)] if idx else np.zeros((0, 2))
