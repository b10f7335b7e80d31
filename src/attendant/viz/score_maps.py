"""Figures of the attending behaviours, in the style of the paper's Fig. 5, 6 and 9.

Colours follow the paper: orange the robot, green the target, blue the other people, red
the chosen waiting position; the follow destination is a black cross. Matplotlib runs
on its Agg canvas through :class:`matplotlib.figure.Figure` (files only, no display, no
global backend switch).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from attendant.behaviour.follow import FollowConfig
from attendant.behaviour.rollout import FollowTrace
from attendant.behaviour.waiting_position import ScoreMaps, WaitingPosition
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

ROBOT = "tab:orange"
TARGET = "tab:green"
OTHER = "tab:blue"
CHOSEN = "red"


def _draw_map(ax: Any, grid: OccupancyGrid, seats: Sequence[Seat]) -> None:
    shade = np.full(grid.data.shape, 1.0)
    shade[grid.data == 100] = 0.15
    shade[grid.data == -1] = 0.6
    ax.imshow(shade, origin="lower", extent=grid.extent_m, cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
    for seat in seats:
        ax.add_patch(Polygon(seat.corners_xy(), closed=True, facecolor="saddlebrown", alpha=0.5, edgecolor="k"))


def _draw_pose(
    ax: Any,
    pose: Pose2D,
    color: str,
    marker: str,
    size: float,
    label: str | None,
    hollow: bool = False,
    zorder: float = 4,
) -> None:
    """A marker at ``pose`` (``hollow``: an outline, to see what lies under it) and a 0.3 m heading arrow."""
    face = "none" if hollow else color
    ax.plot(
        [pose.x_m],
        [pose.y_m],
        marker=marker,
        color=color,
        mfc=face,
        mew=2.0,
        ms=size,
        ls="none",
        label=label,
        zorder=zorder,
    )
    ax.arrow(
        pose.x_m,
        pose.y_m,
        0.3 * math.cos(pose.yaw_rad),
        0.3 * math.sin(pose.yaw_rad),
        color=color,
        width=0.01,
        head_width=0.08,
        length_includes_head=True,
        zorder=zorder,
    )


def _draw_people(
    ax: Any, target: Pose2D, others: Sequence[Pose2D], robot: Pose2D, chosen: WaitingPosition | None
) -> None:
    """The robot, the target and the others over the waiting position: a large hollow ring, under them."""
    if chosen is not None and chosen.found:
        _draw_pose(ax, chosen.pose, CHOSEN, "o", 14, "waiting position", hollow=True, zorder=4)
    _draw_pose(ax, robot, ROBOT, "^", 9, "robot", zorder=5)
    _draw_pose(ax, target, TARGET, "o", 8, "target", zorder=5)
    for k, p in enumerate(others):
        ax.plot([p.x_m], [p.y_m], "o", color=OTHER, markersize=8, label="others" if k == 0 else None, zorder=5)


def _view(ax: Any, centre: Pose2D, half_m: float, extent_m: tuple[float, float, float, float]) -> None:
    x0, x1, y0, y1 = extent_m
    ax.set_xlim(max(x0, centre.x_m - half_m), min(x1, centre.x_m + half_m))
    ax.set_ylim(max(y0, centre.y_m - half_m), min(y1, centre.y_m + half_m))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


@dataclass(frozen=True, eq=False)
class WaitingScene:
    """One waiting-position problem and its result, for plotting (map frame)."""

    name: str
    grid: OccupancyGrid
    seats: tuple[Seat, ...]
    target: Pose2D
    others: tuple[Pose2D, ...]
    robot: Pose2D
    result: WaitingPosition


def plot_score_maps(
    path: str | Path,
    result: WaitingPosition,
    grid: OccupancyGrid,
    seats: Sequence[Seat],
    target: Pose2D,
    others: Sequence[Pose2D],
    robot: Pose2D,
    title: str = "",
    view_half_m: float = 2.5,
) -> Path:
    """Fig. 6: (a) the scene, (b) ``f_ob``, (c) ``f_pos``, (d) ``f_sd``, (e) the total and the choice.

    Panels (b)-(e) show the ``view_half_m`` (m) square around the target; panel (a) the whole
    searched window (with the robot). Returns the written path (:func:`score_maps_figure`).
    """
    out = Path(path)
    fig = score_maps_figure(result, grid, seats, target, others, robot, title, view_half_m)
    fig.savefig(out, dpi=90)
    return out


def _total_ticks(bar: Any, best: float) -> None:
    """Five ticks from 0 to ``best``, the top of the total's scale, two decimals each."""
    ticks = np.linspace(0.0, best, 5)
    bar.set_ticks(ticks.tolist(), labels=[f"{t:.2f}" for t in ticks])


def total_scale(maps: ScoreMaps) -> float:
    """The top of the total's colour scale: the best candidate's score (the data's own maximum)."""
    best = float(maps.total[maps.candidates].max()) if maps.candidates.any() else 0.0
    return best if best > 0.0 else 1e-9


def score_maps_figure(
    result: WaitingPosition,
    grid: OccupancyGrid,
    seats: Sequence[Seat],
    target: Pose2D,
    others: Sequence[Pose2D],
    robot: Pose2D,
    title: str = "",
    view_half_m: float = 2.5,
) -> Figure:
    """The figure of :func:`plot_score_maps`; the panels' axes have gids ``scene``, ``f_ob``, ``f_pos``, ``f_sd``, ``total``.

    The factors are drawn on their own fixed scale, 0 to 1; the total on 0 to its largest
    value over the candidates (a product of three factors rarely reaches 1), and its colour
    bar says so, with that value. The colour bars' axes have gids ``colorbar-NAME``.
    """
    fig = Figure(figsize=(15, 9.5))
    axes = fig.subplots(2, 3)
    flat = axes.ravel()
    ax = flat[0]
    ax.set_gid("scene")
    _draw_map(ax, grid, seats)
    _draw_people(ax, target, others, robot, result)
    maps = result.maps
    extent = maps.extent_m if maps is not None else grid.extent_m
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("(a) scene: the searched window")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, ncols=4, frameon=False)
    if maps is not None:
        best = total_scale(maps)
        panels = [
            ("f_ob", "(b) f_ob: far from obstacles", maps.f_ob),
            ("f_pos", "(c) f_pos: distance and angle to the target", maps.f_pos),
            ("f_sd", "(d) f_sd: social distance to the others", maps.f_sd),
            ("total", "(e) total = f_ob f_pos f_sd\ngrey: not a candidate", maps.total),
        ]
        for ax, (key, name, values) in zip(flat[1:5], panels, strict=True):
            ax.set_gid(key)
            total = key == "total"
            shown = np.ma.masked_where(~maps.candidates, values) if total else values
            cmap = matplotlib.colormaps["viridis"].with_extremes(bad="lightgrey")
            image = ax.imshow(
                shown, origin="lower", extent=maps.extent_m, cmap=cmap, vmin=0.0, vmax=best if total else 1.0
            )
            bar = fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
            bar.ax.set_gid(f"colorbar-{key}")
            if total:
                _total_ticks(bar, best)
            label = (
                f"total: 0 to {best:.2f}, the best candidate here\n(scaled to it; a perfect cell would be 1)"
                if total
                else "factor: 0 to 1 (1 = best)"
            )
            bar.set_label(label, fontsize=9)
            for seat in seats:
                ax.add_patch(Polygon(seat.corners_xy(), closed=True, fill=False, edgecolor="w", linewidth=1.0))
            _draw_people(ax, target, others, robot, result if total else None)
            ax.add_patch(Circle((target.x_m, target.y_m), 0.5, fill=False, edgecolor="w", linestyle=":"))  # d_g
            _view(ax, target, view_half_m, maps.extent_m)
            ax.set_title(name, fontsize=11)
    ax = flat[5]
    ax.axis("off")
    lines = [f"found: {'yes' if result.found else 'no (hold)'}", f"score: {result.score:.3f}"]
    if result.found:
        d = result.pose.distance_to(target)
        lines.append(f"position: ({result.pose.x_m:.2f}, {result.pose.y_m:.2f}) m")
        lines.append(f"distance to target: {d:.2f} m")
    lines.append("")
    lines.extend(_wrap(result.reason, 48))
    lines += ["", "dotted circle: 0.5 m (d_g) around the target", "(e): candidates are free, reachable cells"]
    lines += ["that see the target; grey cells are not.", "Its colours run from 0 to the best candidate's"]
    lines += ["score (the factors' from 0 to 1)."]
    ax.text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=10)
    fig.suptitle(title or "waiting position (Eq. 1-4)")
    fig.tight_layout()
    return fig


def _wrap(text: str, width: int) -> list[str]:
    words, lines, line = text.split(), [], ""
    for w in words:
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}".strip()
    if line:
        lines.append(line)
    return lines


def plot_waiting_overview(path: str | Path, scenes: Sequence[WaitingScene], view_half_m: float = 2.0) -> Path:
    """Fig. 9: the chosen waiting position in each scene, over its total score (one panel each).

    Each panel shows the ``view_half_m`` (m) square around the target; a robot outside it is
    drawn at the panel's edge, with its distance. The total's colour scale runs from 0 to the
    best candidate's score, as its colour bar says. Returns the written path.
    """
    out = Path(path)
    n = len(scenes)
    cols = min(n, 2)
    rows = -(-n // cols)
    fig = Figure(figsize=(7.5 * cols, 6.0 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=(0, 0, 0, 0))
    for ax, scene in zip(axes, scenes, strict=False):
        _draw_map(ax, scene.grid, scene.seats)
        maps = scene.result.maps
        if maps is not None and maps.candidates.any():
            shown = np.ma.masked_where(~maps.candidates, maps.total)
            best = total_scale(maps)
            image = ax.imshow(shown, origin="lower", extent=maps.extent_m, cmap=cmap, alpha=0.8, vmin=0.0, vmax=best)
            bar = fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
            _total_ticks(bar, best)
            bar.set_label(f"total score: 0 to {best:.2f}, the best candidate here", fontsize=9)
        target = scene.target
        gx0, gx1, gy0, gy1 = scene.grid.extent_m
        x_lo, x_hi = max(gx0, target.x_m - view_half_m), min(gx1, target.x_m + view_half_m)
        y_lo, y_hi = max(gy0, target.y_m - view_half_m), min(gy1, target.y_m + view_half_m)
        robot = scene.robot
        shown_robot = Pose2D(
            float(np.clip(robot.x_m, x_lo + 0.15, x_hi - 0.15)),
            float(np.clip(robot.y_m, y_lo + 0.15, y_hi - 0.15)),
            robot.yaw_rad,
        )
        _draw_people(ax, target, scene.others, shown_robot, scene.result)
        if shown_robot.x_m != robot.x_m or shown_robot.y_m != robot.y_m:
            ax.annotate(
                f"robot {robot.distance_to(target):.1f} m away",
                (shown_robot.x_m, shown_robot.y_m),
                textcoords="offset points",
                xytext=(5, 8),
                fontsize=8,
                color=ROBOT,
            )
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        res = scene.result
        if res.found:
            d = res.pose.distance_to(target)
            label = f"{scene.name}: {d:.2f} m, score {res.score:.2f}"
        else:
            label = f"{scene.name}: none (hold)"
        ax.set_title(label)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7, ncols=3, frameon=False)
    for ax in axes[n:]:
        ax.axis("off")
    fig.suptitle("waiting positions (red) in the scenarios (Fig. 9 style)")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    return out


def plot_follow(
    path: str | Path,
    trace: FollowTrace,
    cfg: FollowConfig,
    snapshot_index: int,
    grid: OccupancyGrid | None = None,
    seats: Sequence[Seat] = (),
    title: str = "",
) -> Path:
    """Fig. 5: (a) one instant (robot, target, destination, hold radius), (b) the whole rollout.

    ``snapshot_index`` picks the instant of panel (a). Returns the written path.
    """
    out = Path(path)
    fig = Figure(figsize=(14, 10))
    grid_spec = fig.add_gridspec(2, 2, height_ratios=(1.3, 1.0))
    ax_a = fig.add_subplot(grid_spec[0, 0])
    ax_text = fig.add_subplot(grid_spec[0, 1])
    ax_b = fig.add_subplot(grid_spec[1, :])
    k = int(np.clip(snapshot_index, 0, len(trace.stamps_s) - 1))
    for ax in (ax_a, ax_b):
        if grid is not None:
            _draw_map(ax, grid, seats)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    t, r, g = trace.target_xy_m[k], trace.robot_xy_m[k], trace.goal_xy_m[k]
    ax_a.plot(*t, "o", color=TARGET, markersize=9, label="target")
    if k > 0:
        v = trace.target_xy_m[k] - trace.target_xy_m[k - 1]
        norm = float(np.hypot(*v))
        if norm > 1e-9:
            ax_a.arrow(*t, *(0.5 * v / norm), color=TARGET, width=0.015, head_width=0.1, length_includes_head=True)
    ax_a.plot(*r, "^", color=ROBOT, markersize=11, label="robot")
    ax_a.add_patch(
        Circle(tuple(r), cfg.hold_radius_m, fill=False, edgecolor=ROBOT, linestyle="--", label="hold radius")
    )
    if np.isfinite(g).all():
        ax_a.plot(
            *g, "x", color="k", markersize=12, markeredgewidth=3, label=f"destination ({cfg.distance_m:.1f} m behind)"
        )
        ax_a.plot([t[0], g[0]], [t[1], g[1]], "k:", linewidth=1)
    else:
        ax_a.text(r[0], r[1] - 0.3, "holding", ha="center", color=ROBOT)
    ax_a.set_xlim(min(t[0], r[0]) - 2.0, max(t[0], r[0]) + 2.0)
    ax_a.set_ylim(min(t[1], r[1]) - 2.0, max(t[1], r[1]) + 2.0)
    ax_a.set_title(f"(a) destination at t = {trace.stamps_s[k]:.1f} s")
    ax_a.legend(loc="upper left", fontsize=8)

    ax_b.plot(trace.target_xy_m[:, 0], trace.target_xy_m[:, 1], "-", color=TARGET, label="target path")
    ax_b.plot(trace.goal_xy_m[:, 0], trace.goal_xy_m[:, 1], "-", color="k", linewidth=1, label="destinations")
    ax_b.plot(trace.robot_xy_m[:, 0], trace.robot_xy_m[:, 1], "--", color=ROBOT, label="robot path")
    held = trace.holding
    if held.any():
        ax_b.plot(trace.robot_xy_m[held, 0], trace.robot_xy_m[held, 1], ".", color="m", label="holding")
    every = max(1, len(trace.stamps_s) // 12)
    for j in range(0, len(trace.stamps_s), every):
        if np.isfinite(trace.goal_xy_m[j]).all():
            ax_b.plot(*trace.goal_xy_m[j], "x", color="k", markersize=7)
            ax_b.plot(*trace.target_xy_m[j], "o", color=TARGET, markersize=4)
    pts = np.concatenate([trace.target_xy_m, trace.robot_xy_m])
    ax_b.set_xlim(pts[:, 0].min() - 1.0, pts[:, 0].max() + 1.0)
    ax_b.set_ylim(pts[:, 1].min() - 1.0, pts[:, 1].max() + 1.0)
    ax_b.set_title("(b) destinations along the walk")
    ax_b.legend(loc="upper left", fontsize=8)
    gap = np.hypot(*(trace.target_xy_m - trace.robot_xy_m).T)
    ax_text.axis("off")
    summary = [
        f"follow distance: {cfg.distance_m:.1f} m behind, hold radius {cfg.hold_radius_m:.1f} m",
        f"robot-target distance: median {np.median(gap):.2f} m, min {gap.min():.2f} m",
        f"holding: {trace.holding.mean():.0%} of {len(gap)} steps",
        f"snapshot: t = {trace.stamps_s[k]:.1f} s, distance {gap[k]:.2f} m",
    ]
    ax_text.text(0.0, 0.9, "\n".join(summary), va="top", family="monospace", fontsize=11)
    fig.suptitle(title or "following 1.0 m behind (Fig. 5)")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    return out
