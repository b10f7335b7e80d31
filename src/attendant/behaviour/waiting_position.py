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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import skfmm
from numpy.typing import NDArray
from scipy import ndimage

from attendant.types import FloatArray, Pose2D, wrap_angle
from attendant.validation import require_non_negative
from attendant.world.furniture import Seat
from attendant.world.grid import FREE, OccupancyGrid

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class WaitingConfig:
    """Parameters of the waiting-position scores (paper's values where it gives them).

    Attributes:
        goal_distance_m: ``d_g``, preferred distance to the seated person (paper: 0.5 m, the
            touch screen within reach).
        social_distance_m: ``d_sd``, Hall's personal/social boundary (paper: 1.2 m).
        front_left_deg: ``th_FL``, bearing of the front-left approach from the person's front
            (deg, counter-clockwise). Woods et al. (2006) and the related Hertfordshire trials found
            that seated people dislike a frontal approach and prefer one from the front-left or
            front-right (with a slight, not strong, preference for the right); the paper takes both
            diagonals, and +-45 deg, halfway between front and side, is our choice of diagonal.
        front_right_deg: ``th_FR`` (deg), -45 by symmetry.
        s_ob_per_m2: ``s_ob`` (1/m^2); 8 makes ``f_ob`` 0.5 at 0.29 m and 0.9 at 0.54 m from an obstacle.
        s_d_per_m2: ``s_d`` (1/m^2); ln 2 / 0.2^2, so the distance term halves 0.2 m off ``d_g``.
        s_th_per_rad2: ``s_th`` (1/rad^2); ln 2 / (pi/8)^2, so the angle term halves 22.5 deg off
            the preferred bearing and is 1/16 straight in front of or beside the person.
        s_sd_per_m2: ``s_sd`` (1/m^2); 6.4 gives 0.77 at 1.0 m, 0.1 at 0.6 m and 1e-4 at a bystander.
        area_size_m: edge of the square candidate area centred on the target (m).
        robot_radius_m: radius of the robot's footprint: obstacles and seats are inflated by it (m).
        person_radius_m: radius of a person's body, also kept clear of the robot's footprint (m).
        near_tie_rel_tol: candidates within this fraction of the best score are "almost the same
            score" (paper, Sec. III-C-2-d) and compete on path length from the robot.
        strict_social_distance: keep outside every bystander's ``d_sd`` whenever a free, reachable
            candidate there exists (Eq. 3 alone only lowers the score).
        min_score: a candidate outside every bystander's ``d_sd`` counts for
            ``strict_social_distance`` only if its total score reaches this (so a far corner with
            a negligible score does not displace a good spot just inside ``d_sd``).
        require_line_of_sight: candidates must see the target: no occupied map cell on the
            segment between them, so the robot never waits behind a wall.
        reach_margin_m: margin around the candidate area and the robot within which paths are
            searched for reachability and path length (m).
        seed_search_radius_m: when the robot's own cell is not free (it stands within an
            inflated obstacle), paths start from the nearest free cell within this radius (m).
        path_pool_cells: block size (cells) of the fast-marching grid for path lengths, used
            only when ``path_pool_cells * resolution <= robot_radius_m`` (else 1, full resolution).
    """

    goal_distance_m: float = 0.5
    social_distance_m: float = 1.2
    front_left_deg: float = 45.0
    front_right_deg: float = -45.0
    s_ob_per_m2: float = 8.0
    s_d_per_m2: float = math.log(2.0) / 0.2**2
    s_th_per_rad2: float = math.log(2.0) / (math.pi / 8.0) ** 2
    s_sd_per_m2: float = 6.4
    area_size_m: float = 8.0
    robot_radius_m: float = 0.25
    person_radius_m: float = 0.2
    near_tie_rel_tol: float = 0.05
    strict_social_distance: bool = True
    min_score: float = 0.01
    require_line_of_sight: bool = True
    reach_margin_m: float = 1.0
    seed_search_radius_m: float = 0.5
    path_pool_cells: int = 2

    def __post_init__(self) -> None:
        positive = (
            "goal_distance_m",
            "social_distance_m",
            "s_ob_per_m2",
            "s_d_per_m2",
            "s_th_per_rad2",
            "s_sd_per_m2",
            "area_size_m",
            "robot_radius_m",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive and finite, got {value}")
        require_non_negative(self, "person_radius_m", "reach_margin_m", "seed_search_radius_m")
        for name in ("front_left_deg", "front_right_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and -180.0 <= value <= 180.0):
                raise ValueError(f"{name} must be in [-180, 180] deg, got {value}")
        if self.path_pool_cells < 1:
            raise ValueError(f"path_pool_cells must be >= 1, got {self.path_pool_cells}")
        if not 0.0 <= self.min_score < 1.0:
            raise ValueError(f"min_score must be in [0, 1), got {self.min_score}")
        if not 0.0 <= self.near_tie_rel_tol < 1.0:
            raise ValueError(f"near_tie_rel_tol must be in [0, 1), got {self.near_tie_rel_tol}")

    @property
    def position_reach_m(self) -> float:
        """Distance (m) from the target beyond which ``f_pos < 1e-12``: no candidate lies farther."""
        return self.goal_distance_m + math.sqrt(-math.log(1e-12) / self.s_d_per_m2)

    @property
    def obstacle_distance_cap_m(self) -> float:
        """Obstacle distance (m) beyond which ``f_ob`` is within 1e-6 of 1; distances are capped there."""
        return math.sqrt(-math.log(1e-6) / self.s_ob_per_m2)


@dataclass(frozen=True, eq=False)
class ScoreMaps:
    """The score maps over the searched window, for plotting and inspection.

    All arrays have shape ``(H, W)`` indexed ``[iy, ix]`` with ``iy`` growing with ``y``
    (like :class:`~attendant.world.grid.OccupancyGrid`); ``extent_m`` is
    ``(x_min, x_max, y_min, y_max)`` of the window's cell edges (m), ready for
    ``imshow(..., origin="lower", extent=extent_m)``.

    Attributes:
        f_ob: collision safety in ``[0, 1)``.
        f_pos: distance and approach angle to the target in ``(0, 1]``.
        f_sd: social distance to the others in ``(0, 1]``.
        total: ``f_ob * f_pos * f_sd``, zero outside ``candidates``.
        candidates: free, reachable cells inside the candidate area that the search kept.
        extent_m: window bounds (m).
    """

    f_ob: FloatArray
    f_pos: FloatArray
    f_sd: FloatArray
    total: FloatArray
    candidates: BoolArray
    extent_m: tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class WaitingPosition:
    """The outcome of one waiting-position search.

    Attributes:
        pose: where to wait, facing the target; when ``found`` is False, the robot's own pose
            (the fallback: hold position).
        score: total score ``f`` at ``pose`` (0 when not found).
        found: whether a free, reachable candidate was chosen.
        reason: one line saying why this pose was chosen or why the search fell back.
        maps: the score maps (None when the search could not start, e.g. target off the map).
    """

    pose: Pose2D
    score: float
    found: bool
    reason: str
    maps: ScoreMaps | None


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


@dataclass(frozen=True)
class _Window:
    """A rectangle of grid cells ``[iy0:iy1, ix0:ix1]`` and its cell-centre coordinates."""

    ix0: int
    ix1: int
    iy0: int
    iy1: int
    xs_m: FloatArray  # (1, W)
    ys_m: FloatArray  # (H, 1)

    def around(self, x_m: float, y_m: float, radius_m: float, res: float) -> tuple[slice, slice]:
        """Row and column slices of the window's cells within ``radius_m`` (square) of a point."""
        x0 = float(self.xs_m[0, 0]) - 0.5 * res
        y0 = float(self.ys_m[0, 0]) - 0.5 * res
        w, h = self.xs_m.shape[1], self.ys_m.shape[0]
        c0 = min(w, max(0, math.floor((x_m - radius_m - x0) / res)))
        c1 = min(w, max(0, math.ceil((x_m + radius_m - x0) / res)))
        r0 = min(h, max(0, math.floor((y_m - radius_m - y0) / res)))
        r1 = min(h, max(0, math.ceil((y_m + radius_m - y0) / res)))
        return slice(r0, r1), slice(c0, c1)

    @property
    def rows(self) -> slice:
        return slice(self.iy0, self.iy1)

    @property
    def cols(self) -> slice:
        return slice(self.ix0, self.ix1)


def _window(grid: OccupancyGrid, x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> _Window:
    res = grid.resolution_m
    ix0 = max(0, math.floor((x_lo - grid.origin.x_m) / res))
    ix1 = min(grid.width, math.ceil((x_hi - grid.origin.x_m) / res))
    iy0 = max(0, math.floor((y_lo - grid.origin.y_m) / res))
    iy1 = min(grid.height, math.ceil((y_hi - grid.origin.y_m) / res))
    xs = grid.origin.x_m + (np.arange(ix0, ix1, dtype=np.float64) + 0.5) * res
    ys = grid.origin.y_m + (np.arange(iy0, iy1, dtype=np.float64) + 0.5) * res
    return _Window(ix0, ix1, iy0, iy1, xs[None, :], ys[:, None])


def _segment_free(free: BoolArray, win: _Window, res: float, a_xy: FloatArray, b_xy: FloatArray) -> bool:
    """Whether the segment from ``a_xy`` to ``b_xy`` (m, shape ``(2,)``) stays on ``free`` cells."""
    length = float(np.hypot(*(b_xy - a_xy)))
    n = max(2, math.ceil(length / (0.5 * res)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = a_xy[None, :] + t * (b_xy - a_xy)[None, :]
    x0 = float(win.xs_m[0, 0]) - 0.5 * res
    y0 = float(win.ys_m[0, 0]) - 0.5 * res
    ix = np.floor((pts[:, 0] - x0) / res).astype(np.int64)
    iy = np.floor((pts[:, 1] - y0) / res).astype(np.int64)
    h, w = free.shape
    if ix.min() < 0 or iy.min() < 0 or ix.max() >= w or iy.max() >= h:
        return False
    return bool(free[iy, ix].all())


def travel_distance_m(passable: BoolArray, seed: tuple[int, int], res: float, pool: int) -> FloatArray:
    """Fast-marching path length (m) from cell ``seed`` ``(iy, ix)`` through ``passable`` cells.

    The passable mask ``(H, W)`` is first reduced to ``pool`` x ``pool`` blocks (a block is
    passable if any of its cells is); with the robot's inflation keeping every obstacle at
    least ``2 * robot_radius_m`` thick, this cannot open a wall as long as
    ``pool * res <= robot_radius_m``. Returns the block field ``(ceil(H / pool), ceil(W / pool))``,
    ``inf`` where unreachable (or everywhere, if the seed's block has no passable neighbour).
    """
    h, w = passable.shape
    ph, pw = -(-h // pool) * pool, -(-w // pool) * pool
    padded = np.zeros((ph, pw), dtype=bool)
    padded[:h, :w] = passable
    coarse = padded.reshape(ph // pool, pool, pw // pool, pool).any(axis=(1, 3))
    phi = np.ones(coarse.shape)
    phi[seed[0] // pool, seed[1] // pool] = -1.0
    try:
        travel = skfmm.distance(np.ma.MaskedArray(phi, ~coarse), dx=res * pool)
    except ValueError:
        return np.full(coarse.shape, np.inf)
    return np.asarray(np.ma.filled(travel, np.inf), dtype=np.float64)


def _view_limit_m(grid: OccupancyGrid, origin: Pose2D, bearings_rad: FloatArray, max_range_m: float) -> FloatArray:
    """Distance (m) to the first occupied map cell seen from ``origin`` along each bearing.

    Rays are cast every degree out to ``max_range_m`` in steps of half a cell (off-map counts
    as occupied). Occupied cells a ray starts in (a seat drawn into the map under the person)
    are passed through until its first free cell. ``bearings_rad`` (any shape) picks the
    nearest ray. Returns an array of that shape, ``inf`` where the ray hits nothing.
    """
    n_rays = 360
    res = grid.resolution_m
    radii = np.arange(0.0, max_range_m / res + 0.5, 0.5)  # cells
    angles = np.arange(n_rays) * (2.0 * math.pi / n_rays)
    fx = (origin.x_m - grid.origin.x_m) / res + np.cos(angles)[:, None] * radii[None, :]
    fy = (origin.y_m - grid.origin.y_m) / res + np.sin(angles)[:, None] * radii[None, :]
    on = (fx >= 0) & (fx < grid.width) & (fy >= 0) & (fy < grid.height)
    ix = np.clip(fx, 0, grid.width - 1).astype(np.intp)
    iy = np.clip(fy, 0, grid.height - 1).astype(np.intp)
    hit = grid.occupied[iy, ix] | ~on
    hit &= np.logical_or.accumulate(~hit, axis=1)
    first = np.where(hit.any(axis=1), radii[np.argmax(hit, axis=1)] * res, np.inf)
    k = np.rint(bearings_rad / (2.0 * math.pi / n_rays)).astype(np.int64) % n_rays
    return np.asarray(first[k], dtype=np.float64)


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
        win = _window(
            grid,
            min(target.x_m - half, robot.x_m - margin),
            max(target.x_m + half, robot.x_m + margin),
            min(target.y_m - half, robot.y_m - margin),
            max(target.y_m + half, robot.y_m + margin),
        )
        xs, ys = win.xs_m, win.ys_m
        extent = self._extent(win, res)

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

        free = (grid.data[win.rows, win.cols] == FREE) & (d_ob >= cfg.robot_radius_m) & clear_of_people
        in_area = (np.abs(xs - target.x_m) <= half) & (np.abs(ys - target.y_m) <= half) & (f_pos > 0.0)
        total_raw = f_ob * f_pos * f_sd

        seed = self._seed(free, xs, ys, res, robot)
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
            visible = np.zeros(d_ob.shape, dtype=bool)
            visible[box] = d_h[box] < _view_limit_m(grid, target, bearing, near_m)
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
                    visible[box] = d_h[box] < _view_limit_m(grid, target, bearing, reach_m)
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
        pick = self._nearest_by_path(ties, free & reachable, win, res, seed, pool)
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

    def _seed(
        self, free: BoolArray, xs: FloatArray, ys: FloatArray, res: float, robot: Pose2D
    ) -> tuple[int, int] | None:
        """The free cell ``(iy, ix)`` paths start from: the robot's own, else the nearest free one."""
        ix = math.floor((robot.x_m - (xs[0, 0] - 0.5 * res)) / res)
        iy = math.floor((robot.y_m - (ys[0, 0] - 0.5 * res)) / res)
        if 0 <= iy < free.shape[0] and 0 <= ix < free.shape[1] and free[iy, ix]:
            return (iy, ix)
        d = np.hypot(xs - robot.x_m, ys - robot.y_m)
        d = np.where(free, d, np.inf)
        k = int(np.argmin(d))
        if not math.isfinite(float(d.flat[k])) or float(d.flat[k]) > self.config.seed_search_radius_m:
            return None
        jy, jx = np.unravel_index(k, d.shape)
        return (int(jy), int(jx))

    @staticmethod
    def _extent(win: _Window, res: float) -> tuple[float, float, float, float]:
        return (
            float(win.xs_m[0, 0] - 0.5 * res),
            float(win.xs_m[0, -1] + 0.5 * res),
            float(win.ys_m[0, 0] - 0.5 * res),
            float(win.ys_m[-1, 0] + 0.5 * res),
        )

    @staticmethod
    def _nearest_by_path(
        ties: NDArray[np.intp], passable: BoolArray, win: _Window, res: float, seed: tuple[int, int], pool: int
    ) -> int:
        """The flat index among ``ties`` with the shortest path from ``seed`` through ``passable``.

        Straight-line lengths are exact for candidates whose segment to the seed is free; if a
        candidate nearer in straight line than the first such one exists, all ties are ranked by
        the fast-marching travel distance instead (on ``pool`` x ``pool`` blocks; ties within a
        block by straight-line length).
        """
        if ties.size == 1:
            return int(ties[0])
        iy, ix = np.unravel_index(ties, passable.shape)
        cx = win.xs_m[0, ix]
        cy = win.ys_m[iy, 0]
        sx, sy = float(win.xs_m[0, seed[1]]), float(win.ys_m[seed[0], 0])
        euclid = np.hypot(cx - sx, cy - sy)
        order = np.argsort(euclid, kind="stable")
        first = order[0]
        start = np.array([sx, sy])
        if _segment_free(passable, win, res, start, np.array([cx[first], cy[first]])):
            return int(ties[first])
        travel = travel_distance_m(passable, seed, res, pool)
        lengths = travel[iy // pool, ix // pool]
        return int(ties[np.lexsort((euclid, lengths))[0]])
