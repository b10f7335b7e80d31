"""Top-down pictures of a simulated episode: map, seats, trajectories, final poses, animation."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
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


def draw_map(ax: Axes, scenario: Scenario) -> None:
    """The occupancy grid (occupied black, unknown grey, free white) and the seats."""
    grid = scenario.grid
    shade = np.where(grid.data == 100, 0.0, np.where(grid.data == 0, 1.0, 0.75))
    x0, x1, y0, y1 = grid.extent_m
    ax.imshow(shade, cmap="gray", vmin=0.0, vmax=1.0, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    for seat in scenario.seats:
        ax.add_patch(Polygon(seat.corners_xy(), closed=True, facecolor="tan", edgecolor="saddlebrown", lw=1.0))
        # the name in front of the seat, in the room (behind it is usually the wall)
        front = seat.pose.compose(Pose2D(seat.depth_m / 2.0 + 0.25, 0.0, 0.0))
        ax.annotate(
            seat.seat_id, (front.x_m, front.y_m), fontsize=7, color="saddlebrown", ha="center", va="center", zorder=4
        )
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_truth(ax: Axes, truth: GroundTruth, robot_radius_m: float) -> None:
    """Robot footprint and heading; each person's torso ellipse, legs and state."""
    r = truth.robot
    ax.add_patch(Circle((r.x_m, r.y_m), robot_radius_m, facecolor="none", edgecolor=ROBOT_COLOUR, lw=1.5))
    ax.plot(
        [r.x_m, r.x_m + robot_radius_m * math.cos(r.yaw_rad)],
        [r.y_m, r.y_m + robot_radius_m * math.sin(r.yaw_rad)],
        color=ROBOT_COLOUR,
        lw=1.5,
    )
    for p in truth.people:
        colour = TARGET_COLOUR if p.is_target else OTHER_COLOUR
        ax.add_patch(
            Ellipse(
                (p.pose.x_m, p.pose.y_m),
                0.26,
                0.45,
                angle=math.degrees(p.pose.yaw_rad),
                facecolor="none",
                edgecolor=colour,
                lw=1.2,
            )
        )
        for leg in p.legs_xy_m:
            ax.add_patch(Circle((leg[0], leg[1]), 0.06, color=colour, alpha=0.7))
        label = p.person_id if p.state is HumanState.WALKING else f"{p.person_id} ({p.state.value})"
        ax.annotate(label, (p.pose.x_m + 0.15, p.pose.y_m + 0.25), fontsize=7, color=colour)


def plot_topdown(record: EpisodeRecord, path: Path, robot_radius_m: float) -> Path:
    """Save a PNG with the map, seats, every trajectory and the final poses; returns ``path``."""
    sc = record.scenario
    x0, x1, y0, y1 = sc.grid.extent_m
    fig, ax = plt.subplots(figsize=(max(6.0, (x1 - x0) * 0.7), max(3.0, (y1 - y0) * 0.7) + 0.8), dpi=120)
    draw_map(ax, sc)
    ax.plot(record.robot_xyyaw[:, 0], record.robot_xyyaw[:, 1], color=ROBOT_COLOUR, lw=1.2, label="robot")
    for person_id, xy in record.people_xyyaw.items():
        is_target = person_id == sc.target.person_id
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            color=TARGET_COLOUR if is_target else OTHER_COLOUR,
            lw=1.0,
            ls="-" if is_target else "--",
            label=person_id,
        )
    draw_truth(ax, record.final, robot_radius_m)
    ax.set_title(f"{sc.name}, seed {record.seed}: {record.stamps_s[-1]:.1f} s", fontsize=9)
    ax.legend(loc="upper left", fontsize=7, ncols=4)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def animate_topdown(
    record: EpisodeRecord,
    path: Path,
    robot_radius_m: float,
    fps: float,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Save an animated GIF of the recorded frames (people, robot, scan points); returns ``path``.

    ``progress(done, total)`` is called after each frame is drawn.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    sc = record.scenario
    x0, x1, y0, y1 = sc.grid.extent_m
    fig, ax = plt.subplots(figsize=(max(6.0, (x1 - x0) * 0.6), max(3.0, (y1 - y0) * 0.6) + 0.6), dpi=80)

    def frame(i: int) -> None:
        ax.clear()
        draw_map(ax, sc)
        truth = record.truths[i]
        for scan in record.frame_scans[i]:
            if scan.mount is None:
                continue
            pose = truth.robot.compose(scan.mount)
            pts = pose.transform_points(scan.points_xy())
            ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.0, color=SCAN_COLOUR if (scan.height_m or 0) < 0.6 else "purple")
        draw_truth(ax, truth, robot_radius_m)
        ax.set_title(f"{sc.name}, seed {record.seed}: t = {truth.stamp_s:.1f} s", fontsize=9)

    anim = FuncAnimation(fig, frame, frames=len(record.truths))
    anim.save(
        str(path),
        writer=PillowWriter(fps=max(1, round(fps))),
        progress_callback=None if progress is None else lambda i, n: progress(i + 1, n),
    )
    plt.close(fig)
    return path
