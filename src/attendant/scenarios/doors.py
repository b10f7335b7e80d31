"""Doors in generated maps: doorways in a partition wall between two rooms, and closed doors set in wall niches.

A door is geometry of the map only (the scenario format has no doors): a *doorway* is a gap
0.9-1.3 m wide in a partition wall 0.12-0.25 m thick that splits a hall into two rooms; a
*door niche* is a closed door set back 0.08-0.15 m into a wall's face, 0.9-1.2 m wide (free
cells in the wall, as a laser sees a door frame). Every door is recorded as a :class:`Door` in
the draft, and the checks (:func:`attendant.scenarios.checks.check_draft`) refuse a doorway that
the robot cannot pass (clutter in it, too narrow).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.scenarios.rooms import Canvas, Corridor, Hall, niche, snap

DOORWAY_WIDTH_M = (0.9, 1.3)
"""Range of a doorway's clear width (m)."""
PARTITION_M = (0.12, 0.25)
"""Range of a partition wall's thickness (m)."""
NICHE_WIDTH_M = (0.9, 1.2)
"""Range of a door niche's width (m)."""
NICHE_DEPTH_M = (0.08, 0.15)
"""Range of a door niche's depth into the wall (m); less than the map's 0.2 m border."""
JAMB_M = 0.3
"""Least wall (m) between a door and the corner of its wall."""


@dataclass(frozen=True)
class Door:
    """A door: the centre of its opening (m), the direction through it (rad), its width and depth (m).

    ``open``: a doorway one walks through (``normal_rad`` points from the first room into the
    second, ``depth_m`` is the wall's thickness); else a closed door in a niche
    (``normal_rad`` points out of the niche into the room, ``depth_m`` is the niche's depth,
    the centre is on the wall's face).
    """

    x_m: float
    y_m: float
    normal_rad: float
    width_m: float
    depth_m: float
    open: bool

    def sides(self, reach_m: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """The points ``reach_m`` beyond each face of the door, before and after it along ``normal_rad`` (m)."""
        d = self.depth_m / 2.0 + reach_m if self.open else reach_m
        c, s = math.cos(self.normal_rad), math.sin(self.normal_rad)
        behind = (self.x_m - d * c, self.y_m - d * s) if self.open else (self.x_m, self.y_m)
        return behind, (self.x_m + d * c, self.y_m + d * s)


def partition(
    canvas: Canvas, hall: Hall, rng: np.random.Generator, cut: tuple[float, float] = (0.35, 0.65)
) -> tuple[Door, Hall, Hall]:
    """Split ``hall`` by a wall with one doorway: the door and the rooms before and after it.

    The wall runs across the longer side of the hall, at a fraction of its length drawn in
    ``cut``; the doorway is drawn anywhere along the wall at least :data:`JAMB_M` from its
    ends. The first room is on the lower-coordinate side; the door's normal points into
    the second.
    """
    thick = float(rng.uniform(*PARTITION_M))
    width = float(rng.uniform(*DOORWAY_WIDTH_M))
    frac = float(rng.uniform(*cut))
    across_x = (hall.x1_m - hall.x0_m) >= (hall.y1_m - hall.y0_m)
    if across_x:  # a wall parallel to y, at x = c
        c = snap(hall.x0_m + frac * (hall.x1_m - hall.x0_m))
        d = snap(float(rng.uniform(hall.y0_m + JAMB_M + width / 2.0, hall.y1_m - JAMB_M - width / 2.0)))
        canvas.set_rect(c - thick / 2.0, hall.y0_m, c + thick / 2.0, hall.y1_m, True)
        canvas.carve(c - thick / 2.0 - 0.05, d - width / 2.0, c + thick / 2.0 + 0.05, d + width / 2.0)
        door = Door(c, d, 0.0, width, thick, True)
        first = Hall(hall.x0_m, hall.y0_m, c - thick / 2.0, hall.y1_m)
        second = Hall(c + thick / 2.0, hall.y0_m, hall.x1_m, hall.y1_m)
    else:  # a wall parallel to x, at y = c
        c = snap(hall.y0_m + frac * (hall.y1_m - hall.y0_m))
        d = snap(float(rng.uniform(hall.x0_m + JAMB_M + width / 2.0, hall.x1_m - JAMB_M - width / 2.0)))
        canvas.set_rect(hall.x0_m, c - thick / 2.0, hall.x1_m, c + thick / 2.0, True)
        canvas.carve(d - width / 2.0, c - thick / 2.0 - 0.05, d + width / 2.0, c + thick / 2.0 + 0.05)
        door = Door(d, c, math.pi / 2.0, width, thick, True)
        first = Hall(hall.x0_m, hall.y0_m, hall.x1_m, c - thick / 2.0)
        second = Hall(hall.x0_m, c + thick / 2.0, hall.x1_m, hall.y1_m)
    return door, first, second


def corridor_door_niches(
    canvas: Canvas, corridor: Corridor, rng: np.random.Generator, count: int, avoid_s: Sequence[float]
) -> list[Door]:
    """Set up to ``count`` closed doors into the corridor's walls, 1.5 m along from ``avoid_s`` (m) and each other.

    None goes within a corridor's width of a turn or 1 m of an end; a draw that breaks a rule
    is skipped (the count is a most).
    """
    doors: list[Door] = []
    taken = list(avoid_s)
    half = corridor.width_m / 2.0
    for _ in range(count):
        s = float(rng.uniform(1.0, max(1.0, corridor.length_m - 1.0)))
        side = 1 if rng.uniform() < 0.5 else -1
        width = float(rng.uniform(*NICHE_WIDTH_M))
        depth = float(rng.uniform(*NICHE_DEPTH_M))
        if any(abs(s - a) < 1.5 for a in taken) or any(abs(s - c) < corridor.width_m for c in corridor.corners()):
            continue
        niche(canvas, corridor, s, side, width, depth)
        x, y = corridor.point(s, side * half)
        doors.append(Door(snap(x), snap(y), corridor.heading(s) - side * math.pi / 2.0, width, depth, False))
        taken.append(s)
    return doors


def hall_door_niches(
    canvas: Canvas,
    hall: Hall,
    rng: np.random.Generator,
    count: int,
    keep_away: Sequence[tuple[float, float, float]] = (),
) -> list[Door]:
    """Set up to ``count`` closed doors into ``hall``'s walls, each clear of the discs ``keep_away`` ``(x, y, r)`` (m).

    A door keeps :data:`JAMB_M` from the corners and its own width from other doors; a draw
    that breaks a rule is skipped.
    """
    doors: list[Door] = []
    for _ in range(count):
        wall = int(rng.integers(4))
        width = float(rng.uniform(*NICHE_WIDTH_M))
        depth = float(rng.uniform(*NICHE_DEPTH_M))
        u = float(rng.uniform())
        margin = JAMB_M + width / 2.0
        if wall < 2:  # south, north
            lo, hi = hall.x0_m + margin, hall.x1_m - margin
            x, y = lo + u * (hi - lo), hall.y0_m if wall == 0 else hall.y1_m
            normal = math.pi / 2.0 if wall == 0 else -math.pi / 2.0
        else:  # west, east
            lo, hi = hall.y0_m + margin, hall.y1_m - margin
            x, y = hall.x0_m if wall == 2 else hall.x1_m, lo + u * (hi - lo)
            normal = 0.0 if wall == 2 else math.pi
        if hi < lo or any(math.dist((x, y), (kx, ky)) < r + width / 2.0 for kx, ky, r in keep_away):
            continue
        if any(math.dist((x, y), (d.x_m, d.y_m)) < (width + d.width_m) / 2.0 + 0.5 for d in doors):
            continue
        c, s = math.cos(normal), math.sin(normal)
        # the recess: width along the wall, depth behind its face
        x0, y0 = x - depth * c - width / 2.0 * abs(s), y - depth * s - width / 2.0 * abs(c)
        x1, y1 = x + 0.01 * c + width / 2.0 * abs(s), y + 0.01 * s + width / 2.0 * abs(c)
        canvas.carve(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
        doors.append(Door(snap(x), snap(y), normal, width, depth, False))
    return doors


def door_keep_clear(doors: Sequence[Door], radius_m: float = 1.0) -> list[tuple[float, float, float]]:
    """Discs ``(x, y, r)`` (m) on both sides of every doorway that clutter must keep out of."""
    out: list[tuple[float, float, float]] = []
    for d in doors:
        if d.open:
            for p in d.sides(radius_m / 2.0):
                out.append((p[0], p[1], radius_m))
    return out
