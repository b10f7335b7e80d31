"""Top-down pictures of a simulated episode: map, seats, trajectories, final poses, animation."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Ellipse, Polygon

from attendant.types import HumanState, Pose2D
from attendant.world.scenario import Scenario

if TYPE_CHECKING:
    from attendant.sim.env import GroundTruth
    from attendant.sim.episode import EpisodeRecord

ROBOT_COLOUR = "tab:orange"
TARGET_COLOUR = "tab:green"
OTHER_COLOUR = "tab:blue"
SCAN_COLOUR = "tab:red"


def draw_map(ax: Axes, scenario: Scenario, seat_labels: Literal["front", "inside", "behind", "none"] = "front") -> None:
    """The occupancy grid (occupied black, unknown grey, free white) and the seats.

    ``seat_labels``: each seat's name in front of it (in the room: behind a seat is usually
    the wall), on the seat itself (for a zoom where people are drawn by their legs, in front
    of it), behind it on a white box (where a seated person's torso covers the seat), or none.
    """
    grid = scenario.grid
    shade = np.where(grid.data == 100, 0.0, np.where(grid.data == 0, 1.0, 0.75))
    x0, x1, y0, y1 = grid.extent_m
    ax.imshow(shade, cmap="gray", vmin=0.0, vmax=1.0, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    for seat in scenario.seats:
        ax.add_patch(Polygon(seat.corners_xy(), closed=True, facecolor="tan", edgecolor="saddlebrown", lw=1.0))
        if seat_labels == "none":
            continue
        ahead = {"front": seat.depth_m / 2.0 + 0.25, "inside": 0.0, "behind": -seat.depth_m / 2.0 - 0.2}[seat_labels]
        spot = seat.pose.compose(Pose2D(ahead, 0.0, 0.0))
        box = {"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85}
        ax.annotate(
            seat.seat_id,
            (spot.x_m, spot.y_m),
            fontsize=7,
            color="saddlebrown",
            ha="center",
            va="center",
            zorder=4,
            bbox=box if seat_labels == "behind" else None,
        )
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_truth(ax: Axes, truth: GroundTruth, robot_radius_m: float, fontsize: float = 7.0) -> list[Artist]:
    """Robot footprint and heading; each person's torso ellipse, legs and state; returns what it drew.

    The names are set off from the person with a white halo, so that they read over paths,
    scan points and seats.
    """
    r = truth.robot
    drawn: list[Artist] = [
        ax.add_patch(Circle((r.x_m, r.y_m), robot_radius_m, facecolor="none", edgecolor=ROBOT_COLOUR, lw=1.8)),
        *ax.plot(
            [r.x_m, r.x_m + robot_radius_m * math.cos(r.yaw_rad)],
            [r.y_m, r.y_m + robot_radius_m * math.sin(r.yaw_rad)],
            color=ROBOT_COLOUR,
            lw=1.8,
        ),
    ]
    halo = [patheffects.withStroke(linewidth=2.5, foreground="white")]
    for p in truth.people:
        colour = TARGET_COLOUR if p.is_target else OTHER_COLOUR
        drawn.append(
            ax.add_patch(
                Ellipse(
                    (p.pose.x_m, p.pose.y_m),
                    0.26,
                    0.45,
                    angle=math.degrees(p.pose.yaw_rad),
                    facecolor="none",
                    edgecolor=colour,
                    lw=1.4,
                )
            )
        )
        for leg in p.legs_xy_m:
            drawn.append(ax.add_patch(Circle((leg[0], leg[1]), 0.06, color=colour, alpha=0.7)))
        label = p.person_id if p.state is HumanState.WALKING else f"{p.person_id} ({p.state.value})"
        drawn.append(
            ax.annotate(
                label,
                (p.pose.x_m, p.pose.y_m),
                textcoords="offset points",
                xytext=(8, 10),
                fontsize=fontsize,
                color=colour,
                path_effects=halo,
                zorder=6,
            )
        )
    return drawn


def _figure(scenario: Scenario, width_in: float, extra_in: float) -> tuple[Figure, Axes]:
    """A figure ``width_in`` wide for the map at its own aspect, ``extra_in`` taller for the title and legend."""
    x0, x1, y0, y1 = scenario.grid.extent_m
    aspect = (y1 - y0) / (x1 - x0)
    height = min(max(width_in * aspect, 3.0), 12.0) + extra_in
    fig = Figure(figsize=(width_in, height), layout="constrained")
    return fig, fig.subplots()


def _legend(fig: Figure, handles: list[Artist], fontsize: float) -> None:
    fig.legend(
        handles=handles, loc="outside lower center", ncols=min(len(handles), 3), fontsize=fontsize, frameon=False
    )


def _people_handles(scenario: Scenario, robot_radius_m: float) -> list[Artist]:
    """Legend entries for the robot (its footprint), the target and the others (torso and legs)."""
    ring: dict[str, Any] = {"marker": "o", "ls": "none", "mfc": "none", "mew": 1.6}
    name = scenario.target.person_id
    target = "target" if name == "target" else f"target ({name})"
    handles: list[Artist] = [
        Line2D(
            [],
            [],
            color=ROBOT_COLOUR,
            ms=11,
            label=f"robot: footprint (r {robot_radius_m:g} m), heading",
            **ring,
        ),
        Line2D([], [], color=TARGET_COLOUR, ms=8, label=f"{target}: torso, legs", **ring),
    ]
    if scenario.others:
        handles.append(Line2D([], [], color=OTHER_COLOUR, ms=8, label="other people: torso, legs", **ring))
    return handles


def plot_topdown(record: EpisodeRecord, path: Path, robot_radius_m: float) -> Path:
    """Save a PNG with the map, seats, every trajectory and the final poses; returns ``path``."""
    sc = record.scenario
    fig, ax = _figure(sc, 12.0, 1.4)
    draw_map(ax, sc, seat_labels="behind")
    ax.plot(record.robot_xyyaw[:, 0], record.robot_xyyaw[:, 1], color=ROBOT_COLOUR, lw=1.4, label="robot's path")
    for person_id, xy in record.people_xyyaw.items():
        is_target = person_id == sc.target.person_id
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            color=TARGET_COLOUR if is_target else OTHER_COLOUR,
            lw=1.2,
            ls="-" if is_target else "--",
            label=f"{person_id}'s path",
        )
    draw_truth(ax, record.final, robot_radius_m, fontsize=9.0)
    ax.set_title(f"{sc.name}, seed {record.seed}: the whole episode, {record.stamps_s[-1]:.1f} s", fontsize=12)
    paths: list[Artist] = list(ax.get_legend_handles_labels()[0])
    _legend(fig, [*paths, *_people_handles(sc, robot_radius_m)], 9.0)
    fig.savefig(path, dpi=110)
    return path


SHIN_M = 0.6
"""Scans from below this height (m) are the shin-height ones (drawn red), the others waist height (purple)."""

WAIST_COLOUR = "purple"


def gif_figure(record: EpisodeRecord, robot_radius_m: float) -> tuple[Figure, Callable[[int], None]]:
    """The animation's figure and the function that draws its frame ``i`` (of ``record.truths``).

    12 inches wide (1200 pixels at :data:`GIF_DPI`), the map at its own aspect, a title with
    the time, the people's names and states, the paths so far, and a legend below the map for
    every mark (the scan points by the height of their scanners).
    """
    sc = record.scenario
    fig, ax = _figure(sc, 12.0, 1.6)
    draw_map(ax, sc, seat_labels="behind")
    ax.tick_params(labelsize=10)
    ax.xaxis.label.set_fontsize(11)
    ax.yaxis.label.set_fontsize(11)
    heights = sorted(
        {s.height_m for f in record.frame_scans for s in f if s.mount is not None and s.height_m is not None}
    )
    handles = _people_handles(sc, robot_radius_m)
    for low, colour, name in ((True, SCAN_COLOUR, "shin"), (False, WAIST_COLOUR, "waist")):
        here = [h for h in heights if (h < SHIN_M) == low]
        if here:
            at = ", ".join(f"{h:.2f}" for h in here)
            handles.append(
                Line2D(
                    [], [], ls="none", marker="o", ms=4, color=colour, label=f"scan points at {at} m ({name} scanners)"
                )
            )
    handles.append(Line2D([], [], color="grey", lw=1.2, label="paths so far (dashed: others)"))
    _legend(fig, handles, 10.0)
    drawn: list[Artist] = []

    def frame(i: int) -> None:
        for artist in drawn:
            artist.remove()
        drawn.clear()
        truth = record.truths[i]
        k = int(np.searchsorted(record.stamps_s, truth.stamp_s, side="right"))
        drawn.extend(ax.plot(*record.robot_xyyaw[:k, :2].T, color=ROBOT_COLOUR, lw=1.2, alpha=0.8))
        for person_id, xy in record.people_xyyaw.items():
            target = person_id == sc.target.person_id
            colour, style = (TARGET_COLOUR, "-") if target else (OTHER_COLOUR, "--")
            drawn.extend(ax.plot(*xy[:k, :2].T, color=colour, ls=style, lw=1.0, alpha=0.8))
        for scan in record.frame_scans[i]:
            if scan.mount is None:
                continue
            pose = truth.robot.compose(scan.mount)
            pts = pose.transform_points(scan.points_xy())
            colour = SCAN_COLOUR if (scan.height_m or 0.0) < SHIN_M else WAIST_COLOUR
            drawn.extend(
                ax.plot(pts[:, 0], pts[:, 1], ".", ms=2.5, color=colour, zorder=4, gid=f"scan-{scan.frame_id}")
            )
        drawn.extend(draw_truth(ax, truth, robot_radius_m, fontsize=10.0))
        ax.set_title(f"{sc.name}, seed {record.seed}: t = {truth.stamp_s:.1f} s", fontsize=13)

    return fig, frame


GIF_DPI = 100
"""Resolution of the animation (dots per inch of :func:`gif_figure`)."""


def animate_topdown(
    record: EpisodeRecord,
    path: Path,
    robot_radius_m: float,
    fps: float,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Save an animated GIF of the recorded frames (:func:`gif_figure`); returns ``path``.

    ``progress(done, total)`` is called after each frame is drawn.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, frame = gif_figure(record, robot_radius_m)
    anim = FuncAnimation(fig, frame, frames=len(record.truths))
    anim.save(
        str(path),
        writer=PillowWriter(fps=max(1, round(fps))),
        dpi=GIF_DPI,
        progress_callback=None if progress is None else lambda i, n: progress(i + 1, n),
    )
    return path
