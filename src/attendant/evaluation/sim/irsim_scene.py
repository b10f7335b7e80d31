"""The simulator benchmark's scene as an IR-SIM world document (YAML), built from the same scenario.

- the map as the same boundary line segments our ray caster uses (``map_as="lines"``,
  ``linestring`` obstacles) or as the occupied cells merged into rectangles
  (``"rectangles"``), the two equivalent forms; or as its occupancy-image
  ``obstacle_map`` (``"image"``);
- the seats' legs as circles, their boards and backrests as polygons;
- each person's two legs (circles) and torso (their 24-gon), placed from outside every
  step (IR-SIM's ``step_mode: external``);
- the robot with the same rig (one ``lidar2d`` per scanner, at its mount).

IR-SIM has no heights: a world can keep only the static obstacles a scanner at given
heights (m) sees.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from attendant.evaluation.sim.episode import Recording
from attendant.sim.config import ScannerConfig
from attendant.sim.lidar import grid_boundary_segments
from attendant.sim.shapes import Obstacles, seat_obstacles, walls
from attendant.types import FloatArray, Pose2D
from attendant.world.scenario import Scenario

IRSIM_NOISE_STD_M = 0.01
"""Range noise IR-SIM's lidars add (m): our scanners' default sigma."""


def static_obstacles(scenario: Scenario) -> Obstacles:
    """The scenario's walls (exact cell outlines) and seats, as our ray caster has them."""
    grid = scenario.grid
    segments = grid_boundary_segments(grid.occupied, grid.resolution_m, (grid.origin.x_m, grid.origin.y_m))
    return Obstacles.concatenate([walls(segments)] + [seat_obstacles(s) for s in scenario.seats])


def occupied_rectangles(mask: NDArray[np.bool_], resolution_m: float, origin: Pose2D) -> list[FloatArray]:
    """The ``True`` cells of ``mask`` ``(H, W)`` as axis-aligned rectangles, each ``(4, 2)`` corners (m).

    Runs of cells along each row are merged with identical runs of the rows above.
    """
    rects: list[tuple[int, int, int, int]] = []  # (row0, row1, col0, col1), inclusive rows, exclusive col1
    open_runs: dict[tuple[int, int], int] = {}
    for iy in range(mask.shape[0] + 1):
        runs: set[tuple[int, int]] = set()
        if iy < mask.shape[0]:
            row = np.concatenate([[False], mask[iy], [False]]).astype(np.int8)
            d = np.diff(row)
            runs = set(zip(np.nonzero(d == 1)[0].tolist(), np.nonzero(d == -1)[0].tolist(), strict=True))
        for run in list(open_runs):
            if run not in runs:
                rects.append((open_runs.pop(run), iy - 1, run[0], run[1]))
        for run in runs:
            open_runs.setdefault(run, iy)
    out = []
    for r0, r1, c0, c1 in sorted(rects):
        x0, x1 = origin.x_m + c0 * resolution_m, origin.x_m + c1 * resolution_m
        y0, y1 = origin.y_m + r0 * resolution_m, origin.y_m + (r1 + 1) * resolution_m
        out.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
    return out


def sees(z_m: FloatArray, heights: Sequence[float]) -> NDArray[np.bool_]:
    """Which obstacles with height intervals ``(K, 2)`` a scanner at one of ``heights`` (m) sees, ``(K,)``."""
    h = np.asarray(heights, dtype=np.float64)[None, :]
    return np.asarray(np.any((z_m[:, :1] <= h) & (h <= z_m[:, 1:]), axis=1))


def _static(vertices: list[list[float]] | None = None, **shape: Any) -> dict[str, Any]:
    """An IR-SIM obstacle entry that never moves by itself (its state is set from outside)."""
    if vertices is not None:
        shape["vertices"] = vertices
    return {"shape": shape, "state": [0.0, 0.0, 0.0], "kinematics": None}


def irsim_world_doc(
    scenario: Scenario,
    recording: Recording,
    scanners: Sequence[ScannerConfig],
    map_as: str,
    folder: Path,
    step_s: float,
    heights: Sequence[float] | None,
    noise: bool = True,
) -> dict[str, Any]:
    """An IR-SIM world (YAML document) for ``scenario`` with a robot carrying ``scanners``.

    ``map_as``: 'lines', 'rectangles' or 'image' (a PNG written to ``folder``).
    ``heights``: keep only the static obstacles a scanner at one of these heights (m) sees
    (None: all). The people's legs and torsos come last (two circles and a polygon per
    person, in the order of the recording); :func:`set_frame` moves them. ``noise``: the
    lidars add ``IRSIM_NOISE_STD_M`` of range noise (False: exact ranges).
    """
    grid = scenario.grid
    x0, x1, y0, y1 = grid.extent_m
    world: dict[str, Any] = {
        "height": float(y1 - y0),
        "width": float(x1 - x0),
        "offset": [float(x0), float(y0)],
        "step_time": step_s,
        "sample_time": step_s,
        "collision_mode": "unobstructed",
        "step_mode": "external",
    }
    static = static_obstacles(scenario)
    n_walls = grid_boundary_segments(grid.occupied, grid.resolution_m, (grid.origin.x_m, grid.origin.y_m)).shape[0]
    obstacles: list[dict[str, Any]] = []
    if map_as == "lines":
        obstacles += [
            _static([s[:2].tolist(), s[2:].tolist()], name="linestring") for s in static.segment_xy_m[:n_walls]
        ]
    elif map_as == "rectangles":
        rects = occupied_rectangles(grid.occupied, grid.resolution_m, grid.origin)
        obstacles += [_static(r.tolist(), name="polygon") for r in rects]
    elif map_as == "image":
        png = folder / "map.png"
        Image.fromarray(np.where(grid.occupied, 0, 255).astype(np.uint8)[::-1]).save(png)
        world["obstacle_map"] = str(png)
    else:
        raise ValueError(f"map_as must be 'lines', 'rectangles' or 'image', got {map_as!r}")
    seat_segments, seat_z = static.segment_xy_m[n_walls:], static.segment_z_m[n_walls:]
    polygon_visible = sees(seat_z[::4], heights) if heights is not None else np.ones(seat_z.shape[0] // 4, bool)
    for k in np.flatnonzero(polygon_visible):
        obstacles.append(_static(seat_segments[4 * k : 4 * k + 4, :2].tolist(), name="polygon"))
    circle_visible = sees(static.circle_z_m, heights) if heights is not None else np.ones(len(static.circle_z_m), bool)
    for c, r in zip(static.circle_xy_m[circle_visible], static.circle_radius_m[circle_visible], strict=True):
        obstacles.append(
            {
                "shape": {"name": "circle", "radius": float(r)},
                "state": [float(c[0]), float(c[1]), 0.0],
                "kinematics": None,
            }
        )
    for i, outline in enumerate(recording.torso_local_xy_m):
        obstacles.append(_static(name="circle", radius=float(recording.leg_radius_m[2 * i])))
        obstacles.append(_static(name="circle", radius=float(recording.leg_radius_m[2 * i + 1])))
        obstacles.append(_static(outline.tolist(), name="polygon"))
    start = scenario.robot_start
    robot = {
        "kinematics": {"name": "omni"},
        "shape": {"name": "circle", "radius": 0.3},
        "state": [start.x_m, start.y_m, start.yaw_rad],
        "sensors": [
            {
                "name": "lidar2d",
                "range_min": float(sc.laser.range_min_m),
                "range_max": float(sc.laser.range_max_m),
                "angle_range": float(sc.laser.fov_rad),
                "number": int(sc.laser.num_beams),
                "offset": [sc.mount.x_m, sc.mount.y_m, sc.mount.yaw_rad],
                "noise": noise,
                "std": IRSIM_NOISE_STD_M,
            }
            for sc in scanners
        ],
    }
    return {"world": world, "robot": [robot], "obstacle": obstacles}
