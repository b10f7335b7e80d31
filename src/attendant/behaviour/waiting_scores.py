"""The waiting-position score terms over a window of map cells (Sec. III-C-2, Eq. 1-3).

:func:`score_terms` evaluates, on every cell centre of a :class:`~attendant.behaviour.free_space.CellWindow`,

* collision safety ``f_ob = 1 - exp(-s_ob d_ob^2)`` (Eq. 1, the text's intent), with ``d_ob``
  the distance (m) to the nearest map obstacle or seat footprint;
* comfortable attendance ``f_pos`` (Eq. 2): distance to the target near ``d_g`` and the
  better of the front-left and front-right approaches;
* social distance ``f_sd`` (Eq. 3), the product over the other people;

and the masks the search needs besides (clear of every person's body, outside every
bystander's ``d_sd``). The formulas and the reasons for their forms are in
:mod:`attendant.behaviour.waiting_position`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.behaviour.free_space import CellWindow
from attendant.behaviour.waiting_types import BoolArray, WaitingConfig
from attendant.types import FloatArray, Pose2D, wrap_angle
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid


def bearing_from_front_rad(person: Pose2D, x_m: float, y_m: float) -> float:
    """Bearing (rad, in ``[-pi, pi)``) of a point from a person's front; positive on their left."""
    return wrap_angle(math.atan2(y_m - person.y_m, x_m - person.x_m) - person.yaw_rad)


def distance_to_seats_m(xs_m: FloatArray, ys_m: FloatArray, seats: Sequence[Seat]) -> FloatArray:
    """Distance (m) from points to the nearest seat footprint (0 inside one).

    Args:
        xs_m: x of the points, any shape broadcastable with ``ys_m``.
        ys_m: y of the points.
        seats: the seat rectangles.

    Returns:
        Distances with the broadcast shape; ``inf`` everywhere when there are no seats.
    """
    shape = np.broadcast_shapes(np.shape(xs_m), np.shape(ys_m))
    out = np.full(shape, np.inf)
    for seat in seats:
        c, s = math.cos(seat.pose.yaw_rad), math.sin(seat.pose.yaw_rad)
        dx = xs_m - seat.pose.x_m
        dy = ys_m - seat.pose.y_m
        along = np.maximum(np.abs(c * dx + s * dy) - seat.depth_m / 2.0, 0.0)
        across = np.maximum(np.abs(-s * dx + c * dy) - seat.width_m / 2.0, 0.0)
        np.minimum(out, np.hypot(along, across), out=out)
    return out


@dataclass(frozen=True, eq=False)
class ScoreTerms:
    """The score terms and masks over a window; arrays ``(H, W)`` unless noted.

    Attributes:
        f_ob: collision safety in ``[0, 1)`` (Eq. 1).
        f_pos: distance and approach angle to the target in ``[0, 1]`` (Eq. 2); 0 beyond
            :attr:`~attendant.behaviour.waiting_types.WaitingConfig.position_reach_m`.
        f_sd: social distance to the others in ``(0, 1]`` (Eq. 3).
        d_ob_m: distance (m) to the nearest map obstacle or seat footprint, capped at
            :attr:`~attendant.behaviour.waiting_types.WaitingConfig.obstacle_distance_cap_m`.
        d_h_m: distance (m) to the target inside ``box``, ``inf`` outside it.
        box: row and column slices of the cells within ``position_reach_m`` (square) of the target.
        th_rad: bearing (rad, in ``[-pi, pi]``) of each cell of ``box`` from the target's front,
            counter-clockwise; shape that of ``d_h_m[box]``.
        clear_of_people: cells at least ``robot_radius_m + person_radius_m`` from every person,
            the target included.
        outside_sd: cells at least ``social_distance_m`` from every other person.
    """

    f_ob: FloatArray
    f_pos: FloatArray
    f_sd: FloatArray
    d_ob_m: FloatArray
    d_h_m: FloatArray
    box: tuple[slice, slice]
    th_rad: FloatArray
    clear_of_people: BoolArray
    outside_sd: BoolArray


def score_terms(
    grid: OccupancyGrid,
    seats: Sequence[Seat],
    target: Pose2D,
    people: Sequence[Pose2D],
    win: CellWindow,
    cfg: WaitingConfig,
) -> ScoreTerms:
    """Eq. (1)-(3) on the cell centres of ``win``.

    Args:
        grid: the map (its cached distance transform is reused).
        seats: registered seats; their footprints are obstacles.
        target: the seated target's position and facing (map frame).
        people: the other people's positions (map frame), all finite.
        win: the window of ``grid`` to score.
        cfg: the score parameters.
    """
    res = grid.resolution_m
    xs, ys = win.xs_m, win.ys_m

    # Eq. (1), the text's intent: distance to the nearest map obstacle or seat edge, capped
    # where f_ob has saturated (so that seats are measured only near them).
    cap = cfg.obstacle_distance_cap_m
    d_ob = np.minimum(grid.distance_m[win.rows, win.cols] - 0.5 * res, cap)
    np.maximum(d_ob, 0.0, out=d_ob)
    for seat in seats:
        reach = math.hypot(seat.width_m, seat.depth_m) / 2.0 + cap
        rows, cols = win.around(seat.pose.x_m, seat.pose.y_m, reach, res)
        sub = d_ob[rows, cols]
        np.minimum(sub, distance_to_seats_m(xs[:, cols], ys[rows, :], [seat]), out=sub)
    f_ob = np.multiply(d_ob, d_ob)
    f_ob *= -cfg.s_ob_per_m2
    np.expm1(f_ob, out=f_ob)
    np.negative(f_ob, out=f_ob)  # 1 - exp(-s_ob d^2), in place

    # Eq. (2): distance near d_g and the better of the two diagonal approaches; the bearing
    # is measured in the target's frame, so it is already in [-pi, pi]. Computed only within
    # position_reach_m of the target: farther out f_pos < 1e-12 and is taken as 0.
    reach_m = cfg.position_reach_m
    box = win.around(target.x_m, target.y_m, reach_m, res)
    bx = xs[:, box[1]] - target.x_m
    by = ys[box[0], :] - target.y_m
    d_h = np.full(d_ob.shape, np.inf)
    d_h[box] = np.sqrt(bx * bx + by * by)
    c, s = math.cos(target.yaw_rad), math.sin(target.yaw_rad)
    th = np.arctan2(c * by - s * bx, c * bx + s * by)  # (box rows, box cols)
    ang = np.full(th.shape, np.inf)
    for preferred_deg in (cfg.front_left_deg, cfg.front_right_deg):
        off = np.abs(th - math.radians(preferred_deg))
        np.minimum(ang, np.minimum(off, 2.0 * math.pi - off), out=ang)
    f_pos = np.zeros(d_ob.shape)
    f_pos[box] = np.exp(-cfg.s_d_per_m2 * (d_h[box] - cfg.goal_distance_m) ** 2 - cfg.s_th_per_rad2 * ang**2)
    f_pos[d_h > reach_m] = 0.0

    # Eq. (3) per bystander, multiplied (computed only within d_sd of each), and the body
    # clearance of every person.
    body = cfg.robot_radius_m + cfg.person_radius_m
    clear_of_people = d_h >= body
    f_sd = np.ones(d_ob.shape)
    outside_sd = np.ones(d_ob.shape, dtype=bool)
    for p in people:
        rows, cols = win.around(p.x_m, p.y_m, max(cfg.social_distance_m, body), res)
        ox = xs[:, cols] - p.x_m
        oy = ys[rows, :] - p.y_m
        d_o = np.sqrt(ox * ox + oy * oy)
        f_sd[rows, cols] *= np.exp(-cfg.s_sd_per_m2 * np.maximum(cfg.social_distance_m - d_o, 0.0) ** 2)
        clear_of_people[rows, cols] &= d_o >= body
        outside_sd[rows, cols] &= d_o >= cfg.social_distance_m

    return ScoreTerms(f_ob, f_pos, f_sd, d_ob, d_h, box, th, clear_of_people, outside_sd)
