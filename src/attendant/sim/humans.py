"""Simulated people: body variation, scripted behaviour (walk, sit, stand up, stand), replay.

A person is a :class:`PersonModel` (fixed for the episode: body, gait, the script
expanded into motion tasks, or a replayed path) and a :class:`BodyState` advanced by the
pure function :func:`step_person`. The body pose is the torso centre and its heading;
the legs follow :mod:`attendant.sim.gait`.

Sitting (paper Sec. IV-B): walk to the seat's approach pose, turn on the spot to face
away from the seat, shuffle back until the feet are where the seated shins will be
(``knee_forward_m`` ahead of the hips), then lower the torso onto the seat over
``sit_down_s``; the feet stay planted, so at shin height the legs end up in front of the
seat while at waist height the torso is at ``seat.sitting_pose``. Standing up reverses it.

Ground-truth state: WALKING while following a walk path (the approach to a seat
included), SITTING from the moment the hips reach the seat until they leave it,
STANDING otherwise (standing still, turning, shuffling, lowering, rising).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.sim.config import HumanConfig
from attendant.sim.gait import GaitParams, GaitState, rest_feet, step_gait
from attendant.types import FloatArray, HumanState, Pose2D, wrap_angle
from attendant.world.furniture import Seat
from attendant.world.scenario import Action, PersonSpec, Sit, Stand, StandUp, Walk

ARRIVAL_TOLERANCE_M = 0.03
"""A walk ends when the body is this close to its last waypoint."""

SHUFFLE_TOLERANCE_M = 0.005
"""Shuffling back to the seat ends this close to the spot where the feet belong."""

TURN_TOLERANCE_RAD = 1e-3
"""A turn on the spot ends when the heading is this close to its goal."""

WALKING_SPEED_MPS = 0.2
"""A replayed pedestrian slower than this counts as standing."""

TIME_EPS = 1e-9
"""Slack (s, or fraction of a phase) when comparing accumulated times with durations."""

MOVING_HEADING_SPEED_MPS = 0.1
"""A replayed pedestrian turns to face their motion when faster than this."""


@dataclass(frozen=True)
class PersonParams:
    """One person's body and gait, drawn per episode (see :func:`sample_params`)."""

    speed_mps: float
    body_scale: float
    step_frequency_hz: float
    leg_radius_m: float
    torso_half_width_m: float
    torso_half_depth_m: float
    leg_spacing_m: float
    knee_forward_m: float


def sample_params(spec: PersonSpec, cfg: HumanConfig, rng: np.random.Generator) -> PersonParams:
    """Draw a person's variation from ``rng`` (always the same number of draws per person)."""
    speed, scale, freq, leg = (
        float(rng.uniform(*r))
        for r in (cfg.speed_range_mps, cfg.body_scale_range, cfg.step_frequency_range_hz, cfg.leg_radius_range_m)
    )
    speed = spec.speed_mps if spec.speed_mps is not None else speed
    scale = spec.body_scale if spec.body_scale is not None else scale
    return PersonParams(
        speed_mps=speed,
        body_scale=scale,
        step_frequency_hz=freq,
        leg_radius_m=leg,
        torso_half_width_m=cfg.torso_width_m * scale / 2.0,
        torso_half_depth_m=cfg.torso_depth_m * scale / 2.0,
        leg_spacing_m=cfg.leg_spacing_m * scale,
        knee_forward_m=cfg.knee_forward_m * scale,
    )


@dataclass(frozen=True)
class GoTo:
    """Walk through ``waypoints`` (m) at ``speeds`` (m/s, one per waypoint), stopping at the last."""

    waypoints: tuple[tuple[float, float], ...]
    speeds: tuple[float, ...]


@dataclass(frozen=True)
class TurnTo:
    """Turn on the spot to ``yaw_rad``."""

    yaw_rad: float


@dataclass(frozen=True)
class Shuffle:
    """Step (backwards) at walking-in-place pace to ``(x_m, y_m)`` keeping the heading."""

    x_m: float
    y_m: float


@dataclass(frozen=True)
class Lower:
    """Lower the torso from ``start`` onto ``hips`` (the seat) over ``duration_s``."""

    seat_id: str
    start: Pose2D
    hips: Pose2D
    seat_height_m: float
    duration_s: float


@dataclass(frozen=True)
class Seated:
    """Stay seated for ``duration_s`` (inf: for good)."""

    seat_id: str
    hips: Pose2D
    seat_height_m: float
    duration_s: float


@dataclass(frozen=True)
class Rise:
    """Raise the torso from ``hips`` (the seat) to ``end`` over ``duration_s``."""

    seat_id: str
    hips: Pose2D
    end: Pose2D
    seat_height_m: float
    duration_s: float


@dataclass(frozen=True)
class Hold:
    """Stand still for ``duration_s`` (inf: for good)."""

    duration_s: float


Task = GoTo | TurnTo | Shuffle | Lower | Seated | Rise | Hold


def plan_tasks(
    script: tuple[Action, ...], seats: dict[str, Seat], params: PersonParams, cfg: HumanConfig
) -> tuple[Task, ...]:
    """Expand a scenario script into motion tasks.

    Consecutive walks (and the walk to a seat) merge into one path, so the person passes
    intermediate waypoints without stopping. Walking or standing while seated stands up first.
    """
    tasks: list[Task] = []
    seated: Seated | None = None

    def rise() -> None:
        nonlocal seated
        if seated is not None:
            end = seated.hips.compose(Pose2D(params.knee_forward_m, 0.0, 0.0))
            tasks.append(Rise(seated.seat_id, seated.hips, end, seated.seat_height_m, cfg.stand_up_s))
            seated = None

    def go(points: tuple[tuple[float, float], ...], speed: float) -> None:
        last = tasks[-1] if tasks else None
        if isinstance(last, GoTo):
            tasks[-1] = GoTo(last.waypoints + points, last.speeds + (speed,) * len(points))
        else:
            tasks.append(GoTo(points, (speed,) * len(points)))

    for action in script:
        if isinstance(action, Walk):
            rise()
            go(action.waypoints_xy_m, action.speed_mps or params.speed_mps)
        elif isinstance(action, Sit):
            rise()
            seat = seats[action.seat_id]
            hips = seat.sitting_pose(action.offset_across_m)
            approach = seat.approach_pose(action.offset_across_m)
            before = hips.compose(Pose2D(params.knee_forward_m, 0.0, 0.0))
            go(((approach.x_m, approach.y_m),), params.speed_mps)
            tasks.append(TurnTo(hips.yaw_rad))
            tasks.append(Shuffle(before.x_m, before.y_m))
            tasks.append(Lower(seat.seat_id, before, hips, seat.seat_height_m, cfg.sit_down_s))
            seated = Seated(seat.seat_id, hips, seat.seat_height_m, action.duration_s)
            tasks.append(seated)
        elif isinstance(action, StandUp):
            rise()
        elif isinstance(action, Stand):
            rise()
            tasks.append(Hold(action.duration_s))
    return tuple(tasks)


@dataclass(frozen=True, eq=False)
class PersonModel:
    """Everything about a person that stays fixed through an episode.

    ``path_xy_m`` ``(T, 2)``: a replayed pedestrian's position at every step (None for a
    scripted person). ``torso_local_xy_m`` ``(V, 2)``: the torso outline in the body frame
    (x forward), clockwise so that its outside is on the left of each edge.
    """

    person_id: str
    is_target: bool
    params: PersonParams
    tasks: tuple[Task, ...]
    torso_local_xy_m: FloatArray
    path_xy_m: FloatArray | None = None

    @property
    def gait(self) -> GaitParams:
        """The gait parameters."""
        return GaitParams(self.params.step_frequency_hz, self.params.leg_spacing_m)


def torso_outline(half_width_m: float, half_depth_m: float, vertices: int) -> FloatArray:
    """An ellipse polygon ``(V, 2)`` in the body frame (x forward, y left), clockwise."""
    a = -np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    return np.stack([half_depth_m * np.cos(a), half_width_m * np.sin(a)], axis=1)


@dataclass(frozen=True)
class BodyState:
    """A person's state: torso pose (m, rad), speed along the heading (m/s), legs, progress.

    ``task``/``task_time_s``/``waypoint`` index the current motion task; ``step`` counts
    steps (replay); ``velocity_xy_mps`` is the last step's displacement over ``dt``;
    ``seated_fraction`` goes from 0 (standing) to 1 (hips on the seat).
    """

    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    gait: GaitState
    state: HumanState
    task: int = 0
    task_time_s: float = 0.0
    waypoint: int = 0
    step: int = 0
    velocity_xy_mps: tuple[float, float] = (0.0, 0.0)
    seat_id: str | None = None
    seat_height_m: float = 0.0
    seated_fraction: float = 0.0

    @property
    def pose(self) -> Pose2D:
        """Torso centre and body heading."""
        return Pose2D(self.x_m, self.y_m, self.yaw_rad)


def initial_state(model: PersonModel, start: Pose2D) -> BodyState:
    """A person standing still at ``start`` (a replayed pedestrian: at the path's first point)."""
    if model.path_xy_m is not None:
        p = model.path_xy_m
        k = min(1, p.shape[0] - 1)
        yaw = math.atan2(p[k, 1] - p[0, 1], p[k, 0] - p[0, 0]) if k else 0.0
        start = Pose2D(float(p[0, 0]), float(p[0, 1]), yaw)
    feet = rest_feet(start.x_m, start.y_m, start.yaw_rad, model.params.leg_spacing_m)
    return BodyState(start.x_m, start.y_m, start.yaw_rad, 0.0, GaitState(feet), HumanState.STANDING)


def _clip(value: float, limit: float) -> float:
    """``value`` clipped to ``[-limit, limit]``."""
    return min(max(value, -limit), limit)


def _smoothstep(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


Progress = tuple[int, float, int]
"""``(task, task_time_s, waypoint)`` of the next state."""


def _stay(s: BodyState, dt: float, waypoint: int | None = None) -> Progress:
    """Progress when the current task goes on (optionally at another waypoint)."""
    return (s.task, s.task_time_s + dt, s.waypoint if waypoint is None else waypoint)


def _next(s: BodyState) -> Progress:
    """Progress when the current task is done."""
    return (s.task + 1, 0.0, 0)


def _moved(
    s: BodyState,
    x: float,
    y: float,
    yaw: float,
    speed: float,
    dt: float,
    model: PersonModel,
    state: HumanState,
    progress: Progress,
) -> BodyState:
    """The next state of a person on their feet at ``(x, y, yaw)``, the legs stepping along."""
    vx, vy = (x - s.x_m) / dt, (y - s.y_m) / dt
    gait = step_gait(s.gait, x, y, yaw, vx, vy, model.gait, dt)
    task, task_time, waypoint = progress
    return BodyState(x, y, yaw, speed, gait, state, task, task_time, waypoint, s.step + 1, (vx, vy))


def _frozen(
    s: BodyState,
    pose: Pose2D,
    dt: float,
    state: HumanState,
    seat_id: str | None,
    seat_height_m: float,
    fraction: float,
    progress: Progress,
) -> BodyState:
    """The next state with the torso at ``pose`` and the feet planted (lowering, seated, rising)."""
    velocity = ((pose.x_m - s.x_m) / dt, (pose.y_m - s.y_m) / dt)
    task, task_time, waypoint = progress
    return BodyState(
        pose.x_m,
        pose.y_m,
        pose.yaw_rad,
        0.0,
        s.gait,
        state,
        task,
        task_time,
        waypoint,
        s.step + 1,
        velocity,
        seat_id,
        seat_height_m,
        fraction,
    )


def step_person(model: PersonModel, s: BodyState, cfg: HumanConfig, dt_s: float) -> BodyState:
    """Advance one person by ``dt_s`` (pure: returns the new state)."""
    if model.path_xy_m is not None:
        return _step_replay(model, s, cfg, dt_s)
    if s.task >= len(model.tasks):
        return _hold(model, s, dt_s, math.inf)
    task = model.tasks[s.task]
    if isinstance(task, GoTo):
        return _step_goto(model, s, task, cfg, dt_s)
    if isinstance(task, TurnTo):
        err = wrap_angle(task.yaw_rad - s.yaw_rad)
        turn = _clip(err, cfg.turn_in_place_radps * dt_s)
        done = abs(err - turn) < TURN_TOLERANCE_RAD
        yaw = task.yaw_rad if done else wrap_angle(s.yaw_rad + turn)
        progress = _next(s) if done else _stay(s, dt_s)
        return _moved(s, s.x_m, s.y_m, yaw, 0.0, dt_s, model, HumanState.STANDING, progress)
    if isinstance(task, Shuffle):
        return _step_shuffle(model, s, task, cfg, dt_s)
    if isinstance(task, Lower):
        return _step_lower(model, s, task, dt_s)
    if isinstance(task, Seated):
        progress = _next(s) if s.task_time_s + dt_s >= task.duration_s - TIME_EPS else _stay(s, dt_s)
        return _frozen(s, task.hips, dt_s, HumanState.SITTING, task.seat_id, task.seat_height_m, 1.0, progress)
    if isinstance(task, Rise):
        u = (s.task_time_s + dt_s) / task.duration_s
        f = _smoothstep(u)
        pose = _lerp_pose(task.hips, task.end, f)
        progress = _next(s) if u >= 1.0 - TIME_EPS else _stay(s, dt_s)
        return _frozen(s, pose, dt_s, HumanState.STANDING, None, task.seat_height_m, 1.0 - f, progress)
    return _hold(model, s, dt_s, task.duration_s)


def _hold(model: PersonModel, s: BodyState, dt: float, duration_s: float) -> BodyState:
    if s.seated_fraction >= 1.0:
        return _frozen(s, s.pose, dt, HumanState.SITTING, s.seat_id, s.seat_height_m, 1.0, _stay(s, dt))
    progress = _next(s) if s.task_time_s + dt >= duration_s - TIME_EPS else _stay(s, dt)
    return _moved(s, s.x_m, s.y_m, s.yaw_rad, 0.0, dt, model, HumanState.STANDING, progress)


def _lerp_pose(a: Pose2D, b: Pose2D, f: float) -> Pose2D:
    return Pose2D(
        a.x_m + (b.x_m - a.x_m) * f,
        a.y_m + (b.y_m - a.y_m) * f,
        wrap_angle(a.yaw_rad + wrap_angle(b.yaw_rad - a.yaw_rad) * f),
    )


def _step_goto(model: PersonModel, s: BodyState, task: GoTo, cfg: HumanConfig, dt: float) -> BodyState:
    i = s.waypoint
    last = len(task.waypoints) - 1
    wx, wy = task.waypoints[i]
    d = math.hypot(wx - s.x_m, wy - s.y_m)
    while i < last and d < cfg.waypoint_tolerance_m:
        i += 1
        wx, wy = task.waypoints[i]
        d = math.hypot(wx - s.x_m, wy - s.y_m)
    if i == last and d <= max(ARRIVAL_TOLERANCE_M, s.speed_mps * dt) and s.speed_mps <= cfg.accel_mps2 * dt:
        return _moved(s, wx, wy, s.yaw_rad, 0.0, dt, model, HumanState.WALKING, _next(s))
    err = wrap_angle(math.atan2(wy - s.y_m, wx - s.x_m) - s.yaw_rad)
    turn = _clip(err, cfg.max_turn_rate_radps * dt)
    yaw = wrap_angle(s.yaw_rad + turn)
    v_des = task.speeds[i] * max(0.0, math.cos(err - turn))
    if i == last:
        # Brake at half the acceleration limit, so the speed follows the curve and ends near zero;
        # and no faster than a turning circle of half the remaining distance allows (v / w <= d / 2),
        # or a person who overshoots the point circles it for ever instead of stepping onto it.
        v_des = min(v_des, math.sqrt(cfg.accel_mps2 * max(d - ARRIVAL_TOLERANCE_M / 2.0, 0.0)))
        v_des = min(v_des, 0.5 * cfg.max_turn_rate_radps * d)
    speed = s.speed_mps + _clip(v_des - s.speed_mps, cfg.accel_mps2 * dt)
    step = min(speed * dt, d) if i == last else speed * dt
    x = s.x_m + step * math.cos(yaw)
    y = s.y_m + step * math.sin(yaw)
    return _moved(s, x, y, yaw, speed, dt, model, HumanState.WALKING, _stay(s, dt, i))


def _step_shuffle(model: PersonModel, s: BodyState, task: Shuffle, cfg: HumanConfig, dt: float) -> BodyState:
    dx, dy = task.x_m - s.x_m, task.y_m - s.y_m
    d = math.hypot(dx, dy)
    if d <= max(SHUFFLE_TOLERANCE_M, s.speed_mps * dt):
        return _moved(s, task.x_m, task.y_m, s.yaw_rad, 0.0, dt, model, HumanState.STANDING, _next(s))
    v_des = min(cfg.shuffle_speed_mps, math.sqrt(2.0 * cfg.accel_mps2 * d))
    speed = s.speed_mps + _clip(v_des - s.speed_mps, cfg.accel_mps2 * dt)
    step = min(speed * dt, d)
    x, y = s.x_m + dx / d * step, s.y_m + dy / d * step
    return _moved(s, x, y, s.yaw_rad, speed, dt, model, HumanState.STANDING, _stay(s, dt))


def _step_lower(model: PersonModel, s: BodyState, task: Lower, dt: float) -> BodyState:
    if s.task_time_s == 0.0 and s.gait.swing >= 0:
        # Let the last step land before the feet are planted for sitting.
        gait = step_gait(s.gait, s.x_m, s.y_m, s.yaw_rad, 0.0, 0.0, model.gait, dt)
        return BodyState(
            s.x_m, s.y_m, s.yaw_rad, 0.0, gait, HumanState.STANDING, s.task, 0.0, 0, s.step + 1, (0.0, 0.0)
        )
    u = (s.task_time_s + dt) / task.duration_s
    f = _smoothstep(u)
    pose = _lerp_pose(task.start, task.hips, f)
    if u >= 1.0 - TIME_EPS:
        return _frozen(s, task.hips, dt, HumanState.SITTING, task.seat_id, task.seat_height_m, 1.0, _next(s))
    return _frozen(s, pose, dt, HumanState.STANDING, None, task.seat_height_m, f, _stay(s, dt))


def _step_replay(model: PersonModel, s: BodyState, cfg: HumanConfig, dt: float) -> BodyState:
    path = model.path_xy_m
    assert path is not None
    k = min(s.step + 1, path.shape[0] - 1)
    x, y = float(path[k, 0]), float(path[k, 1])
    speed = math.hypot(x - s.x_m, y - s.y_m) / dt
    yaw = s.yaw_rad
    if speed > MOVING_HEADING_SPEED_MPS:
        err = wrap_angle(math.atan2(y - s.y_m, x - s.x_m) - yaw)
        yaw = wrap_angle(yaw + _clip(err, cfg.max_turn_rate_radps * dt))
    state = HumanState.WALKING if speed > WALKING_SPEED_MPS else HumanState.STANDING
    return _moved(s, x, y, yaw, speed, dt, model, state, _stay(s, dt))
