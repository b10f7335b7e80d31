"""Where to wait beside a seated person: the paper's score maps (Sec. III-C-2, Eq. 1-4).

Candidates are the map's own cells inside a square area centred on the seated target.
Each candidate ``x`` is scored by

* collision safety, **the text's intent** (higher far from obstacles):
  ``f_ob(x) = 1 - exp(-s_ob * d_ob(x)^2)``. Eq. (1) as printed, ``exp(-s_ob d^2)``, falls
  as the obstacle distance grows, the opposite of what the text asks for; its complement
  keeps the printed Gaussian shape and parameter. ``d_ob`` is the distance (m) from the
  candidate to the nearest map obstacle (blocked cell, unknown included) or registered
  seat footprint; people are not obstacles here (they are kept out of the free space, and
  the others enter through ``f_sd``).
* comfortable attendance, Eq. (2):
  ``f_pos(x) = exp(-s_d (d_h - d_g)^2) * max_k exp(-s_th wrap(th - th_k)^2)``, with ``d_h``
  the distance to the target, ``th`` the bearing of the candidate from the target's
  front (counter-clockwise positive, so the target's left is positive) and
  ``th_k`` the front-left and front-right angles.
* social distance, Eq. (3) for each other person ``o``, combined by the **product**
  (each person lowers the score independently):
  ``f_sd(x) = prod_o exp(-s_sd * max(d_sd - d_o(x), 0)^2)``.
* the total, Eq. (4): ``f = f_ob * f_pos * f_sd``.

Only free, reachable candidates count: the cell is free in the map, its centre is at
least ``robot_radius_m`` from every obstacle and seat and at least
``robot_radius_m + person_radius_m`` from every person (the target included), it is
connected (4-neighbour) to the robot's position through such cells, and (by default) it
sees the target, with no occupied map cell in between. With ``strict_social_distance``
the search keeps to candidates outside every bystander's ``d_sd`` whenever one with a
score of at least ``min_score`` exists. Among the candidates scoring at least
``(1 - near_tie_rel_tol)`` of the best, the one with the shortest path from the robot
wins: the straight-line length when the segment runs through free space (it is then the
shortest path), else the fast-marching travel distance through the free space.

Cost: no distance transform is computed per call (the map's cached Euclidean distance
transform is reused; seats and people are measured analytically, each only near
itself). ``f_pos`` and the view rays are evaluated only within
:attr:`WaitingConfig.position_reach_m` of the target (1.76 m by default), beyond which
``f_pos < 1e-12`` and so the total is 0; the view rays go out to ``d_g + 1 m`` first, and
further only when a cell beyond could still compete.

This module runs the search; its parts live beside it: the parameters and results
(:class:`WaitingConfig`, :class:`ScoreMaps`, :class:`WaitingPosition`) in
:mod:`attendant.behaviour.waiting_types`, the score terms of Eq. 1-3 in
:mod:`attendant.behaviour.waiting_scores`, and the cell window, line of sight and path
lengths in :mod:`attendant.behaviour.free_space`. All of them are importable from here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from attendant.behaviour.free_space import cell_window, nearest_by_path, seed_cell, travel_distance_m, view_limit_m
from attendant.behaviour.waiting_scores import bearing_from_front_rad, distance_to_seats_m, score_terms
from attendant.behaviour.waiting_types import BoolArray, ScoreMaps, WaitingConfig, WaitingPosition
from attendant.types import FloatArray, Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import FREE, OccupancyGrid

__all__ = [
    "BoolArray",
    "ScoreMaps",
    "WaitingConfig",
    "WaitingPosition",
    "WaitingPositionPlanner",
    "bearing_from_front_rad",
    "distance_to_seats_m",
    "travel_distance_m",
]


class WaitingPositionPlanner:
    """Chooses the waiting position beside a seated target (see the module docstring)."""

    def __init__(self, config: WaitingConfig | None = None) -> None:
        self.config = config if config is not None else WaitingConfig()

    def solve(
        self,
        grid: OccupancyGrid,
        seats: Sequence[Seat],
        target: Pose2D,
        others: Sequence[Pose2D],
        robot: Pose2D,
    ) -> WaitingPosition:
        """The best free, reachable waiting position around ``target``.

        Args:
            grid: the map (its cached distance transform is reused across calls).
            seats: registered seats; their footprints are obstacles.
            target: the seated target's position and facing (map frame).
            others: the other people's positions (map frame); non-finite ones are ignored.
            robot: the robot's pose (map frame).

        Returns:
            The chosen pose facing the target, or the robot's own pose with ``found=False`` and
            a reason (target or robot off the map, no free reachable candidate). Never raises for
            a bad scene.
        """
        cfg = self.config
        res = grid.resolution_m

        def hold(reason: str, maps: ScoreMaps | None = None) -> WaitingPosition:
            return WaitingPosition(robot, 0.0, False, reason, maps)

        for name, pose in (("target", target), ("robot", robot)):
            xy = np.array([[pose.x_m, pose.y_m]])
            if not (np.isfinite(xy).all() and math.isfinite(pose.yaw_rad)):
                return hold(f"{name} pose is not finite: holding position")
            if not grid.inside(xy)[0]:
                return hold(f"{name} at ({pose.x_m:.2f}, {pose.y_m:.2f}) m is outside the map: holding position")
        people = [p for p in others if math.isfinite(p.x_m) and math.isfinite(p.y_m)]

        half = cfg.area_size_m / 2.0
        margin = cfg.reach_margin_m
        win = cell_window(
            grid,
            min(target.x_m - half, robot.x_m - margin),
            max(target.x_m + half, robot.x_m + margin),
            min(target.y_m - half, robot.y_m - margin),
            max(target.y_m + half, robot.y_m + margin),
        )
        xs, ys = win.xs_m, win.ys_m
        extent = win.extent_m(res)
        terms = score_terms(grid, seats, target, people, win, cfg)
        f_ob, f_pos, f_sd = terms.f_ob, terms.f_pos, terms.f_sd
        d_h, box, th, outside_sd = terms.d_h_m, terms.box, terms.th_rad, terms.outside_sd
        reach_m = cfg.position_reach_m

        free = (grid.data[win.rows, win.cols] == FREE) & (terms.d_ob_m >= cfg.robot_radius_m) & terms.clear_of_people
        in_area = (np.abs(xs - target.x_m) <= half) & (np.abs(ys - target.y_m) <= half) & (f_pos > 0.0)
        total_raw = f_ob * f_pos * f_sd

        seed = seed_cell(free, win, res, robot, cfg.seed_search_radius_m)
        if seed is None:
            maps = ScoreMaps(f_ob, f_pos, f_sd, np.zeros_like(total_raw), np.zeros_like(free), extent)
            return hold("the robot has no free cell around it: holding position", maps)
        labels, _ = ndimage.label(free)
        reachable = labels == labels[seed]
        base = reachable & in_area
        if cfg.require_line_of_sight:
            # Cast view rays only as far as scores can matter first; go the whole way only if an
            # unchecked cell farther out could still be the best, a near-tie or socially better.
            bearing = th + target.yaw_rad
            near_m = min(reach_m, cfg.goal_distance_m + 1.0)
            near = d_h <= near_m
            visible = np.zeros(f_ob.shape, dtype=bool)
            visible[box] = d_h[box] < view_limit_m(grid, target, bearing, near_m)
            candidates, strict, best = self._restrict(base & near & visible, outside_sd, total_raw)
            searched = f" within {near_m:.1f} m"
            rest = base & ~near
            if rest.any():
                rest_best = float(total_raw[rest].max())
                social = (
                    not strict
                    and cfg.strict_social_distance
                    and bool((rest & outside_sd & (total_raw >= cfg.min_score)).any())
                )
                if best <= 0.0 or rest_best >= best * (1.0 - cfg.near_tie_rel_tol) or social:
                    visible[box] = d_h[box] < view_limit_m(grid, target, bearing, reach_m)
                    candidates, strict, best = self._restrict(base & visible, outside_sd, total_raw)
                    searched = ""
        else:
            candidates, strict, best = self._restrict(base, outside_sd, total_raw)
            searched = ""
        total = np.where(candidates, total_raw, 0.0)
        maps = ScoreMaps(f_ob, f_pos, f_sd, total, candidates, extent)
        if best <= 0.0:
            return hold(
                "no free candidate reachable from the robot in the area around the target: holding position", maps
            )

        ties = np.flatnonzero(total >= best * (1.0 - cfg.near_tie_rel_tol))
        pool = cfg.path_pool_cells if cfg.path_pool_cells * res <= cfg.robot_radius_m else 1
        pick = nearest_by_path(ties, free & reachable, win, res, seed, pool)
        iy, ix = np.unravel_index(pick, total.shape)
        x, y = float(xs[0, ix]), float(ys[iy, 0])
        pose = Pose2D(x, y, math.atan2(target.y_m - y, target.x_m - x))
        side = "left" if bearing_from_front_rad(target, x, y) > 0 else "right"
        reason = (
            f"front-{side}: best of {int(candidates.sum())} candidates{searched}; {len(ties)} within "
            f"{cfg.near_tie_rel_tol:.0%} of the best, the nearest by path taken"
        )
        if cfg.strict_social_distance and people and not strict:
            reason += f"; no candidate outside {cfg.social_distance_m} m of every bystander"
        return WaitingPosition(pose, float(total[iy, ix]), True, reason, maps)

    def _restrict(
        self, candidates: BoolArray, outside_sd: BoolArray, total_raw: FloatArray
    ) -> tuple[BoolArray, bool, float]:
        """Apply the strict social-distance rule; return the candidates, whether it applied, the best score."""
        cfg = self.config
        strict = cfg.strict_social_distance and bool((candidates & outside_sd & (total_raw >= cfg.min_score)).any())
        if strict:
            candidates = candidates & outside_sd
        best = float(total_raw[candidates].max()) if candidates.any() else 0.0
        return candidates, strict, best
