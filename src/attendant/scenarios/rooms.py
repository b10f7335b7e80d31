"""Maps for generated scenarios: corridors with L-turns and T-junctions, halls, clutter, niches (doors: :mod:`~attendant.scenarios.doors`).

Everything is drawn on a :class:`Canvas`, a boolean occupancy image at
:data:`RESOLUTION_M` per cell (``True`` occupied), indexed ``[iy, ix]`` with ``iy`` growing
with ``y`` like :class:`~attendant.world.grid.OccupancyGrid`. A canvas starts solid; rooms
are carved out of it, so whatever is not a room is wall. A :class:`Corridor` is a chain of
axis-aligned legs of one width, addressed by the arc length ``s`` (m) along its centreline
and a lateral offset (m, + to the left of the direction of travel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.world.grid import FREE, OCCUPIED, OccupancyGrid

RESOLUTION_M = 0.05
"""Cell size of every generated map (m)."""
WALL_M = 0.2
"""Thickness of the solid border around the carved rooms (m)."""


def snap(value_m: float) -> float:
    """``value_m`` rounded to a whole number of millimetres (m): what a scenario file keeps."""
    return round(float(value_m), 3)


class Canvas:
    """A boolean occupancy image being drawn, ``(H, W)`` cells of :data:`RESOLUTION_M`, ``True`` occupied.

    The origin of the map (the lower-left corner of cell ``[0, 0]``) is ``(0, 0)``.
    """

    def __init__(self, width_m: float, height_m: float) -> None:
        self.width = max(1, round(width_m / RESOLUTION_M))
        self.height = max(1, round(height_m / RESOLUTION_M))
        self.occupied: NDArray[np.bool_] = np.ones((self.height, self.width), dtype=bool)

    @property
    def size_m(self) -> tuple[float, float]:
        """``(width, height)`` of the map (m)."""
        return (self.width * RESOLUTION_M, self.height * RESOLUTION_M)

    def _span(self, lo_m: float, hi_m: float, n: int) -> slice:
        return slice(max(0, round(lo_m / RESOLUTION_M)), min(n, round(hi_m / RESOLUTION_M)))

    def set_rect(self, x0_m: float, y0_m: float, x1_m: float, y1_m: float, occupied: bool) -> None:
        """Mark the axis-aligned rectangle ``[x0, x1] x [y0, y1]`` (m, snapped to cells) occupied or free."""
        xs = self._span(min(x0_m, x1_m), max(x0_m, x1_m), self.width)
        ys = self._span(min(y0_m, y1_m), max(y0_m, y1_m), self.height)
        self.occupied[ys, xs] = occupied

    def carve(self, x0_m: float, y0_m: float, x1_m: float, y1_m: float) -> None:
        """Free the rectangle ``[x0, x1] x [y0, y1]`` (m): part of a room."""
        self.set_rect(x0_m, y0_m, x1_m, y1_m, False)

    def _cells_near(self, cx_m: float, cy_m: float, reach_m: float) -> tuple[slice, slice, NDArray[np.float64]]:
        """The window of cells within ``reach_m`` of a point, and their centres ``(h, w, 2)`` (m)."""
        xs = self._span(cx_m - reach_m, cx_m + reach_m + RESOLUTION_M, self.width)
        ys = self._span(cy_m - reach_m, cy_m + reach_m + RESOLUTION_M, self.height)
        gx = (np.arange(xs.start, xs.stop) + 0.5) * RESOLUTION_M
        gy = (np.arange(ys.start, ys.stop) + 0.5) * RESOLUTION_M
        centres = np.stack(np.meshgrid(gx, gy), axis=-1)
        return ys, xs, centres

    def block_disc(self, cx_m: float, cy_m: float, radius_m: float) -> None:
        """Mark a disc (a plant, a bin, a round pillar) occupied; centre and radius in m."""
        ys, xs, c = self._cells_near(cx_m, cy_m, radius_m)
        inside = np.hypot(c[..., 0] - cx_m, c[..., 1] - cy_m) <= radius_m
        self.occupied[ys, xs] |= inside

    def block_box(self, cx_m: float, cy_m: float, length_m: float, width_m: float, yaw_rad: float) -> None:
        """Mark a rectangle (a table, a square pillar) occupied: centre (m), size (m), heading of its length (rad)."""
        ys, xs, c = self._cells_near(cx_m, cy_m, math.hypot(length_m, width_m) / 2.0)
        self.occupied[ys, xs] |= box_contains(c, cx_m, cy_m, length_m, width_m, yaw_rad)

    def grid(self) -> OccupancyGrid:
        """The drawing as an :class:`OccupancyGrid` (``0`` free, ``100`` occupied), origin ``(0, 0)``."""
        data = np.where(self.occupied, OCCUPIED, FREE).astype(np.int8)
        return OccupancyGrid(np.ascontiguousarray(data), RESOLUTION_M)


def box_contains(
    xy_m: NDArray[np.float64], cx_m: float, cy_m: float, length_m: float, width_m: float, yaw_rad: float
) -> NDArray[np.bool_]:
    """Whether each point ``(..., 2)`` (m) lies in the rectangle of centre, size (m) and heading (rad)."""
    dx, dy = xy_m[..., 0] - cx_m, xy_m[..., 1] - cy_m
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    along, across = c * dx + s * dy, -s * dx + c * dy
    return np.asarray((np.abs(along) <= length_m / 2.0) & (np.abs(across) <= width_m / 2.0))


@dataclass(frozen=True)
class Leg:
    """One straight, axis-aligned piece of a corridor's centreline, from ``start`` to ``end`` (m)."""

    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def length_m(self) -> float:
        """Length of the leg (m)."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def heading_rad(self) -> float:
        """Direction of travel along the leg (rad)."""
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])


@dataclass(frozen=True)
class Corridor:
    """A corridor of ``width_m`` along a chain of legs (the centreline), plus side branches (T-junctions).

    ``legs`` follow one another (each starts where the previous ended); ``branches`` are
    stubs off the side, carved but not part of the centreline.
    """

    width_m: float
    legs: tuple[Leg, ...]
    branches: tuple[Leg, ...] = ()

    @property
    def length_m(self) -> float:
        """Length of the centreline (m)."""
        return sum(leg.length_m for leg in self.legs)

    def _locate(self, s_m: float) -> tuple[Leg, float]:
        s = min(max(s_m, 0.0), self.length_m)
        for leg in self.legs:
            if s <= leg.length_m or leg is self.legs[-1]:
                return leg, min(s, leg.length_m)
            s -= leg.length_m
        raise AssertionError("unreachable")

    def point(self, s_m: float, lateral_m: float = 0.0) -> tuple[float, float]:
        """The point ``s_m`` along the centreline, ``lateral_m`` to the left of travel (m)."""
        leg, s = self._locate(s_m)
        h = leg.heading_rad
        return (
            leg.start[0] + s * math.cos(h) - lateral_m * math.sin(h),
            leg.start[1] + s * math.sin(h) + lateral_m * math.cos(h),
        )

    def heading(self, s_m: float) -> float:
        """Direction of travel at ``s_m`` (rad)."""
        return self._locate(s_m)[0].heading_rad

    def corners(self) -> list[float]:
        """Arc lengths (m) of the turns between legs."""
        out, s = [], 0.0
        for leg in self.legs[:-1]:
            s += leg.length_m
            out.append(s)
        return out

    def waypoints(self, s0_m: float, s1_m: float, lateral_m: float = 0.0) -> list[tuple[float, float]]:
        """Waypoints from ``s0_m`` to ``s1_m`` (either way), turning at every corner between on the centreline."""
        lo, hi = min(s0_m, s1_m), max(s0_m, s1_m)
        turns = [c for c in self.corners() if lo + 0.05 < c < hi - 0.05]
        if s1_m < s0_m:
            turns.reverse()
        pts = [self.point(s0_m, lateral_m)] if lateral_m else []
        pts += [self.point(c) for c in turns]
        pts.append(self.point(s1_m, lateral_m))
        return pts

    def carve(self, canvas: Canvas) -> None:
        """Free every leg and branch on ``canvas``, each ``width_m`` wide with square ends."""
        half = self.width_m / 2.0
        for leg in self.legs + self.branches:
            (x0, y0), (x1, y1) = leg.start, leg.end
            canvas.carve(min(x0, x1) - half, min(y0, y1) - half, max(x0, x1) + half, max(y0, y1) + half)

    def wall_spot(self, s_m: float, side: int, depth_m: float) -> tuple[float, float, float]:
        """Centre (m) and facing (rad) of a seat ``depth_m`` deep with its back on the wall at ``s_m``.

        ``side`` is +1 for the left wall, -1 for the right; the seat faces into the corridor.
        """
        inset = self.width_m / 2.0 - depth_m / 2.0 - 0.03
        x, y = self.point(s_m, side * inset)
        return x, y, self.heading(s_m) - side * math.pi / 2.0


def shifted(legs: list[Leg], dx_m: float, dy_m: float) -> tuple[Leg, ...]:
    """``legs`` moved by ``(dx_m, dy_m)`` (m)."""
    return tuple(
        Leg((a[0] + dx_m, a[1] + dy_m), (b[0] + dx_m, b[1] + dy_m)) for a, b in ((g.start, g.end) for g in legs)
    )


def corridor_canvas(
    width_m: float,
    leg_lengths_m: list[float],
    turns: list[int],
    branches: list[tuple[int, float, int, float]],
    border_m: float = WALL_M,
) -> tuple[Canvas, Corridor]:
    """A corridor of ``width_m`` with legs of ``leg_lengths_m`` (m) and a map just around it.

    ``turns[i]`` (+1 left, -1 right) is the turn after leg ``i``; each branch
    ``(leg, s_m, side, length_m)`` is a T-junction stub off leg ``leg`` at ``s_m`` along it,
    to the ``side`` (+1 left), ``length_m`` long. The first leg heads along +x. ``border_m``
    of solid wall surround the corridor (m; more leaves room for niches).
    """
    heading = 0.0
    x, y = 0.0, 0.0
    legs: list[Leg] = []
    for i, length in enumerate(leg_lengths_m):
        end = (x + length * math.cos(heading), y + length * math.sin(heading))
        legs.append(Leg((round(x, 6), round(y, 6)), (round(end[0], 6), round(end[1], 6))))
        x, y = end
        if i < len(turns):
            heading += turns[i] * math.pi / 2.0
    stubs: list[Leg] = []
    for leg_i, s, side, length in branches:
        leg = legs[leg_i]
        h = leg.heading_rad
        bx, by = leg.start[0] + s * math.cos(h), leg.start[1] + s * math.sin(h)
        bh = h + side * math.pi / 2.0
        stubs.append(Leg((bx, by), (round(bx + length * math.cos(bh), 6), round(by + length * math.sin(bh), 6))))
    half = width_m / 2.0
    xs = [p[0] for g in legs + stubs for p in (g.start, g.end)]
    ys = [p[1] for g in legs + stubs for p in (g.start, g.end)]
    dx, dy = border_m + half - min(xs), border_m + half - min(ys)
    canvas = Canvas(max(xs) - min(xs) + 2 * (half + border_m), max(ys) - min(ys) + 2 * (half + border_m))
    corridor = Corridor(width_m, shifted(legs, dx, dy), shifted(stubs, dx, dy))
    corridor.carve(canvas)
    return canvas, corridor


@dataclass(frozen=True)
class Hall:
    """A rectangular room, its free floor ``[x0, x1] x [y0, y1]`` (m)."""

    x0_m: float
    y0_m: float
    x1_m: float
    y1_m: float

    def uniform(self, rng: np.random.Generator, margin_m: float) -> tuple[float, float]:
        """A point drawn uniformly at least ``margin_m`` inside the walls (m)."""
        return (
            float(rng.uniform(self.x0_m + margin_m, self.x1_m - margin_m)),
            float(rng.uniform(self.y0_m + margin_m, self.y1_m - margin_m)),
        )

    def wall_spot(self, rng: np.random.Generator, depth_m: float, end_margin_m: float) -> tuple[float, float, float]:
        """A seat ``depth_m`` deep with its back on a wall drawn at random: centre (m) and facing (rad)."""
        side = int(rng.integers(4))
        inset = depth_m / 2.0 + 0.03
        if side in (0, 1):  # south, north walls
            x = float(rng.uniform(self.x0_m + end_margin_m, self.x1_m - end_margin_m))
            return (x, self.y0_m + inset, math.pi / 2.0) if side == 0 else (x, self.y1_m - inset, -math.pi / 2.0)
        y = float(rng.uniform(self.y0_m + end_margin_m, self.y1_m - end_margin_m))
        return (self.x0_m + inset, y, 0.0) if side == 2 else (self.x1_m - inset, y, math.pi)


def hall_canvas(width_m: float, height_m: float) -> tuple[Canvas, Hall]:
    """A rectangular room of ``width_m x height_m`` (m, snapped to cells) inside a solid border."""
    w, h = round(width_m / RESOLUTION_M) * RESOLUTION_M, round(height_m / RESOLUTION_M) * RESOLUTION_M
    canvas = Canvas(w + 2 * WALL_M, h + 2 * WALL_M)
    hall = Hall(WALL_M, WALL_M, WALL_M + w, WALL_M + h)
    canvas.carve(hall.x0_m, hall.y0_m, hall.x1_m, hall.y1_m)
    return canvas, hall


CLUTTER = ("table", "pillar", "plant", "bin")
"""Kinds of obstacle scattered in halls."""


def scatter_clutter(
    canvas: Canvas,
    hall: Hall,
    rng: np.random.Generator,
    count: int,
    keep_clear: Sequence[tuple[float, float, float]] = (),
) -> list[str]:
    """Put up to ``count`` obstacles (tables, pillars, plants, bins) at random in ``hall``; the kinds put.

    An obstacle whose centre falls in one of the discs ``keep_clear`` ``(x, y, r)`` (m; in
    front of a doorway, say) is left out.
    """
    kinds = []
    for _ in range(count):
        kind = CLUTTER[int(rng.integers(len(CLUTTER)))]
        x, y = hall.uniform(rng, 0.3)
        if any(math.dist((x, y), (kx, ky)) < r for kx, ky, r in keep_clear):
            continue
        if kind == "table":
            canvas.block_box(
                x, y, float(rng.uniform(0.8, 1.6)), float(rng.uniform(0.6, 0.9)), float(rng.uniform(0, np.pi))
            )
        elif kind == "pillar":
            if rng.uniform() < 0.5:
                canvas.block_disc(x, y, float(rng.uniform(0.2, 0.3)))
            else:
                side = float(rng.uniform(0.4, 0.6))
                canvas.block_box(x, y, side, side, 0.0)
        elif kind == "plant":
            canvas.block_disc(x, y, float(rng.uniform(0.2, 0.35)))
        else:
            canvas.block_disc(x, y, float(rng.uniform(0.15, 0.22)))
        kinds.append(kind)
    return kinds


def wall_clutter(
    canvas: Canvas, corridor: Corridor, rng: np.random.Generator, count: int, avoid_s: list[float]
) -> None:
    """Put ``count`` bins and plants against the corridor's walls, at least 1.5 m along from ``avoid_s`` (m).

    None goes within a corridor's width of a turn, where a side wall opens into the next leg.
    """
    protrude = min(0.4, max(0.15, (corridor.width_m - 1.6) / 2.0))
    for _ in range(count):
        s = float(rng.uniform(0.5, corridor.length_m - 0.5))
        if any(abs(s - a) < 1.5 for a in avoid_s) or any(abs(s - c) < corridor.width_m for c in corridor.corners()):
            continue
        side = 1 if rng.uniform() < 0.5 else -1
        r = float(rng.uniform(0.12, protrude / 2.0 + 0.05))
        x, y = corridor.point(s, side * (corridor.width_m / 2.0 - r + 0.02))
        canvas.block_disc(x, y, r)


def niche(canvas: Canvas, corridor: Corridor, s_m: float, side: int, width_m: float, depth_m: float) -> None:
    """Carve a recess ``width_m`` wide and ``depth_m`` deep (m) into the ``side`` wall (+1 left) at ``s_m``."""
    half = corridor.width_m / 2.0
    a = corridor.point(s_m - width_m / 2.0, side * (half - 0.01))
    b = corridor.point(s_m + width_m / 2.0, side * (half + depth_m))
    canvas.carve(min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))
