"""Robot-aware walking: people keep a comfortable distance from the robot, each other and the walls.

A social-force model (Helbing & Molnar 1995) in its quasi-static form: a walker heading for
their next waypoint at their preferred speed ``v0`` along the unit vector ``e`` wants the
velocity

    v = v0 e + tau * (sum_j f_j + f_wall),       |v| <= v0,

the steady state of Helbing's relaxation ``dv/dt = (v0 e - v) / tau + sum f``. The walker's
own turn-rate and acceleration limits (:mod:`attendant.sim.humans`) then steer them towards
``v``. Each neighbour ``j`` (the robot, another person) pushes with

    f_j = A exp((r_j - d_j) / B) n_j w(phi_j),   w(phi) = lam + (1 - lam) (1 + cos phi) / 2,

``d_j`` the distance between centres, ``r_j`` the sum of the radii and the comfort margin kept
from that kind of neighbour, ``n_j`` the unit vector from the neighbour to the walker, ``phi_j``
the angle between the walker's heading and the direction to the neighbour (those behind count
``lam`` as much); a neighbour in front also pushes sideways, ``evasion * f_j max(cos phi_j, 0)``
at right angles to the heading, away from the side it is on (to the right when dead ahead), so
that a walker passes instead of halting where the push balances their drive. Anticipation: ``d_j`` and ``n_j`` are taken at the closer of now and
``lookahead_s`` ahead at both parties' current velocities, so a walker sidesteps a robot coming
at them before it is close. The walls push with ``A_w exp(-c / B_w)`` along the gradient of the
map's clearance ``c`` (m).

No maintained library fits the simulator: pysocialforce 1.1.2 (last release 2020) integrates
its own agents towards its own goals, which would replace the scripted walk, sit and stand-up
model; this is the model's one equation on the simulator's own state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray
from attendant.validation import require_non_negative, require_positive


@dataclass(frozen=True)
class SocialConfig:
    """The social force's constants (SI units).

    ``strength_mps2`` ``A`` and ``range_m`` ``B`` of the neighbour force; ``robot_comfort_m`` /
    ``person_comfort_m``: the free space a walker keeps beyond contact from the robot / another
    person; ``anisotropy`` ``lam`` in [0, 1]; ``relaxation_s`` ``tau``; ``lookahead_s``: the
    anticipation horizon; ``view_m``: neighbours farther than this are ignored; the wall force's
    ``wall_strength_mps2`` ``A_w`` and ``wall_range_m`` ``B_w``; ``evasion``: the sideways share of the
    push of a neighbour in front (a walker facing a robot head-on steps aside, to their right,
    instead of stopping where the push balances their drive); ``arrival_fade_m``: within this
    distance of the end of their walk the push fades linearly to nothing (:func:`arrival_fade`):
    a person stepping up to a seat, or to where they stop, does not keep off a robot standing
    1 m away, and with the full push they stood for ever a few centimetres short of the spot,
    where the push balanced their braking drive (a sixth of robot-aware walks to a free-standing
    chair never ended in a sitting).
    """

    strength_mps2: float = 3.0
    range_m: float = 0.3
    robot_comfort_m: float = 0.4
    person_comfort_m: float = 0.15
    anisotropy: float = 0.3
    relaxation_s: float = 0.5
    lookahead_s: float = 0.6
    view_m: float = 4.0
    wall_strength_mps2: float = 2.0
    wall_range_m: float = 0.15
    evasion: float = 0.6
    arrival_fade_m: float = 0.6

    def __post_init__(self) -> None:
        require_positive(self, "strength_mps2", "range_m", "relaxation_s", "view_m", "wall_range_m")
        require_non_negative(
            self,
            "robot_comfort_m",
            "person_comfort_m",
            "lookahead_s",
            "wall_strength_mps2",
            "evasion",
            "arrival_fade_m",
        )
        if not 0.0 <= self.anisotropy <= 1.0:
            raise ValueError(f"anisotropy must be in [0, 1], got {self.anisotropy}")


@dataclass(frozen=True, eq=False)
class Neighbours:
    """What a walker steers around: centres ``xy_m`` ``(K, 2)``, velocities ``velocity_mps`` ``(K, 2)``,
    and the distance ``reach_m`` ``(K,)`` at which each starts to be too close (its radius plus
    the walker's comfort margin for its kind)."""

    xy_m: FloatArray
    velocity_mps: FloatArray
    reach_m: FloatArray


def arrival_fade(remaining_m: float, cfg: SocialConfig) -> float:
    """The share (0-1) of the social push a walker ``remaining_m`` from the end of their walk still feels."""
    if cfg.arrival_fade_m <= 0.0:
        return 1.0
    return min(1.0, max(0.0, remaining_m / cfg.arrival_fade_m))


Clearance = Callable[[float, float], float]
"""The map's clearance (m) at a point ``(x_m, y_m)``: distance to the nearest occupied cell."""


def social_velocity(
    x_m: float,
    y_m: float,
    heading_rad: float,
    preferred_mps: tuple[float, float],
    own_velocity_mps: tuple[float, float],
    own_radius_m: float,
    neighbours: Neighbours,
    clearance: Clearance | None,
    cfg: SocialConfig,
) -> tuple[float, float]:
    """The velocity ``(vx, vy)`` (m/s) a walker at ``(x_m, y_m)`` wants (the module docstring's ``v``).

    ``preferred_mps``: ``v0 e``, towards the next waypoint at the preferred speed;
    ``own_velocity_mps``: the walker's velocity now, for anticipation; ``own_radius_m``: their
    body's radius. The result is never faster than ``|v0 e|``.
    """
    fx, fy = 0.0, 0.0
    if neighbours.xy_m.shape[0]:
        rel = np.array([x_m, y_m]) - neighbours.xy_m  # (K, 2): from each neighbour to the walker
        rel_vel = np.asarray(own_velocity_mps) - neighbours.velocity_mps
        ahead = rel + cfg.lookahead_s * rel_vel
        d_now = np.hypot(rel[:, 0], rel[:, 1])
        d_ahead = np.hypot(ahead[:, 0], ahead[:, 1])
        use_ahead = d_ahead < d_now
        vec = np.where(use_ahead[:, None], ahead, rel)
        dist = np.maximum(np.minimum(d_now, d_ahead), 1e-6)
        seen = d_now < cfg.view_m
        if seen.any():
            n = vec[seen] / dist[seen, None]
            reach = neighbours.reach_m[seen] + own_radius_m
            magnitude = cfg.strength_mps2 * np.exp((reach - dist[seen]) / cfg.range_m)
            # phi: between the heading and the direction to the neighbour (-n)
            cos_phi = -(n[:, 0] * math.cos(heading_rad) + n[:, 1] * math.sin(heading_rad))
            weight = cfg.anisotropy + (1.0 - cfg.anisotropy) * 0.5 * (1.0 + cos_phi)
            fx += float(np.sum(magnitude * weight * n[:, 0]))
            fy += float(np.sum(magnitude * weight * n[:, 1]))
            # evasion: sideways, away from the neighbour's side of the heading (to the right
            # when dead ahead), in proportion to how much it is in front
            hx, hy = math.cos(heading_rad), math.sin(heading_rad)
            left_of_heading = hx * (-n[:, 1]) - hy * (-n[:, 0]) > -1e-9  # neighbour on the left or ahead
            side = np.where(left_of_heading, -1.0, 1.0)  # -1: push to the right
            sideways = cfg.evasion * magnitude * np.maximum(cos_phi, 0.0) * side
            fx += float(np.sum(sideways * -hy))
            fy += float(np.sum(sideways * hx))
    if clearance is not None and cfg.wall_strength_mps2 > 0.0:
        c = clearance(x_m, y_m)
        if c < own_radius_m + 5.0 * cfg.wall_range_m:
            h = 0.05
            gx = (clearance(x_m + h, y_m) - clearance(x_m - h, y_m)) / (2.0 * h)
            gy = (clearance(x_m, y_m + h) - clearance(x_m, y_m - h)) / (2.0 * h)
            g = math.hypot(gx, gy)
            if g > 1e-9:
                push = cfg.wall_strength_mps2 * math.exp(-(c - own_radius_m) / cfg.wall_range_m)
                fx += push * gx / g
                fy += push * gy / g
    vx = preferred_mps[0] + cfg.relaxation_s * fx
    vy = preferred_mps[1] + cfg.relaxation_s * fy
    v0 = math.hypot(*preferred_mps)
    speed = math.hypot(vx, vy)
    if speed > v0 > 0.0:
        vx, vy = vx * v0 / speed, vy * v0 / speed
    elif v0 == 0.0:
        return 0.0, 0.0
    return vx, vy
