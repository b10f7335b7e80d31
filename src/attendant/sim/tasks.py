"""A person's script expanded into motion tasks: walk a path, turn, shuffle, lower, sit, rise, hold.

Sitting (paper Sec. IV-B): walk to the seat's approach pose, turn on the spot to face away
from the seat, shuffle back until the feet are where the seated shins will be
(``knee_forward_m`` ahead of the hips), then lower the torso onto the seat over
``sit_down_s``. Standing up reverses it. :mod:`attendant.sim.humans` steps through them.
"""

from __future__ import annotations

from dataclasses import dataclass

from attendant.sim.body import PersonParams
from attendant.sim.config import HumanConfig
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import Action, Sit, Stand, StandUp, Walk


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
