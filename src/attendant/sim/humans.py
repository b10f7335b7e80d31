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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from attendant.sim.body import PersonParams, sample_params, torso_outline
from attendant.sim.config import HumanConfig
from attendant.sim.gait import GaitParams, GaitState, rest_feet, step_gait
from attendant.sim.social import Clearance, Neighbours, arrival_fade, social_velocity
from attendant.sim.tasks import GoTo, Lower, Rise, Seated, Shuffle, Task, TurnTo, plan_tasks
from attendant.types import FloatArray, HumanState, Pose2D, wrap_angle
from attendant.world.furniture import Seat
from attendant.world.scenario import PersonSpec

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


@dataclass(frozen=True, eq=False)
class PersonModel:
    """Everything about a person that stays fixed through an episode.

    ``path_xy_m`` ``(T, 2)``: a replayed pedestrian's position at every step (None for a
    scripted person). ``aware``: the person keeps their distance from the robot, the others
    and the walls while walking (:mod:`attendant.sim.social`); otherwise they walk their
    script blind to the robot. ``torso_local_xy_m`` ``(V, 2)``: the torso outline in the body frame
    (x forward), clockwise so that its outside is on the left of each edge.
    """

    person_id: str
    is_target: bool
    params: PersonParams
    tasks: tuple[Task, ...]
    torso_local_xy_m: FloatArray
    path_xy_m: FloatArray | None = None
    aware: bool = False

    @property
    def gait(self) -> GaitParams:
        """The gait parameters."""
        return GaitParams(self.params.step_frequency_hz, self.params.leg_spacing_m)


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


def episode_streams(seed: int) -> tuple[np.random.SeedSequence, np.random.SeedSequence, np.random.SeedSequence]:
    """The three independent random streams of an episode of ``seed``: people, laser noise, odometry noise."""
    people, laser, odometry = np.random.SeedSequence(seed).spawn(3)
    return people, laser, odometry


def draw_people(
    scenario_people: Sequence[PersonSpec],
    seats: Sequence[Seat],
    cfg: HumanConfig,
    rng: np.random.Generator,
    paths: Mapping[str, FloatArray] | None = None,
) -> tuple[PersonModel, ...]:
    """Each person of ``scenario_people`` (the target first) drawn from ``rng`` in order.

    A person with a replayed path in ``paths`` (``(T, 2)`` m, by person id) follows it and has
    no script tasks; everyone else walks and sits by their script.
    """
    by_id = {s.seat_id: s for s in seats}
    models = []
    for i, spec in enumerate(scenario_people):
        params = sample_params(spec, cfg, rng)
        path = None if paths is None else paths.get(spec.person_id)
        models.append(
            PersonModel(
                person_id=spec.person_id,
                is_target=i == 0,
                params=params,
                tasks=plan_tasks(spec.script, by_id, params, cfg) if path is None else (),
                torso_local_xy_m=torso_outline(
                    params.torso_half_width_m, params.torso_half_depth_m, cfg.torso_vertices
                ),
                path_xy_m=path,
                aware=spec.aware and path is None,
            )
        )
    return tuple(models)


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


@dataclass(frozen=True, eq=False)
class Surroundings:
    """What a robot-aware walker steers around this step: neighbours and the map's clearance."""

    neighbours: Neighbours
    clearance: Clearance | None


def step_person(
    model: PersonModel, s: BodyState, cfg: HumanConfig, dt_s: float, around: Surroundings | None = None
) -> BodyState:
    """Advance one person by ``dt_s`` (pure: returns the new state).

    ``around``: for a robot-aware person (``model.aware``), what they keep their distance from
    while walking; ignored for everyone else.
    """
    if model.path_xy_m is not None:
        return _step_replay(model, s, cfg, dt_s)
    if s.task >= len(model.tasks):
        return _hold(model, s, dt_s, math.inf)
    task = model.tasks[s.task]
    if isinstance(task, GoTo):
        return _step_goto(model, s, task, cfg, dt_s, around if model.aware else None)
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


def _step_goto(
    model: PersonModel, s: BodyState, task: GoTo, cfg: HumanConfig, dt: float, around: Surroundings | None
) -> BodyState:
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
    heading = math.atan2(wy - s.y_m, wx - s.x_m)
    preferred = task.speeds[i]
    fade = arrival_fade(d, cfg.social) if i == last else 1.0
    if around is not None and fade > 0.0:
        vx, vy = social_velocity(
            s.x_m,
            s.y_m,
            s.yaw_rad,
            (preferred * math.cos(heading), preferred * math.sin(heading)),
            s.velocity_xy_mps,
            model.params.torso_half_width_m,
            around.neighbours,
            around.clearance,
            cfg.social,
        )
        # near the end of the walk the push fades: they step onto their spot (arrival_fade)
        vx = fade * vx + (1.0 - fade) * preferred * math.cos(heading)
        vy = fade * vy + (1.0 - fade) * preferred * math.sin(heading)
        preferred = math.hypot(vx, vy)
        heading = math.atan2(vy, vx) if preferred > 1e-9 else heading
    err = wrap_angle(heading - s.yaw_rad)
    turn = _clip(err, cfg.max_turn_rate_radps * dt)
    yaw = wrap_angle(s.yaw_rad + turn)
    v_des = preferred * max(0.0, math.cos(err - turn))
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
